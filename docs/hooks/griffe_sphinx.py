"""Griffe extension for the selfmotion docs: read two Sphinx habits of the code base.

selfmotion's docstrings are Google style, with two Sphinx conventions that
Griffe does not read by itself:

* ``#:`` comments above a module constant document it; they become its docstring.
* ``:func:`name```, ``:class:`~a.b.C``` and the other roles cross-reference
  objects; they become Markdown cross-references (``[`name`][full.path]``)
  that mkdocs-autorefs turns into links. A name is looked up the way a reader
  would: relative to the documented object and its parents, then as a full
  path, then as the unique object of that name in the package.

A role naming an object that does not exist in the package is logged as a
warning, so ``mkdocs build --strict`` fails on a stale reference. Roles that
name objects outside selfmotion (``concurrent.futures.ProcessPoolExecutor``)
and private ones (never rendered) become plain code.
"""

from __future__ import annotations

import logging
import re
from typing import Any, Iterator

import griffe

# Under "mkdocs." so that the strict build counts these warnings.
logger = logging.getLogger("mkdocs.plugins.selfmotion_docs")

ROLE = re.compile(
    r":(?P<role>func|class|meth|mod|data|attr|exc|obj|const):`(?P<tilde>~?)(?P<target>[\w.]+?)(?:\(\))?`"
)
#: Roles that name something other than a module.
NOT_MODULE = {"func", "class", "meth", "data", "attr", "exc", "const"}
KINDS = {
    "func": {griffe.Kind.FUNCTION}, "meth": {griffe.Kind.FUNCTION}, "class": {griffe.Kind.CLASS},
    "exc": {griffe.Kind.CLASS}, "mod": {griffe.Kind.MODULE}, "data": {griffe.Kind.ATTRIBUTE},
    "attr": {griffe.Kind.ATTRIBUTE, griffe.Kind.FUNCTION}, "const": {griffe.Kind.ATTRIBUTE},
}


def _objects(obj: griffe.Object) -> Iterator[griffe.Object]:
    yield obj
    for member in obj.members.values():
        if not member.is_alias:
            yield from _objects(member)  # type: ignore[arg-type]


def _is_private(path: str) -> bool:
    return any(part.startswith("_") and not part.startswith("__") for part in path.split("."))


class SphinxConventions(griffe.Extension):
    """``#:`` comments to docstrings, Sphinx roles to autorefs cross-references."""

    def on_package(self, *, pkg: griffe.Module, loader: Any = None, **kwargs: Any) -> None:
        if pkg.name != "selfmotion":
            return
        objects = list(_objects(pkg))
        self._index = {obj.path: obj for obj in objects}
        self._aliases: dict[str, str] = {}
        for obj in objects:
            for name, member in obj.members.items():
                if member.is_alias:
                    try:
                        self._aliases[f"{obj.path}.{name}"] = member.final_target.path
                    except Exception:  # an import from outside the package
                        pass
        for obj in objects:
            if obj.is_attribute and obj.docstring is None:
                self._comment_docstring(obj)
        for obj in objects:
            if obj.docstring is not None and ":" in obj.docstring.value:
                obj.docstring.value = ROLE.sub(lambda match: self._reference(obj, match), obj.docstring.value)

    # -- "#:" comments -------------------------------------------------------------
    def _comment_docstring(self, attr: griffe.Object) -> None:
        if attr.lineno is None or attr.filepath is None:
            return
        try:
            lines = attr.lines_collection[attr.filepath]
        except KeyError:
            return
        comment: list[str] = []
        index = attr.lineno - 2  # the line above (lineno is 1-based)
        while index >= 0 and lines[index].strip().startswith("#:"):
            comment.insert(0, lines[index].strip()[2:].strip())
            index -= 1
        if comment:
            attr.docstring = griffe.Docstring(
                "\n".join(comment), lineno=index + 2, endlineno=attr.lineno - 1, parent=attr
            )

    # -- roles ---------------------------------------------------------------------
    def _lookup(self, path: str) -> griffe.Object | None:
        if path in self._index:
            return self._index[path]
        target = self._aliases.get(path)
        return self._index.get(target) if target else None

    def _resolve(self, context: griffe.Object, role: str, target: str) -> griffe.Object | None:
        scope: griffe.Object | None = context
        while scope is not None:  # relative to the object, its class, its module, ...
            hit = self._lookup(f"{scope.path}.{target}")
            if hit is not None:
                return hit
            scope = scope.parent
        hit = self._lookup(target)  # a full path
        if hit is not None:
            return hit
        matches = [obj for path, obj in self._index.items() if path.endswith(f".{target}")]
        typed = [obj for obj in matches if obj.kind in KINDS.get(role, set())] or matches
        public = [obj for obj in typed if not _is_private(obj.path)] or typed
        if not public:
            return None
        # Several objects of that name: the one nearest the documented object.
        def shared(obj: griffe.Object) -> int:
            a, b = obj.path.split("."), context.path.split(".")
            count = 0
            while count < min(len(a), len(b)) and a[count] == b[count]:
                count += 1
            return count

        return max(public, key=shared)

    def _reference(self, context: griffe.Object, match: re.Match[str]) -> str:
        role, target = match["role"], match["target"]
        display = target.rsplit(".", 1)[-1] if match["tilde"] else target
        code = f"`{display}`"
        hit = self._resolve(context, role, target)
        if hit is None:
            if "." in target and not target.startswith("selfmotion"):
                return code  # outside the package (the standard library, NumPy, ...)
            logger.warning(
                "%s:%s: %s (docstring of %s) names %r, which is not in the package",
                context.relative_filepath, context.lineno, match.group(0), context.path, target,
            )
            return code
        if role in NOT_MODULE and hit.is_module and hit.name in hit.members:
            member = hit.members[hit.name]  # selfmotion.kinetics: the function, not the module
            hit = self._lookup(member.path) or hit
        if _is_private(hit.path):
            return code
        return f"[{code}][{hit.path}]"
