"""How the messages of :func:`~selfmotion.fastest.fastest_self_motion` name its inputs.

The library's messages name the Python parameters (``end_speed``, ``loop=True``);
a front end that takes them under other names (the CLI's ``--end-speed``,
``--loop``) sets its own words for the duration of a call with :func:`worded_as`,
so that every message names what its user typed. A context variable, so that
concurrent calls (threads, tasks) keep their own wording.
"""

from __future__ import annotations

from contextlib import contextmanager
from contextvars import ContextVar
from typing import Iterator, Mapping

_WORDING: ContextVar[Mapping[str, str]] = ContextVar("selfmotion_fastest_wording", default={})


def option(name: str) -> str:
    """How the current caller names the input ``name`` (a Python parameter, e.g. ``"end_speed"``, ``"loop=True"``)."""
    return _WORDING.get().get(name, name)


@contextmanager
def worded_as(names: Mapping[str, str]) -> Iterator[None]:
    """Name the inputs as ``names`` says (Python parameter -> the caller's word) in the messages raised inside."""
    token = _WORDING.set(dict(names))
    try:
        yield
    finally:
        _WORDING.reset(token)
