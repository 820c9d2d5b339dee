"""Old public names kept working, with a ``DeprecationWarning`` that names the new one.

Two shapes of rename (``docs/conventions.md``, "Glossary", lists the current names):

* a keyword parameter: :func:`renamed_keywords` wraps the function, so that a caller passing the old
  keyword reaches the new parameter (positional callers are unaffected);
* a method: :func:`renamed_method` under the old name calls the new one;
* a field of a frozen result dataclass: :func:`renamed_field` is a read-only property under the old name
  that returns the new field.
"""

from __future__ import annotations

import functools
import warnings
from typing import Any, Callable, TypeVar, cast

from .errors import InvalidInputError

F = TypeVar("F", bound=Callable[..., Any])


def warn_renamed(old: str, new: str, stacklevel: int = 3) -> None:
    """Emit the one ``DeprecationWarning`` of a rename: ``old`` is deprecated, use ``new``."""
    warnings.warn(f"{old} is deprecated: use {new}", DeprecationWarning, stacklevel=stacklevel)


def renamed_keywords(**renames: str) -> Callable[[F], F]:
    """Accept each ``old=`` keyword of ``renames`` (``old="new"``) as ``new=``, with a DeprecationWarning.

    Giving both names at once is an :class:`~selfmotion.errors.InvalidInputError` (which one was meant?).
    """

    def decorate(function: F) -> F:
        @functools.wraps(function)
        def wrapper(*args: Any, **kwargs: Any) -> Any:
            for old, new in renames.items():
                if old in kwargs:
                    if new in kwargs:
                        raise InvalidInputError(f"{function.__qualname__}: give {new}= only "
                                                f"({old}= is its deprecated name)")
                    warn_renamed(f"{function.__qualname__}({old}=)", f"{new}=")
                    kwargs[new] = kwargs.pop(old)
            return function(*args, **kwargs)

        return cast(F, wrapper)

    return decorate


def renamed_field(new: str, old: str) -> Any:
    """A read-only property ``old`` of a result dataclass that returns its renamed field ``new``, warning."""

    def get(self: Any) -> Any:
        warn_renamed(f"{type(self).__name__}.{old}", f".{new}")
        return getattr(self, new)

    return property(get, doc=f"Deprecated name of :attr:`{new}` (a DeprecationWarning).")


def renamed_method(new: str, old: str) -> Any:
    """A method ``old`` that calls the renamed method ``new`` with the same arguments, warning."""

    def call(self: Any, *args: Any, **kwargs: Any) -> Any:
        warn_renamed(f"{type(self).__name__}.{old}", f".{new}")
        return getattr(self, new)(*args, **kwargs)

    call.__name__ = old
    call.__doc__ = f"Deprecated name of :meth:`{new}` (a DeprecationWarning)."
    return call
