"""Workspace atlas: the self-motion kinetics of every target of a workspace grid.

For each tip target the atlas traces every self-motion curve that reaches it
(:func:`selfmotion.tracing.trace_all`) and keeps one row of summary numbers
(:class:`TargetResult`), so that maps over the workspace show where
self-motion is expensive (curvature, sustaining torque, eqs 12-17), where
torque minimization is unstable (E/F points and the sign of ``k``, eqs 19-24)
and how much speed one lap gains (the speed law, ``exp(+-loop integral of k)``).

A target with several disjoint curves gets one row that aggregates them:

* sums: ``curves``, ``samples``, ``length`` (total arc length, rad),
  ``stable_points`` (E), ``unstable_points`` (F), ``singular_points``;
* extremes: ``curvature_min``/``curvature_max`` (|kappa|, 1/rad) and
  ``sustaining_torque_max`` (|t|, N m at 1 rad/s) over every sample of every
  curve; ``lap_factor_plus``/``lap_factor_minus``: the largest per-lap speed
  factor over the closed curves travelled along ``+u``/``-u`` (>1: the speed
  grows every lap); ``max_speed``: the largest self-motion speed (rad/s)
  sustainable along *all* of every curve, ``min`` over the samples of
  ``kinetics.max_speed.overall`` under the arm's limits (NaN without limits,
  0 where somewhere gravity alone exceeds a torque limit);
* arc-length weighted means: ``unstable_fraction_plus``/``_minus``, the
  fraction of the total arc length where travel along ``+u``/``-u`` is
  unstable under torque minimization (``k < 0`` resp. ``k > 0``);
  ``within_limits_fraction``: the fraction of all samples inside the joint
  position limits (curves are traced through the limits, not clipped).

``status`` is ``"ok"``, ``"point"`` (the target is on the workspace boundary:
its self-motion is a single singular configuration), ``"unreachable"``,
``"singular"`` (a curve could not be started or followed off a singular
configuration) or ``"error: <ExceptionClass>"``; ``reason`` says why. A
failing target never stops the others.

The work is split into chunks of consecutive targets submitted to a
``concurrent.futures``-style executor: a local
:class:`~concurrent.futures.ProcessPoolExecutor` by default, or a Dask cluster
(``scheduler="tcp://host:port"``, via ``distributed.Client(address).get_executor()``).
Each target's computation is deterministic (fixed inverse-kinematics seeds),
so serial, local-parallel and Dask runs give the same table to the last bit.
With ``out_dir`` every chunk is written whole (atomically) as
``chunks/chunk-NNNNN.npz`` with its targets and a fingerprint of the arm and
options; a later run skips every chunk whose file holds the same targets under
the same fingerprint.
"""

from __future__ import annotations

import concurrent.futures as futures
import dataclasses
import hashlib
import io as _io
import math
import os
import pickle
import re
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .errors import InvalidInputError, MissingDependencyError, SingularConfigurationError, UnreachableTargetError
from .robots.base import Arm

Array = NDArray[np.float64]

#: Bumped when the chunk file layout or a column's meaning changes (old chunks are then recomputed).
FORMAT_VERSION = 1
#: Targets per chunk when not given: small enough to balance two workers on ~100 targets.
DEFAULT_CHUNK_SIZE = 4
CHUNK_DIRECTORY = "chunks"
_CHUNK_NAME = re.compile(r"chunk-(\d{5,})\.npz")


# -- options and results ---------------------------------------------------------


@dataclass(frozen=True)
class AtlasOptions:
    """How each target is analysed (part of the fingerprint that resuming checks).

    Attributes:
        seeds: inverse-kinematics starts per target (deterministic, see :func:`selfmotion.ik.seeds`).
        max_step: largest arc-length step of the tracer, rad.
        max_turn: largest turn of the tangent per step, rad.
        max_length: stop tracing a curve after this arc length, rad.
        chunk_size: targets per chunk (per submitted job and per chunk file).
    """

    seeds: int = 24
    max_step: float = 0.04
    max_turn: float = 0.04
    max_length: float = 500.0
    chunk_size: int = DEFAULT_CHUNK_SIZE

    def __post_init__(self) -> None:
        if not (isinstance(self.seeds, (int, np.integer)) and self.seeds >= 1):
            raise InvalidInputError(f"seeds must be a positive integer, got {self.seeds!r}")
        if not (isinstance(self.chunk_size, (int, np.integer)) and self.chunk_size >= 1):
            raise InvalidInputError(f"chunk_size must be a positive integer, got {self.chunk_size!r}")
        for name in ("max_step", "max_turn", "max_length"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float, np.floating)) and math.isfinite(value) and value > 0):
                raise InvalidInputError(f"{name} must be a finite positive number, got {value!r}")

    def trace_options(self) -> dict[str, float]:
        """Keywords for :func:`selfmotion.tracing.trace_all`."""
        return {"max_step": float(self.max_step), "max_turn": float(self.max_turn),
                "max_length": float(self.max_length)}


@dataclass(frozen=True)
class TargetResult:
    """Summary of every self-motion curve reaching one target (see the module doc for the aggregation).

    Attributes:
        index: position of the target in the atlas's target list.
        status: "ok", "point", "unreachable", "singular" or "error: <ExceptionClass>".
        reason: why the status is not "ok" (empty when it is).
        curves: number of disjoint self-motion curves (a boundary point counts as 1).
        closed: whether every curve closed on itself.
        samples: samples over all curves.
        length: total arc length of the curves, rad.
        curvature_min: smallest |kappa| over all samples, 1/rad (eq 12/13).
        curvature_max: largest |kappa| over all samples, 1/rad.
        sustaining_torque_max: largest |t| = |H kappa + c(q, u)| over all samples,
            N m at 1 rad/s (eq 15-17; scales with speed squared).
        stable_points: number of E points (k crosses zero upward along +u).
        unstable_points: number of F points (k crosses zero downward).
        singular_points: number of singular configurations the curves pass through.
        unstable_fraction_plus: fraction of the total arc length where travel along +u is unstable (k < 0).
        unstable_fraction_minus: the same for travel along -u (k > 0).
        lap_factor_plus: largest per-lap speed factor exp(-loop integral of k) travelling along +u
            over the closed curves (NaN if none closed).
        lap_factor_minus: largest exp(+loop integral of k), travelling along -u.
        max_speed: largest self-motion speed sustainable along all of every curve under the
            arm's limits, rad/s (NaN without limits; 0 if gravity alone exceeds a torque limit somewhere).
        within_limits_fraction: fraction of the samples inside the joint position limits
            (1 for an arm without them).
    """

    index: int
    status: str
    reason: str
    curves: int = 0
    closed: bool = False
    samples: int = 0
    length: float = math.nan
    curvature_min: float = math.nan
    curvature_max: float = math.nan
    sustaining_torque_max: float = math.nan
    stable_points: int = 0
    unstable_points: int = 0
    singular_points: int = 0
    unstable_fraction_plus: float = math.nan
    unstable_fraction_minus: float = math.nan
    lap_factor_plus: float = math.nan
    lap_factor_minus: float = math.nan
    max_speed: float = math.nan
    within_limits_fraction: float = math.nan


RESULT_COLUMNS: tuple[str, ...] = tuple(f.name for f in fields(TargetResult))
_INTEGER_COLUMNS = {"index", "curves", "samples", "stable_points", "unstable_points", "singular_points"}
_STRING_COLUMNS = {"status", "reason"}
_BOOLEAN_COLUMNS = {"closed"}


def _column_dtype(name: str) -> Any:
    if name in _INTEGER_COLUMNS:
        return np.int64
    if name in _BOOLEAN_COLUMNS:
        return np.bool_
    if name in _STRING_COLUMNS:
        return np.str_
    return np.float64


@dataclass(frozen=True)
class AtlasFiles:
    """Files written by :meth:`Atlas.write`.

    Attributes:
        csv: the table as CSV.
        table: the table as Parquet (``table_format == "parquet"``) or NPZ (``"npz"``).
        table_format: "parquet" (pyarrow installed) or "npz".
        manifest: the run's parameters and fingerprint (JSON).
    """

    csv: Path
    table: Path
    table_format: str
    manifest: Path


@dataclass(frozen=True, eq=False)
class Atlas:
    """The result of :func:`atlas`: one :class:`TargetResult` per target, in target order.

    Attributes:
        arm_name: the arm's name.
        task_kind: "planar" (targets (T, 2), m), "position" ((T, 3), m) or "pose" ((T, 4, 4)).
        targets: the targets, in order.
        results: one row per target.
        options: the analysis options.
        fingerprint: SHA-256 of the arm and options (what resuming checks, with each chunk's targets).
        resumed: number of targets read back from chunk files instead of computed.
        files: the files written to ``out_dir`` (``None`` without one).
    """

    arm_name: str
    task_kind: str
    targets: Array
    results: tuple[TargetResult, ...]
    options: AtlasOptions
    fingerprint: str
    resumed: int = 0
    files: AtlasFiles | None = None

    def __len__(self) -> int:
        return len(self.results)

    @property
    def target_columns(self) -> tuple[str, ...]:
        """Names of the target coordinate columns.

        x, y (m); then z (m) for URDF arms; then roll, pitch, yaw (rad, xyz Euler) for poses.
        """
        return {"planar": ("x", "y"), "position": ("x", "y", "z"),
                "pose": ("x", "y", "z", "roll", "pitch", "yaw")}[self.task_kind]

    @property
    def columns(self) -> tuple[str, ...]:
        """Column names of :attr:`table`, in order."""
        return ("index",) + self.target_columns + RESULT_COLUMNS[1:]

    @property
    def table(self) -> dict[str, np.ndarray]:
        """The table column by column: name -> array of length T (see :attr:`columns`)."""
        out: dict[str, np.ndarray] = {"index": np.arange(len(self.results), dtype=np.int64)}
        coordinates = target_coordinates(self.targets, self.task_kind)
        for position, name in enumerate(self.target_columns):
            out[name] = coordinates[:, position]
        for name in RESULT_COLUMNS[1:]:
            out[name] = np.array([getattr(row, name) for row in self.results], dtype=_column_dtype(name))
        return out

    def column(self, name: str) -> np.ndarray:
        """One column of :attr:`table`."""
        if name not in self.columns:
            raise InvalidInputError(f"the atlas has no column {name!r}; columns: {', '.join(self.columns)}")
        return self.table[name]

    def status_counts(self) -> dict[str, int]:
        """How many targets have each status."""
        counts: dict[str, int] = {}
        for row in self.results:
            counts[row.status] = counts.get(row.status, 0) + 1
        return dict(sorted(counts.items()))

    def write(self, out_dir: str | os.PathLike[str], table_format: str = "auto") -> AtlasFiles:
        """Write ``atlas.csv``, ``atlas.parquet`` (or ``atlas.npz``) and ``manifest.json`` atomically.

        ``table_format`` is "parquet" (needs pyarrow), "npz", or "auto": Parquet
        if pyarrow is installed, otherwise NPZ.
        """
        from .io import write_bytes, write_csv, write_json

        folder = Path(out_dir)
        fmt = _table_format(table_format)
        table = self.table
        names = list(self.columns)
        csv_path = write_csv(folder / "atlas.csv", names, zip(*(table[name].tolist() for name in names)))
        if fmt == "parquet":
            table_path = write_bytes(folder / "atlas.parquet", _parquet_bytes(table, names))
        else:
            buffer = _io.BytesIO()
            np.savez(buffer, **table)
            table_path = write_bytes(folder / "atlas.npz", buffer.getvalue())
        manifest = write_json(folder / "manifest.json", _manifest(self.arm_name, self.task_kind, len(self.targets),
                                                                  self.options, self.fingerprint))
        return AtlasFiles(csv=csv_path, table=table_path, table_format=fmt, manifest=manifest)


def _table_format(requested: str) -> str:
    if requested not in ("auto", "parquet", "npz"):
        raise InvalidInputError(f"table_format must be 'auto', 'parquet' or 'npz', got {requested!r}")
    if requested == "npz":
        return "npz"
    try:
        import pyarrow  # noqa: F401
    except ImportError:
        if requested == "parquet":
            raise MissingDependencyError(
                "writing Parquet needs pyarrow: pip install pyarrow (or use table_format='npz')"
            ) from None
        return "npz"
    return "parquet"


def _parquet_bytes(table: Mapping[str, np.ndarray], names: Sequence[str]) -> bytes:
    import pyarrow as pa
    import pyarrow.parquet as pq

    buffer = pa.BufferOutputStream()
    pq.write_table(pa.table({name: table[name] for name in names}), buffer)
    return buffer.getvalue().to_pybytes()


def _manifest(arm_name: str, task_kind: str, count: int, options: AtlasOptions, fingerprint: str) -> dict[str, Any]:
    from . import __version__

    return {"format_version": FORMAT_VERSION, "selfmotion_version": __version__, "arm": arm_name,
            "task_kind": task_kind, "targets": count, "options": dataclasses.asdict(options),
            "fingerprint": fingerprint, "chunk_files": f"{CHUNK_DIRECTORY}/chunk-NNNNN.npz"}


# -- targets -----------------------------------------------------------------------


def task_kind(arm: Arm) -> str:
    """"planar" (2D tip position), "position" (3D) or "pose" (6D) from the arm's task dimension."""
    kinds = {2: "planar", 3: "position", 6: "pose"}
    if arm.m not in kinds:
        raise InvalidInputError(f"{arm.name} has a task of dimension {arm.m}; the atlas handles m = 2, 3 or 6")
    return kinds[arm.m]


def as_targets(arm: Arm, targets: ArrayLike) -> Array:
    """Validated targets: (T, 2) or (T, 3) positions in m, or (T, 4, 4) homogeneous poses."""
    kind = task_kind(arm)
    try:
        array = np.array(targets, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"targets must be numeric arrays, got {type(targets).__name__}") from exc
    if kind == "pose":
        if array.ndim == 2 and array.shape == (4, 4):
            array = array[None]
        if array.ndim != 3 or array.shape[1:] != (4, 4):
            raise InvalidInputError(
                f"{arm.name} holds the 6D pose of its tip: give targets as 4x4 homogeneous matrices, shape (T, 4, 4), "
                f"got shape {array.shape} (use poses_at(positions, rotation) for positions with a fixed orientation)"
            )
        rotations = array[:, :3, :3]
        orthonormal = np.allclose(np.einsum("tji,tjk->tik", rotations, rotations), np.eye(3), atol=1e-6)
        if not orthonormal or np.any(np.linalg.det(rotations) < 0) or not np.allclose(array[:, 3], [0, 0, 0, 1]):
            raise InvalidInputError("every pose target needs a rotation block (orthonormal, det +1) and last row 0 0 0 1")
    else:
        if array.ndim == 1 and array.size == arm.m:
            array = array[None]
        if array.ndim != 2 or array.shape[1] != arm.m:
            raise InvalidInputError(
                f"targets of {arm.name} are tip positions: shape (T, {arm.m}) in m, got shape {array.shape}"
            )
    if array.shape[0] == 0:
        raise InvalidInputError("the atlas needs at least one target")
    if not np.all(np.isfinite(array)):
        raise InvalidInputError("targets contain NaN or infinite values")
    return array


def target_coordinates(targets: Array, kind: str) -> Array:
    """Table coordinates of each target: positions as they are; poses as x, y, z, roll, pitch, yaw (xyz Euler)."""
    if kind != "pose":
        return targets
    from scipy.spatial.transform import Rotation

    angles = Rotation.from_matrix(targets[:, :3, :3]).as_euler("xyz")
    return np.hstack([targets[:, :3, 3], angles])


def grid(arm: Any, resolution: int, *, margin: float = 0.1) -> Array:
    """Tip targets (T, 2), m, on a square lattice over the disc that a planar arm can reach.

    The lattice has ``resolution`` points per side over ``[-R', R']^2`` with
    ``R' = (1 + margin) * reach``; points farther than ``R'`` from the base are
    dropped. Targets outside the reachable annulus (``r_min <= |x| <= reach``,
    ``r_min = max(0, 2 max(l) - sum(l))``) are kept: the atlas records them as
    unreachable.
    """
    from .robots.planar import PlanarArm

    if not isinstance(arm, PlanarArm):
        raise InvalidInputError(
            f"grid() makes targets for planar arms; for {getattr(arm, 'name', arm)!r} use position_grid() "
            "and poses_at() (a grid of positions with a fixed orientation)"
        )
    if not (isinstance(resolution, (int, np.integer)) and resolution >= 2):
        raise InvalidInputError(f"resolution must be an integer >= 2 (points per side), got {resolution!r}")
    if not (math.isfinite(margin) and margin >= 0):
        raise InvalidInputError(f"margin must be a finite non-negative number, got {margin!r}")
    extent = (1.0 + margin) * arm.reach
    axis = np.linspace(-extent, extent, int(resolution))
    x, y = np.meshgrid(axis, axis, indexing="xy")
    points = np.column_stack([x.ravel(), y.ravel()])
    keep = np.hypot(points[:, 0], points[:, 1]) <= extent * (1.0 + 1e-12)
    return points[keep]


def reachable_radii(arm: Any) -> tuple[float, float]:
    """Inner and outer radius (m) of the annulus a planar arm's tip reaches."""
    lengths = np.asarray(arm.lengths, dtype=float)
    return max(0.0, 2.0 * float(lengths.max()) - float(lengths.sum())), float(lengths.sum())


def position_grid(x: ArrayLike, y: ArrayLike, z: ArrayLike) -> Array:
    """Every combination of the coordinates ``x``, ``y``, ``z`` (1-D arrays or scalars, m): shape (T, 3), x fastest."""
    axes = [np.atleast_1d(np.asarray(values, dtype=float)) for values in (x, y, z)]
    for name, values in zip("xyz", axes):
        if values.ndim != 1 or values.size == 0 or not np.all(np.isfinite(values)):
            raise InvalidInputError(f"{name} must be a finite number or a non-empty 1-D list of numbers (m)")
    zz, yy, xx = np.meshgrid(axes[2], axes[1], axes[0], indexing="ij")
    return np.column_stack([xx.ravel(), yy.ravel(), zz.ravel()])


def poses_at(positions: ArrayLike, rotation: ArrayLike) -> Array:
    """Pose targets (T, 4, 4): every position (T, 3), m, with one orientation.

    ``rotation`` is a 3x3 rotation matrix, a 4x4 pose (its rotation block is
    used) or three angles roll, pitch, yaw (rad, xyz Euler, as ``selfmotion trace --target``).
    """
    positions = np.atleast_2d(np.asarray(positions, dtype=float))
    if positions.ndim != 2 or positions.shape[1] != 3:
        raise InvalidInputError(f"positions must have shape (T, 3) in m, got {positions.shape}")
    matrix = np.asarray(rotation, dtype=float)
    if matrix.shape == (3,):
        from scipy.spatial.transform import Rotation

        matrix = Rotation.from_euler("xyz", matrix).as_matrix()
    elif matrix.shape == (4, 4):
        matrix = matrix[:3, :3]
    if matrix.shape != (3, 3):
        raise InvalidInputError(f"rotation must be 3 angles, a 3x3 matrix or a 4x4 pose, got shape {matrix.shape}")
    poses = np.broadcast_to(np.eye(4), (positions.shape[0], 4, 4)).copy()
    poses[:, :3, :3] = matrix
    poses[:, :3, 3] = positions
    return poses


# -- one target ----------------------------------------------------------------------


def analyze_target(arm: Arm, target: Any, options: AtlasOptions = AtlasOptions(), index: int = 0) -> TargetResult:
    """Trace every self-motion curve reaching ``target`` and summarize them (never raises for a bad target)."""
    from .tracing import trace_all

    try:
        curves = trace_all(arm, target, seeds=int(options.seeds), **options.trace_options())
        return _summarize(arm, curves, index)
    except UnreachableTargetError as exc:
        return TargetResult(index, "unreachable", str(exc))
    except SingularConfigurationError as exc:
        return TargetResult(index, "singular", str(exc))
    except Exception as exc:  # recorded, so that one failing target does not stop the atlas
        return TargetResult(index, f"error: {type(exc).__name__}", str(exc) or type(exc).__name__)


def _summarize(arm: Arm, curves: list[Any], index: int) -> TargetResult:
    if not curves:
        return TargetResult(index, "unreachable", "inverse kinematics found no configuration")
    traced = [curve for curve in curves if not curve.is_point]
    if not traced:
        return TargetResult(index, "point", "the target is on the workspace boundary: its self-motion is a single "
                            "singular configuration", curves=len(curves), closed=True,
                            samples=sum(c.samples for c in curves), length=0.0,
                            singular_points=sum(len(c.singular_points) for c in curves))
    summaries = [curve.summary() for curve in traced]
    lengths = np.array([s["length"] for s in summaries])
    total = float(np.sum(lengths))
    fractions = np.array([[s["unstable_fraction"]["+"], s["unstable_fraction"]["-"]] for s in summaries])
    # Plain sums, no BLAS call: the same bits whatever the BLAS build or thread count.
    weighted = np.sum(lengths[:, None] * fractions, axis=0) / total if total > 0 else np.full(2, math.nan)
    laps = np.array([[s["lap_speed_factors"]["+"], s["lap_speed_factors"]["-"]]
                     for s in summaries if s["lap_speed_factors"] is not None]).reshape(-1, 2)
    lap_plus, lap_minus = (float(v) for v in laps.max(axis=0)) if laps.size else (math.nan, math.nan)
    return TargetResult(
        index=index,
        status="ok",
        reason="",
        curves=len(curves),
        closed=all(s["closed"] for s in summaries),
        samples=int(sum(s["samples"] for s in summaries)),
        length=total,
        curvature_min=float(min(s["curvature_min"] for s in summaries)),
        curvature_max=float(max(s["curvature_max"] for s in summaries)),
        sustaining_torque_max=float(max(s["sustaining_torque_norm_max"] for s in summaries)),
        stable_points=int(sum(len(s["stable_points"]) for s in summaries)),
        unstable_points=int(sum(len(s["unstable_points"]) for s in summaries)),
        singular_points=int(sum(len(s["singular_points"]) for s in summaries)),
        unstable_fraction_plus=float(weighted[0]),
        unstable_fraction_minus=float(weighted[1]),
        lap_factor_plus=lap_plus,
        lap_factor_minus=lap_minus,
        max_speed=_max_speed(traced),
        within_limits_fraction=float(sum(s["within_limits_fraction"] * s["samples"] for s in summaries)
                                     / sum(s["samples"] for s in summaries)),
    )


def _max_speed(curves: list[Any]) -> float:
    speeds = [curve.kinetics.max_speed.overall for curve in curves]
    if any(speed is None for speed in speeds):
        return math.nan  # the arm has no velocity or torque limits
    values = np.concatenate([np.atleast_1d(np.asarray(speed, dtype=float)) for speed in speeds])
    # NaN there means even holding still exceeds a torque limit: no speed is sustainable along the curve.
    return float(np.min(np.where(np.isnan(values), 0.0, values)))


# -- chunks --------------------------------------------------------------------------


@dataclass(frozen=True)
class _Chunk:
    index: int
    start: int
    targets: Array


def _compute_chunk(arm: Arm, chunk: _Chunk, options: AtlasOptions) -> tuple[TargetResult, ...]:
    return tuple(analyze_target(arm, target, options, chunk.start + offset)
                 for offset, target in enumerate(chunk.targets))


#: Arms unpickled in this (worker) process, by fingerprint: each chunk ships the arm's bytes,
#: but a worker rebuilds it (a URDF arm re-parses its model) only once.
_WORKER_ARMS: dict[str, Arm] = {}


def _compute_chunk_remote(
    arm_key: str, arm_blob: bytes, chunk: _Chunk, options: AtlasOptions
) -> tuple[TargetResult, ...]:
    arm = _WORKER_ARMS.get(arm_key)
    if arm is None:
        if len(_WORKER_ARMS) >= 4:
            _WORKER_ARMS.clear()
        arm = _WORKER_ARMS[arm_key] = pickle.loads(arm_blob)
    return _compute_chunk(arm, chunk, options)


def _chunk_path(out_dir: Path, index: int) -> Path:
    return out_dir / CHUNK_DIRECTORY / f"chunk-{index:05d}.npz"


def _write_chunk(path: Path, fingerprint: str, chunk: _Chunk, results: Sequence[TargetResult]) -> None:
    from .io import write_bytes

    columns = {name: np.array([getattr(row, name) for row in results], dtype=_column_dtype(name))
               for name in RESULT_COLUMNS}
    buffer = _io.BytesIO()
    np.savez(buffer, fingerprint=np.array(fingerprint), chunk=np.array(chunk.index), targets=chunk.targets, **columns)
    write_bytes(path, buffer.getvalue())


def _read_chunk(path: Path, fingerprint: str, chunk: _Chunk) -> tuple[TargetResult, ...] | None:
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


# -- fingerprint ---------------------------------------------------------------------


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

    Each chunk file also stores its own targets, so a run over more (or other)
    targets still reuses the chunks whose targets are unchanged.
    """
    from . import __version__

    sink = hashlib.sha256()
    _digest({"format": FORMAT_VERSION, "selfmotion": __version__, "arm_type": type(arm).__qualname__,
             "arm": arm, "options": dataclasses.asdict(options)}, sink)
    return sink.hexdigest()


# -- executors -----------------------------------------------------------------------


@dataclass
class _Engine:
    executor: Any  # None: run in this process
    description: str
    close: Callable[[bool], None] = field(default=lambda failed: None)


def _dask_engine(scheduler: Any) -> _Engine:
    try:
        from distributed import Client
    except ImportError:
        raise MissingDependencyError(
            "running the atlas on a Dask cluster needs dask.distributed: pip install 'dask[distributed]'"
        ) from None
    if isinstance(scheduler, Client):
        return _Engine(scheduler.get_executor(), f"dask {scheduler.scheduler.address}")
    address = getattr(scheduler, "scheduler_address", scheduler)  # a LocalCluster, or an address
    if not isinstance(address, str):
        raise InvalidInputError(
            f"scheduler must be a Dask scheduler address ('tcp://host:port') or Client, got {scheduler!r}"
        )
    try:
        client = Client(address, timeout="20s")
    except OSError as exc:
        raise InvalidInputError(f"cannot connect to the Dask scheduler at {address}: {exc}; start one "
                                "(`dask scheduler` and `dask worker ADDRESS`) or check the address") from exc
    return _Engine(client.get_executor(), f"dask {address}", lambda failed: client.close())


def _engine(executor: Any, scheduler: Any, workers: int | None, chunks: int) -> _Engine:
    if scheduler is not None:
        if executor is not None:
            raise InvalidInputError("give either executor or scheduler (a Dask cluster), not both")
        return _dask_engine(scheduler)
    if isinstance(executor, str) and "://" in executor:
        return _dask_engine(executor)
    if executor == "serial":
        return _Engine(None, "serial")
    if executor is None or executor == "process":
        if workers is not None and not (isinstance(workers, (int, np.integer)) and workers >= 1):
            raise InvalidInputError(f"workers must be a positive integer, got {workers!r}")
        count = int(workers) if workers is not None else (os.cpu_count() or 1)
        count = max(1, min(count, chunks))
        import multiprocessing

        # spawn: no fork of a process that may run threads (tqdm, Dask); the same on every platform.
        pool = futures.ProcessPoolExecutor(max_workers=count, mp_context=multiprocessing.get_context("spawn"))
        return _Engine(pool, f"process pool ({count} worker{'s' if count > 1 else ''})",
                       lambda failed: pool.shutdown(wait=not failed, cancel_futures=True))
    if hasattr(executor, "submit"):
        return _Engine(executor, type(executor).__name__)
    raise InvalidInputError(
        f"executor must be None or 'process' (local process pool), 'serial', a Dask scheduler address "
        f"('tcp://host:port') or a concurrent.futures.Executor, got {executor!r}"
    )


# -- the atlas -----------------------------------------------------------------------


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
    seeds: int = 24,
    max_step: float = 0.04,
    max_turn: float = 0.04,
    max_length: float = 500.0,
    out_dir: str | os.PathLike[str] | None = None,
    resume: bool = True,
    progress: bool = True,
    table_format: str = "auto",
    on_chunk: ChunkCallback | None = None,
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
        seeds: inverse-kinematics starts per target (see :class:`AtlasOptions`).
        max_step: largest arc-length step of the tracer, rad.
        max_turn: largest turn of the tangent per step, rad.
        max_length: stop tracing a curve after this arc length, rad.
        out_dir: folder for chunk files and the final table (``None``: keep in memory).
        resume: reuse chunk files in ``out_dir`` written by a run with the same arm,
            targets and options.
        progress: show a tqdm progress bar (stderr).
        table_format: of the table written to ``out_dir``: "auto", "parquet" or "npz".
        on_chunk: called as ``on_chunk(chunk_index, results)`` in this process after each
            computed chunk has been written; an exception from it stops the atlas
            (chunks written so far stay for a resume).

    Raises:
        InvalidInputError: bad targets or options.
        RedundancyError: the arm's task does not leave exactly one redundant joint.
        MissingDependencyError: a Dask scheduler without dask.distributed installed.
    """
    from .errors import RedundancyError

    if arm.n - arm.m != 1:
        raise RedundancyError(
            f"{arm.name} has redundancy r={arm.n - arm.m}; the atlas traces self-motion curves, which needs r = 1"
        )
    if torque_limit is not None or velocity_limit is not None:
        if not hasattr(arm, "with_limits"):
            raise InvalidInputError(f"{arm.name} cannot take new limits (no with_limits method)")
        arm = arm.with_limits(effort=torque_limit, velocity=velocity_limit)
    kind = task_kind(arm)
    targets = as_targets(arm, targets)
    options = AtlasOptions(seeds=seeds, max_step=max_step, max_turn=max_turn, max_length=max_length,
                           chunk_size=chunk_size)
    _table_format(table_format)  # fail before the work, not after it
    key = fingerprint(arm, options)
    size = int(options.chunk_size)
    chunks = [_Chunk(i, start, targets[start:start + size]) for i, start in enumerate(range(0, len(targets), size))]
    folder = Path(out_dir) if out_dir is not None else None

    done: dict[int, tuple[TargetResult, ...]] = {}
    if folder is not None:
        from .io import write_json

        write_json(folder / "manifest.json", _manifest(arm.name, kind, len(targets), options, key))
        _remove_stale_chunks(folder, len(chunks))
        if resume:
            for chunk in chunks:
                path = _chunk_path(folder, chunk.index)
                if path.is_file():
                    rows = _read_chunk(path, key, chunk)
                    if rows is not None:
                        done[chunk.index] = rows
    resumed = sum(len(rows) for rows in done.values())
    pending = [chunk for chunk in chunks if chunk.index not in done]

    def finished(chunk: _Chunk, rows: tuple[TargetResult, ...]) -> None:
        if folder is not None:
            _write_chunk(_chunk_path(folder, chunk.index), key, chunk, rows)
        done[chunk.index] = rows
        bar.update(len(rows))
        if on_chunk is not None:
            on_chunk(chunk.index, rows)

    from tqdm.auto import tqdm

    with tqdm(total=len(targets), initial=resumed, unit="target", desc=f"atlas {arm.name}",
              disable=not progress, dynamic_ncols=True) as bar:
        if pending:
            engine = _engine(executor, scheduler, workers, len(pending))
            failed = True
            try:
                if engine.executor is None:
                    for chunk in pending:
                        finished(chunk, _compute_chunk(arm, chunk, options))
                else:
                    blob = pickle.dumps(arm)
                    submitted = {engine.executor.submit(_compute_chunk_remote, key, blob, chunk, options): chunk
                                 for chunk in pending}
                    try:
                        for future in futures.as_completed(submitted):
                            finished(submitted[future], future.result())
                    finally:
                        for future in submitted:
                            future.cancel()
                failed = False
            finally:
                engine.close(failed)

    results = tuple(row for index in range(len(chunks)) for row in done[index])
    result = Atlas(arm_name=arm.name, task_kind=kind, targets=targets, results=results, options=options,
                   fingerprint=key, resumed=resumed)
    if folder is not None:
        result = dataclasses.replace(result, files=result.write(folder, table_format))
    return result


def _remove_stale_chunks(folder: Path, count: int) -> None:
    """Delete chunk files beyond this run's chunk count (left by a run with other targets)."""
    directory = folder / CHUNK_DIRECTORY
    if not directory.is_dir():
        return
    for path in directory.iterdir():
        match = _CHUNK_NAME.fullmatch(path.name)
        if match and int(match.group(1)) >= count:
            path.unlink(missing_ok=True)


def load_table(path: str | os.PathLike[str]) -> dict[str, np.ndarray]:
    """Read back a table written by :meth:`Atlas.write` (``.parquet``, ``.npz`` or ``.csv``) as columns."""
    target = Path(path)
    if not target.is_file():
        raise InvalidInputError(f"no atlas table at {target}")
    if target.suffix == ".npz":
        with np.load(target, allow_pickle=False) as data:
            return {name: data[name] for name in data.files}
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
            if name in _STRING_COLUMNS:
                out[name] = np.array(values, dtype=np.str_)
            elif name in _BOOLEAN_COLUMNS:
                out[name] = np.array([value == "True" for value in values])
            elif name in _INTEGER_COLUMNS:
                out[name] = np.array([int(value) for value in values], dtype=np.int64)
            else:
                out[name] = np.array([float(value) for value in values])
        return out
    raise InvalidInputError(f"unknown atlas table format {target.suffix!r}: expected .parquet, .npz or .csv")


__all__ = [
    "Atlas", "AtlasFiles", "AtlasOptions", "TargetResult", "RESULT_COLUMNS", "analyze_target", "as_targets", "atlas",
    "fingerprint", "grid", "load_table", "position_grid", "poses_at", "reachable_radii", "target_coordinates",
    "task_kind",
]
