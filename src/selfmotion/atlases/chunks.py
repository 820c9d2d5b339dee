"""Chunks of targets: computed together, written whole, read back on resume."""


from __future__ import annotations

import io as _io
import pickle
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from ..io import write_bytes
from ..robots.base import Arm
from ..typing import Array
from .results import (
    CHUNK_DIRECTORY,
    RESULT_COLUMNS,
    AtlasOptions,
    TargetResult,
    column_dtype,
)


@dataclass(frozen=True)
class Chunk:
    """Consecutive targets computed together: chunk ``index``, whose first target is number ``start``."""

    index: int
    start: int
    targets: Array


def compute_chunk(arm: Arm, chunk: Chunk, options: AtlasOptions) -> tuple[TargetResult, ...]:
    """One :class:`TargetResult` per target of the chunk, in order (in this process)."""
    from .analysis import analyze_target  # curve analysis needs SciPy: import it only to compute

    return tuple(analyze_target(arm, target, options, chunk.start + offset)
                 for offset, target in enumerate(chunk.targets))


#: Arms unpickled in this (worker) process, by fingerprint: each chunk ships the arm's bytes,
#: but a worker rebuilds it (a URDF arm re-parses its model) only once.
_WORKER_ARMS: dict[str, Arm] = {}


def compute_chunk_remote(
    arm_key: str, arm_blob: bytes, chunk: Chunk, options: AtlasOptions
) -> tuple[TargetResult, ...]:
    """:func:`compute_chunk` in a worker process: the arm arrives pickled, unpickled once per ``arm_key``."""
    arm = _WORKER_ARMS.get(arm_key)
    if arm is None:
        if len(_WORKER_ARMS) >= 4:
            _WORKER_ARMS.clear()
        arm = _WORKER_ARMS[arm_key] = pickle.loads(arm_blob)
    return compute_chunk(arm, chunk, options)


def chunk_path(out_dir: Path, index: int) -> Path:
    """Where chunk ``index`` is written under ``out_dir``."""
    return out_dir / CHUNK_DIRECTORY / f"chunk-{index:05d}.npz"


def write_chunk(path: Path, fingerprint: str, chunk: Chunk, results: Sequence[TargetResult]) -> None:
    """Write a computed chunk with its targets and the run's fingerprint (NPZ, atomically)."""

    columns: dict[str, Any] = {name: np.array([getattr(row, name) for row in results], dtype=column_dtype(name))
               for name in RESULT_COLUMNS}
    buffer = _io.BytesIO()
    np.savez(buffer, fingerprint=np.array(fingerprint), chunk=np.array(chunk.index), targets=chunk.targets, **columns)
    write_bytes(path, buffer.getvalue(), clean=False)  # the atlas cleans the chunk folder once per run


def read_chunk(path: Path, fingerprint: str, chunk: Chunk) -> tuple[TargetResult, ...] | None:
    """The chunk's results if ``path`` holds this very chunk of this very run, else ``None``."""
    try:
        with np.load(path, allow_pickle=False) as data:
            if str(data["fingerprint"]) != fingerprint or int(data["chunk"]) != chunk.index:
                return None
            if data["targets"].shape != chunk.targets.shape or not np.array_equal(data["targets"], chunk.targets):
                return None
            columns = {name: data[name] for name in RESULT_COLUMNS}
    except Exception:  # a missing key, a truncated or foreign file: recompute the chunk
        return None
    count = len(chunk.targets)
    if any(values.shape != (count,) for values in columns.values()):
        return None
    return tuple(TargetResult(**{name: _python(columns[name][i]) for name in RESULT_COLUMNS}) for i in range(count))


def _python(value: np.generic) -> Any:
    """NumPy scalar to the Python type a freshly computed row holds (float bits kept)."""
    return value.item()

