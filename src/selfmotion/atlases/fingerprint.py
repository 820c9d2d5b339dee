"""A digest of the arm and options, so that a resumed atlas only reuses matching chunks."""


from __future__ import annotations

import dataclasses
import hashlib
import pickle
from typing import Any, Mapping

import numpy as np

from .._version import __version__
from ..robots.base import Arm
from ..curves.continuation import TraceOptions
from .results import FORMAT_VERSION, LEGACY_TRACE_FIELDS, AtlasOptions


def _digest(value: Any, sink: Any, depth: int = 0) -> None:
    """Feed a canonical byte encoding of ``value`` to the hash ``sink``."""
    if depth > 12:
        sink.update(repr(value).encode())
        return
    if value is None or isinstance(value, (bool, int, float, str, np.generic)):
        sink.update(f"{type(value).__name__}:{value!r};".encode())
    elif isinstance(value, bytes):
        sink.update(b"bytes:" + value + b";")
    elif isinstance(value, np.ndarray):
        array = np.ascontiguousarray(value)
        sink.update(f"array:{array.dtype.str}:{array.shape}:".encode() + array.tobytes() + b";")
    elif isinstance(value, Mapping):
        sink.update(b"map{")
        for key in sorted(value, key=str):
            _digest(str(key), sink, depth + 1)
            _digest(value[key], sink, depth + 1)
        sink.update(b"}")
    elif isinstance(value, (list, tuple)):
        sink.update(f"seq{len(value)}[".encode())
        for item in value:
            _digest(item, sink, depth + 1)
        sink.update(b"]")
    elif dataclasses.is_dataclass(value) or hasattr(value, "__dict__"):
        state = value.__getstate__() if hasattr(value, "__getstate__") else vars(value)
        sink.update(f"{type(value).__module__}.{type(value).__qualname__}".encode())
        _digest(state if state is not None else vars(value), sink, depth + 1)
    else:
        sink.update(pickle.dumps(value))


def fingerprint(arm: Arm, options: AtlasOptions) -> str:
    """SHA-256 (hex) of what every chunk's results depend on besides its targets: code version, arm, options.

    The options enter whole: the chunk size and every :class:`~selfmotion.curves.continuation.TraceOptions`
    field. Each chunk file also stores its own targets, so a run over more
    (or other) targets still reuses the chunks whose targets are unchanged.
    """
    return _hash(arm, {**options.record(), "trace": dataclasses.asdict(options.trace)})


def legacy_fingerprint(arm: Arm, options: AtlasOptions) -> str | None:
    """The fingerprint the same run had in the old layout (AtlasOptions with four tracer fields of its own).

    That layout traced with the :class:`TraceOptions` defaults for every other field, so a chunk written
    under it holds this run's results exactly when those fields are at their defaults here: then this is
    its key (a resume reuses it); otherwise ``None`` (no old chunk can match, they are recomputed).
    """
    default = TraceOptions()
    if any(getattr(options.trace, f.name) != getattr(default, f.name) for f in dataclasses.fields(TraceOptions)
           if f.name not in LEGACY_TRACE_FIELDS):
        return None
    old = {name: getattr(options.trace, name) for name in LEGACY_TRACE_FIELDS}
    return _hash(arm, {**old, "chunk_size": options.chunk_size})


def _hash(arm: Arm, options: Mapping[str, Any]) -> str:
    sink = hashlib.sha256()
    _digest({"format": FORMAT_VERSION, "selfmotion": __version__, "arm_type": type(arm).__qualname__,
             "arm": arm, "options": options}, sink)
    return sink.hexdigest()
