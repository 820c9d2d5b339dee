"""Output files, written whole or not at all (temporary file + atomic rename), and their paths checked up front.

* Every writer here writes into a temporary file ``.NAME.HOST-PID.XXXXXX.part`` next to the
  target and renames it over the target (:func:`os.replace`, atomic on POSIX and Windows): a
  reader sees the old file or the new one, never half of one. A temporary file left by a
  process that was killed is removed by the next write into that folder once its writer is
  gone (:func:`remove_stale_parts`: same host, process no longer alive).
* An output *folder* is written whole too: :func:`staging_folder` makes a folder
  ``.NAME.HOST-PID.XXXXXX.partial`` next to it, and :func:`publish_folder` moves its files in
  at the end (a new folder is one rename).
* No writer creates a missing folder: a path into a folder that does not exist is an error
  (:class:`OutputError`), not a silently created tree.
* :func:`check_output_paths` checks every output of a command (suffix, folder, distinct files)
  before anything is computed, so that a bad ``--plot x.bmp`` fails in a second, not after the work.
* Figures are byte-reproducible: :func:`save_figure` fixes SVG's hash salt and leaves the date out
  of SVG and PDF files (PNG, CSV and JSON carry no date in the first place).
"""

from __future__ import annotations

import csv
import io as _io
import json
import os
import re
import shutil
import socket
import tempfile
from pathlib import Path
from typing import Any, Collection, Iterable, Sequence

import numpy as np

from .errors import OutputError

#: Suffixes :func:`save_figure` writes (Matplotlib formats whose bytes are reproducible here).
FIGURE_SUFFIXES = (".png", ".svg", ".pdf")
#: Salt of the ids in SVG files (Matplotlib draws a random one per process otherwise).
SVG_HASH_SALT = "selfmotion"

PathLike = str | os.PathLike[str]
#: One output of a command for :func:`check_output_paths`: (option name, path or None, allowed suffixes
#: or None for a folder).
OutputSpec = tuple[str, PathLike | None, Collection[str] | None]


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _host() -> str:
    return re.sub(r"[^A-Za-z0-9_-]", "_", socket.gethostname()) or "host"


#: ``.NAME.HOST-PID.RANDOM.part`` (a file) or ``....partial`` (a staging folder); RANDOM from
#: the standard library's tempfile: letters, digits, ``_``.
_PART = re.compile(r"\.(?P<name>.+)\.(?P<host>[A-Za-z0-9_-]+)-(?P<pid>\d+)\.[A-Za-z0-9_]+\.(?P<kind>part|partial)")


def process_alive(pid: int) -> bool:
    """Whether process ``pid`` runs on this machine (``True`` when it cannot be told, e.g. on Windows)."""
    if pid == os.getpid():
        return True
    if os.name != "posix":  # os.kill(pid, 0) would terminate the process on Windows
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # PermissionError: alive, another user's
        return True
    return True


def remove_stale_parts(folder: PathLike, name: str | None = None) -> int:
    """Delete temporary ``.part`` files (and ``.partial`` staging folders) in ``folder`` whose writer died.

    Only names made by this module's writers are considered, and only those
    written on this host by a process that no longer exists: a write in progress
    (this process or another) is never touched. ``name`` limits the clean-up to
    the temporaries of one target. Returns how many were removed.
    """
    host, removed = _host(), 0
    try:
        entries = list(os.scandir(folder))
    except OSError:
        return 0
    for entry in entries:
        match = _PART.fullmatch(entry.name)
        if match is None or match["host"] != host or (name is not None and match["name"] != name):
            continue
        if not process_alive(int(match["pid"])):
            try:
                if match["kind"] == "partial":
                    shutil.rmtree(entry.path)
                else:
                    os.unlink(entry.path)
                removed += 1
            except OSError:
                pass
    return removed


def staging_folder(target: PathLike) -> Path:
    """A new empty folder next to the output folder ``target``, to write into and then :func:`publish_folder`.

    Named ``.NAME.HOST-PID.RANDOM.partial``; those of killed runs are removed
    here (:func:`remove_stale_parts`).

    Raises:
        OutputError: the parent of ``target`` is missing or unwritable, or ``target`` is a file.
    """
    folder = Path(target)
    parent = folder.parent if str(folder.parent) else Path(".")
    if folder.exists() and not folder.is_dir():
        raise OutputError(f"cannot create the output folder {folder}: a file of that name exists")
    if not parent.is_dir():
        reason = "is a file, not a folder" if parent.exists() else "does not exist (no parent folder is created)"
        raise OutputError(f"cannot create the output folder {folder}: {parent} {reason}; choose a writable path")
    remove_stale_parts(parent, folder.name)
    try:
        return Path(tempfile.mkdtemp(dir=parent, prefix=f".{folder.name}.{_host()}-{os.getpid()}.", suffix=".partial"))
    except OSError as exc:
        raise OutputError(f"cannot create the output folder {folder}: {exc.strerror or exc}; "
                          "choose a writable path") from exc


def publish_folder(staging: PathLike, target: PathLike, last: Sequence[str] = ()) -> Path:
    """Move everything written into ``staging`` to the output folder ``target``; returns ``target``.

    A new ``target`` is the staging folder renamed (atomic: all files or none).
    Into an existing folder (whose other files stay) each file is renamed over
    its old version; the files named in ``last`` (say, a report listing the
    others) are first removed from ``target`` and moved in at the very end, so
    that a folder holding them holds the complete set.
    """
    source, folder = Path(staging), Path(target)
    try:
        if not folder.exists():
            try:
                os.rename(source, folder)
                return folder
            except OSError:
                if not folder.is_dir():  # not a race with another writer: a real failure
                    raise
        for name in last:
            (folder / name).unlink(missing_ok=True)
        _merge(source, folder, set(last))
        for name in last:
            if (source / name).exists():
                os.replace(source / name, folder / name)
        shutil.rmtree(source, ignore_errors=True)
    except OSError as exc:
        raise OutputError(f"cannot move the outputs into {folder}: {exc.strerror or exc}; "
                          f"they are in {source}") from exc
    return folder


def _merge(source: Path, folder: Path, skip: set[str]) -> None:
    for entry in sorted(source.iterdir()):
        if entry.name in skip:
            continue
        destination = folder / entry.name
        if entry.is_dir() and destination.is_dir():
            _merge(entry, destination, set())
        else:
            os.replace(entry, destination)


def _cannot_write(target: Path, exc: OSError) -> OutputError:
    return OutputError(f"cannot write {target}: {exc.strerror or exc}; choose a writable path")


def _atomic_write(path: PathLike, data: bytes, clean: bool = True) -> Path:
    target = Path(path)
    folder = target.parent if str(target.parent) else Path(".")
    if not folder.is_dir():
        reason = "is not a folder" if folder.exists() else "does not exist"
        raise OutputError(f"cannot write {target}: the folder {folder} {reason} (no folder is created): "
                          "create it first or choose a writable path")
    try:
        handle, temporary = tempfile.mkstemp(dir=folder, prefix=f".{target.name}.{_host()}-{os.getpid()}.",
                                             suffix=".part")
    except OSError as exc:
        raise _cannot_write(target, exc) from exc
    try:
        with os.fdopen(handle, "wb") as stream:
            stream.write(data)
        os.chmod(temporary, 0o666 & ~_umask())  # mkstemp makes 0600; give the usual permissions
        os.replace(temporary, target)
    except BaseException as exc:
        try:
            os.unlink(temporary)
        except OSError:
            pass
        if isinstance(exc, OSError):
            raise _cannot_write(target, exc) from exc
        raise
    if clean:
        remove_stale_parts(folder, target.name)
    return target


def write_text(path: PathLike, text: str) -> Path:
    """Write ``text`` (UTF-8) atomically."""
    return _atomic_write(path, text.encode("utf-8"))


def write_bytes(path: PathLike, data: bytes, *, clean: bool = True) -> Path:
    """Write ``data`` atomically.

    ``clean=False`` skips the removal of stale temporaries of this file (one scan of
    the folder per write): for many files written into one folder that the caller
    cleans once with :func:`remove_stale_parts`.
    """
    return _atomic_write(path, data, clean)


def to_jsonable(value: Any) -> Any:
    """NumPy arrays and scalars to lists and floats; NaN and inf to ``None`` (valid JSON)."""
    if isinstance(value, dict):
        return {str(key): to_jsonable(item) for key, item in value.items()}
    if isinstance(value, (list, tuple)):
        return [to_jsonable(item) for item in value]
    if isinstance(value, np.ndarray):
        return to_jsonable(value.tolist())
    if isinstance(value, (np.bool_, bool)):
        return bool(value)
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        number = float(value)
        return number if np.isfinite(number) else None
    return value


def dumps_json(value: Any) -> str:
    """Strict JSON text of ``value`` (see :func:`to_jsonable`)."""
    return json.dumps(to_jsonable(value), indent=2, allow_nan=False)


def write_json(path: PathLike, value: Any) -> Path:
    """Write ``value`` as strict JSON, atomically."""
    return write_text(path, dumps_json(value) + "\n")


def write_csv(path: PathLike, header: Sequence[str], rows: Iterable[Sequence[Any]]) -> Path:
    """Write a CSV table atomically (floats with full precision)."""
    buffer = _io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(header)
    for row in rows:
        writer.writerow([repr(float(item)) if isinstance(item, (float, np.floating)) else item for item in row])
    return write_text(path, buffer.getvalue())


def save_figure(figure: Any, path: PathLike, **kwargs: Any) -> Path:
    """Save a Matplotlib figure atomically; the format follows the file suffix.

    The bytes depend only on the figure: SVG ids use the fixed salt
    :data:`SVG_HASH_SALT` and SVG/PDF files get no date (``metadata`` given in
    ``kwargs`` is kept, with ``Date``/``CreationDate`` set to ``None`` unless given).
    """
    import matplotlib

    buffer = _io.BytesIO()
    fmt = Path(path).suffix.lstrip(".").lower() or "png"
    metadata = dict(kwargs.pop("metadata", None) or {})
    if fmt == "svg":
        metadata.setdefault("Date", None)
    elif fmt == "pdf":
        metadata.setdefault("CreationDate", None)
    if metadata:
        kwargs["metadata"] = metadata
    salt = matplotlib.rcParams["svg.hashsalt"] or SVG_HASH_SALT
    with matplotlib.rc_context({"svg.hashsalt": salt}):
        figure.savefig(buffer, format=fmt, **kwargs)
    return write_bytes(path, buffer.getvalue())


def _suffix_list(suffixes: Collection[str]) -> str:
    return ", ".join(sorted(suffixes))


def _check_folder(option: str, text: str) -> Path:
    """An output folder: created by the command if missing, but never its parents."""
    if text == "":
        raise OutputError(f"{option} is empty: give an output folder (. for the current one)")
    folder = Path(text)
    parent = folder.parent if str(folder.parent) else Path(".")
    if folder.exists() and not folder.is_dir():
        raise OutputError(f"cannot create the output folder {folder} for {option}: a file of that name exists; "
                          "choose another path")
    if not folder.exists():
        if not parent.is_dir():
            reason = "is a file, not a folder" if parent.exists() else "does not exist (no parent folder is created)"
            raise OutputError(f"cannot create the output folder {folder} for {option}: {parent} {reason}; "
                              "choose a writable path")
        if not os.access(parent, os.W_OK | os.X_OK):
            raise OutputError(f"cannot create the output folder {folder} for {option}: {parent} is not writable; "
                              "choose a writable path")
    elif not os.access(folder, os.W_OK | os.X_OK):
        raise OutputError(f"cannot write into the output folder {folder} for {option}: it is not writable; "
                          "choose a writable path")
    return folder


def _check_file(option: str, text: str, suffixes: Collection[str]) -> Path:
    if text == "":
        raise OutputError(f"{option} is empty: give a file name ending in {_suffix_list(suffixes)}")
    path = Path(text)
    if path.is_dir():  # before the suffix: a folder named x.csv is still a folder
        raise OutputError(f"{option} {path} is a folder: give a file name ending in {_suffix_list(suffixes)}")
    if path.suffix.lower() not in {suffix.lower() for suffix in suffixes}:
        found = f"suffix {path.suffix!r}" if path.suffix else "no suffix"
        raise OutputError(f"{option} {path} has {found}: give a file ending in {_suffix_list(suffixes)}")
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        reason = "is a file, not a folder" if folder.exists() else "does not exist (no folder is created)"
        raise OutputError(f"cannot write {option} {path}: the folder {folder} {reason}; "
                          "create it first or choose a writable path")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise OutputError(f"cannot write {option} {path}: the folder {folder} is not writable; choose a writable path")
    return path


def check_output_paths(outputs: Iterable[OutputSpec]) -> list[Path]:
    """Check a command's outputs before it computes anything; returns their paths (``None`` ones skipped).

    Each output is ``(option, path, suffixes)``: the option's name for the message
    (``"--csv"``), the path given (``None``: not requested) and the allowed
    suffixes (``(".csv",)``, :data:`FIGURE_SUFFIXES`, ...), or ``None`` for an
    output *folder* (which the command may create, but not its parents). Example::

        check_output_paths([("--csv", args.csv, (".csv",)), ("--plot", args.plot, FIGURE_SUFFIXES)])

    Raises:
        OutputError: (one line) an empty path, a wrong or missing suffix, a folder where a
            file is expected (or the reverse), a missing or unwritable folder, or two
            outputs naming the same file.
    """
    checked: list[Path] = []
    seen: dict[str, str] = {}
    for option, given, suffixes in outputs:
        if given is None:
            continue
        text = os.fspath(given)
        path = _check_folder(option, text) if suffixes is None else _check_file(option, text, suffixes)
        key = os.path.normcase(os.path.realpath(path))
        if key in seen:
            raise OutputError(f"{seen[key]} and {option} both name {path}: give each output its own file")
        seen[key] = option
        checked.append(path)
    return checked
