"""The atlas itself: :func:`atlas`."""


from __future__ import annotations

import contextlib
import dataclasses
import os
import pickle
from pathlib import Path
from typing import Any, Callable, Mapping

import numpy as np
from numpy.typing import ArrayLike

from ..curves.continuation import TraceOptions
from ..errors import InvalidInputError, MissingDependencyError
from ..io import OutputError, remove_stale_parts
from ..robots.base import Arm
from .chunks import (
    Chunk,
    chunk_path,
    compute_chunk,
    compute_chunk_remote,
    read_chunk,
    write_chunk,
)
from .engines import WorkerLostError, is_lost_worker, open_engine
from .fingerprint import fingerprint, legacy_fingerprint
from .lock import locked_folder
from .metadata import run_metadata
from .results import (
    BOOLEAN_COLUMNS,
    CHUNK_DIRECTORY,
    CHUNK_NAME,
    DEFAULT_CHUNK_SIZE,
    INTEGER_COLUMNS,
    RESULT_COLUMNS,
    STRING_COLUMNS,
    Atlas,
    AtlasFiles,
    AtlasOptions,
    TargetResult,
    resolve_table_format,
)
from .targets import (
    as_targets,
    grid,
    poses_at,
    position_grid,
    reachable_radii,
    target_coordinates,
    task_kind,
)

ChunkCallback = Callable[[int, tuple[TargetResult, ...]], None]


def atlas(
    arm: Arm,
    targets: ArrayLike,
    *,
    torque_limit: ArrayLike | float | None = None,
    velocity_limit: ArrayLike | float | None = None,
    executor: Any = None,
    scheduler: Any = None,
    workers: int | None = None,
    chunk_size: int = DEFAULT_CHUNK_SIZE,
    options: TraceOptions | None = None,
    seeds: int | None = None,
    max_step: float | None = None,
    max_turn: float | None = None,
    max_length: float | None = None,
    out_dir: str | os.PathLike[str] | None = None,
    resume: bool = True,
    progress: bool = True,
    table_format: str = "auto",
    on_chunk: ChunkCallback | None = None,
    provenance: Mapping[str, Any] | None = None,
) -> Atlas:
    """Self-motion kinetics of every target: one :class:`TargetResult` per target (see the module doc).

    Args:
        arm: an arm with one degree of redundancy (r = 1).
        targets: tip positions (T, 2) for planar arms (see :func:`grid`), (T, 3) for
            position tasks, or poses (T, 4, 4) for pose tasks (see :func:`poses_at`), m.
        torque_limit: joint torque limits |tau_i|, N m (one value or one per joint);
            ``None`` keeps the arm's own. Needed for ``max_speed``.
        velocity_limit: joint velocity limits |qd_i|, rad/s; ``None`` keeps the arm's own.
        executor: ``None`` or ``"process"`` (a local process pool), ``"serial"`` (this
            process), a Dask scheduler address, or any ``concurrent.futures.Executor``
            (kept open: the caller owns it).
        scheduler: a Dask scheduler address (``"tcp://host:port"``), ``LocalCluster`` or
            ``Client``; the work goes through ``Client.get_executor()``.
        workers: processes of the local pool (default: every core).
        chunk_size: targets per submitted job and per chunk file.
        options: the tracer's settings (:class:`~selfmotion.curves.continuation.TraceOptions`, its defaults if
            omitted; ``options.seeds`` is the inverse-kinematics starts per target). Every field is part of
            the fingerprint that resuming checks.
        seeds: a convenience overriding ``options.seeds`` (``dataclasses.replace``, validated by
            :class:`TraceOptions`, like the next three): inverse-kinematics starts per target.
        max_step: overrides ``options.max_step``: the tracer's largest arc-length step, rad.
        max_turn: overrides ``options.max_turn``: its largest turn of the tangent per step, rad.
        max_length: overrides ``options.max_length``: the arc length after which a curve is left open, rad.
        out_dir: folder for chunk files and the final table (``None``: keep in memory).
        resume: reuse chunk files in ``out_dir`` written by a run with the same arm,
            targets and options (also those an older selfmotion wrote, before :class:`AtlasOptions` held a
            :class:`TraceOptions`, when the run is the same: see
            :func:`~selfmotion.atlases.fingerprint.legacy_fingerprint`).
        progress: show a tqdm progress bar (stderr).
        table_format: of the table written to ``out_dir``: "auto", "parquet" or "npz".
        on_chunk: called as ``on_chunk(chunk_index, results)`` in this process after each
            computed chunk has been written; an exception from it stops the atlas
            (chunks written so far stay for a resume).
        provenance: the caller's own settings, stored with the tables (JSON-ready values;
            ``selfmotion atlas`` records its robot, grid and limit arguments); see
            :mod:`selfmotion.atlases.metadata`.

    With ``out_dir``, the folder (its parent must exist) belongs to this run while it
    runs: a second run into it, from another process or thread, is refused with
    :class:`~selfmotion.atlases.lock.FolderInUseError` (:mod:`selfmotion.atlases.lock`).
    The tables and then ``manifest.json`` are written at the end (:meth:`Atlas.write`).

    Raises:
        InvalidInputError: bad targets or options.
        RedundancyError: the arm's task does not leave exactly one redundant joint.
        MissingDependencyError: a Dask scheduler without dask.distributed installed.
        FolderInUseError: another run is writing into ``out_dir``.
        OutputError: ``out_dir`` cannot be created or written.
        WorkerLostError: a worker process died; the chunks written so far stay for a resume.
    """
    from ..errors import require_redundancy

    require_redundancy(arm, 1, "the atlas (it traces self-motion curves)")
    if torque_limit is not None or velocity_limit is not None:
        if not hasattr(arm, "with_limits"):
            raise InvalidInputError(f"{arm.name} cannot take new limits (no with_limits method)")
        arm = arm.with_limits(effort=torque_limit, velocity=velocity_limit)
    kind = task_kind(arm)
    targets = as_targets(arm, targets)
    overrides: dict[str, Any] = {name: value for name, value in (
        ("seeds", seeds), ("max_step", max_step), ("max_turn", max_turn), ("max_length", max_length)) if value is not None}
    if options is not None and not isinstance(options, TraceOptions):
        raise InvalidInputError(f"options must be a TraceOptions, got {type(options).__name__}")
    settings = AtlasOptions(dataclasses.replace(options or TraceOptions(), **overrides), chunk_size=chunk_size)
    resolve_table_format(table_format)  # fail before the work, not after it
    key = fingerprint(arm, settings)
    keys = (key, legacy_fingerprint(arm, settings))
    metadata = run_metadata(arm, kind, len(targets), settings, key, provenance)
    size = int(settings.chunk_size)
    chunks = [Chunk(i, start, targets[start:start + size]) for i, start in enumerate(range(0, len(targets), size))]
    folder = Path(out_dir) if out_dir is not None else None

    with contextlib.ExitStack() as stack:
        if folder is not None:
            _make_folder(folder / CHUNK_DIRECTORY)
            stack.enter_context(locked_folder(folder))
        done = _resumed_chunks(folder, chunks, keys) if resume else {}
        if folder is not None:
            _remove_stale_chunks(folder, len(chunks))
        resumed = sum(len(rows) for rows in done.values())
        _compute(arm, chunks, done, key, settings, folder, executor, scheduler, workers, progress, on_chunk,
                 resumed)
        results = tuple(row for index in range(len(chunks)) for row in done[index])
        result = Atlas(arm_name=arm.name, task_kind=kind, targets=targets, results=results, options=settings,
                       fingerprint=key, resumed=resumed, metadata=metadata)
        if folder is not None:
            result = dataclasses.replace(result, files=result.write(folder, table_format))
    return result


def _make_folder(chunks: Path) -> None:
    """Create the atlas folder and its chunk folder (the atlas folder's parent must exist)."""
    try:
        chunks.parent.mkdir(exist_ok=True)
        chunks.mkdir(exist_ok=True)
    except OSError as exc:
        raise OutputError(f"cannot create the atlas folder {chunks.parent}: {exc.strerror or exc}; "
                          "choose a writable folder whose parent exists") from exc


def _resumed_chunks(folder: Path | None, chunks: list[Chunk],
                    keys: tuple[str, str | None]) -> dict[int, tuple[TargetResult, ...]]:
    """Chunks already in ``folder`` from a run with the same fingerprint (or its old-layout one) and targets."""
    done: dict[int, tuple[TargetResult, ...]] = {}
    if folder is None:
        return done
    for chunk in chunks:
        path = chunk_path(folder, chunk.index)
        if path.is_file():
            for key in keys:
                rows = None if key is None else read_chunk(path, key, chunk)
                if rows is not None:
                    done[chunk.index] = rows
                    break
    return done


def _compute(arm: Arm, chunks: list[Chunk], done: dict[int, tuple[TargetResult, ...]], key: str,
             options: AtlasOptions, folder: Path | None, executor: Any, scheduler: Any, workers: int | None,
             progress: bool, on_chunk: ChunkCallback | None, resumed: int) -> None:
    """Compute every chunk not in ``done`` into it, writing each to ``folder`` as it arrives."""
    from tqdm.auto import tqdm

    pending = [chunk for chunk in chunks if chunk.index not in done]
    if folder is not None:
        remove_stale_parts(folder)
        remove_stale_parts(folder / CHUNK_DIRECTORY)
    total = sum(len(chunk.targets) for chunk in chunks)
    with tqdm(total=total, initial=resumed, unit="target", desc=f"atlas {arm.name}",
              disable=not progress, dynamic_ncols=True) as bar:

        def finished(chunk: Chunk, rows: tuple[TargetResult, ...]) -> None:
            if folder is not None:
                write_chunk(chunk_path(folder, chunk.index), key, chunk, rows)
            done[chunk.index] = rows
            bar.update(len(rows))
            if on_chunk is not None:
                on_chunk(chunk.index, rows)

        if not pending:
            return
        engine = open_engine(executor, scheduler, workers, len(pending))
        failed = True
        try:
            if engine.executor is None:
                for chunk in pending:
                    finished(chunk, compute_chunk(arm, chunk, options))
            else:
                import concurrent.futures as futures

                blob = pickle.dumps(arm)
                submitted = {engine.executor.submit(compute_chunk_remote, key, blob, chunk, options): chunk
                             for chunk in pending}
                try:
                    for future in futures.as_completed(submitted):
                        finished(submitted[future], future.result())
                except Exception as exc:
                    if is_lost_worker(exc):
                        raise WorkerLostError(_lost_worker_message(engine.description, folder, len(done),
                                                                   len(chunks))) from exc
                    raise
                finally:
                    for future in submitted:
                        future.cancel()
            failed = False
        finally:
            engine.close(failed)


def _lost_worker_message(where: str, folder: Path | None, saved: int, count: int) -> str:
    head = f"a worker process of the {where} died (killed, or out of memory) while computing the atlas"
    if folder is None:
        return (f"{head}; {saved} of {count} chunks were computed but not kept: give out_dir (--out) "
                "so that a rerun resumes from the chunks already done")
    return (f"{head}; {saved} of {count} chunks are saved in {folder / CHUNK_DIRECTORY}: run the same "
            "command again to resume from them")


def _remove_stale_chunks(folder: Path, count: int) -> None:
    """Delete chunk files beyond this run's chunk count (left by a run with other targets)."""
    directory = folder / CHUNK_DIRECTORY
    if not directory.is_dir():
        return
    for path in directory.iterdir():
        match = CHUNK_NAME.fullmatch(path.name)
        if match and int(match.group(1)) >= count:
            path.unlink(missing_ok=True)


def load_table(path: str | os.PathLike[str]) -> dict[str, np.ndarray]:
    """Read back a table written by :meth:`Atlas.write` (``.parquet``, ``.npz`` or ``.csv``) as columns."""
    target = Path(path)
    if not target.is_file():
        raise InvalidInputError(f"no atlas table at {target}")
    if target.suffix == ".npz":
        with np.load(target, allow_pickle=False) as data:
            return {name: data[name] for name in data.files if name != "metadata"}
    if target.suffix == ".parquet":
        try:
            import pyarrow.parquet as pq
        except ImportError:
            raise MissingDependencyError("reading Parquet needs pyarrow: pip install pyarrow") from None
        table = pq.read_table(target)
        return {name: table.column(name).to_numpy(zero_copy_only=False) for name in table.column_names}
    if target.suffix == ".csv":
        import csv

        with target.open(newline="", encoding="utf-8") as stream:
            rows = list(csv.reader(stream))
        header, body = rows[0], rows[1:]
        out = {}
        for position, name in enumerate(header):
            values = [row[position] for row in body]
            if name in STRING_COLUMNS:
                out[name] = np.array(values, dtype=np.str_)
            elif name in BOOLEAN_COLUMNS:
                out[name] = np.array([value == "True" for value in values])
            elif name in INTEGER_COLUMNS:
                out[name] = np.array([int(value) for value in values], dtype=np.int64)
            else:
                out[name] = np.array([float(value) for value in values])
        return out
    raise InvalidInputError(f"unknown atlas table format {target.suffix!r}: expected .parquet, .npz or .csv")


__all__ = [
    "Atlas", "AtlasFiles", "AtlasOptions", "TargetResult", "RESULT_COLUMNS", "as_targets", "atlas",
    "fingerprint", "grid", "load_table", "position_grid", "poses_at", "reachable_radii", "target_coordinates",
    "task_kind",
]
