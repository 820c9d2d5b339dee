"""Atlas options, per-target results, the table and its files."""


from __future__ import annotations

import dataclasses
import io as _io
import json
import math
import os
import re
from collections import Counter
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from ..curves.continuation import TraceOptions
from .._version import __version__
from ..errors import InvalidInputError, MissingDependencyError
from ..io import OutputError, to_jsonable, write_bytes, write_csv, write_json
from ..result_table import Table, fields_summary, record_table
from ..typing import Array
from .layout import MANIFEST_NAME, METADATA_KEY, file_digest
from .lock import locked_folder
from .targets import target_coordinates

#: Bumped when the chunk file layout or a column's meaning changes (old chunks are then recomputed).
FORMAT_VERSION = 2
#: Targets per chunk when not given: small enough to balance two workers on ~100 targets.
DEFAULT_CHUNK_SIZE = 4
CHUNK_DIRECTORY = "chunks"
#: File names of chunk files inside the ``chunks`` folder (group 1: the chunk index).
CHUNK_NAME = re.compile(r"chunk-(\d{5,})\.npz")


#: The tracer settings that AtlasOptions had as its own fields before it held a TraceOptions (the old layout).
LEGACY_TRACE_FIELDS = ("seeds", "max_step", "max_turn", "max_length")


@dataclass(frozen=True, init=False)
class AtlasOptions:
    """How each target is analysed (part of the fingerprint that resuming checks).

    Attributes:
        trace: the tracer's settings (:class:`~selfmotion.curves.continuation.TraceOptions`, validated there;
            ``seeds`` is the inverse-kinematics starts per target, see :func:`selfmotion.curves.ik.seeds`).
        chunk_size: targets per chunk (per submitted job and per chunk file).

    ``AtlasOptions(seeds=12, max_step=0.02)`` (the old fields ``seeds``, ``max_step``, ``max_turn``,
    ``max_length``) still builds one: a convenience for ``trace=dataclasses.replace(trace, ...)``; the same
    four names read ``trace``'s values.
    """

    trace: TraceOptions
    chunk_size: int

    def __init__(self, trace: TraceOptions | None = None, chunk_size: int = DEFAULT_CHUNK_SIZE, *,
                 seeds: int | None = None, max_step: float | None = None, max_turn: float | None = None,
                 max_length: float | None = None) -> None:
        if trace is None:
            trace = TraceOptions()
        if not isinstance(trace, TraceOptions):
            raise InvalidInputError(f"trace must be a TraceOptions, got {type(trace).__name__}")
        given: dict[str, Any] = {name: value for name, value in (("seeds", seeds), ("max_step", max_step), ("max_turn", max_turn),
                                                 ("max_length", max_length)) if value is not None}
        if not (isinstance(chunk_size, (int, np.integer)) and not isinstance(chunk_size, bool) and chunk_size >= 1):
            raise InvalidInputError(f"chunk_size must be a positive integer, got {chunk_size!r}")
        object.__setattr__(self, "trace", dataclasses.replace(trace, **given) if given else trace)
        object.__setattr__(self, "chunk_size", chunk_size)

    seeds = property(lambda self: self.trace.seeds, doc="``trace.seeds``.")
    max_step = property(lambda self: self.trace.max_step, doc="``trace.max_step``, rad.")
    max_turn = property(lambda self: self.trace.max_turn, doc="``trace.max_turn``, rad.")
    max_length = property(lambda self: self.trace.max_length, doc="``trace.max_length``, rad.")

    def trace_options(self) -> TraceOptions:
        """The tracer's settings for :func:`selfmotion.curves.tracing.trace_all`: ``trace``."""
        return self.trace

    def record(self) -> dict[str, Any]:
        """The JSON record's ``options``, its keys as they always were: ``seeds``, ``max_step``, ``max_turn``,
        ``max_length``, ``chunk_size`` (every :class:`TraceOptions` field is written beside it, as
        ``trace_options``)."""
        return {**{name: getattr(self.trace, name) for name in LEGACY_TRACE_FIELDS}, "chunk_size": self.chunk_size}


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
        length_min: arc length of the shortest traced loop, rad (with ``length_max``: every loop's
            length when a target has one or two).
        length_max: arc length of the longest traced loop, rad.
        within_limits_fraction_min: the smallest per-loop fraction of samples inside the joint limits.
        max_speed_median: arc-length weighted median, over every loop, of the largest constant
            self-motion speed sustainable at each sample, rad/s (``max_speed`` is the minimum).
        loop_integral_min: smallest loop integral of ``k`` (the speed decay rate) over the closed
            loops, travelling along ``+u`` (dimensionless; NaN if none closed; eq 24).
        loop_integral_max: largest loop integral of ``k`` over the closed loops.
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
    length_min: float = math.nan
    length_max: float = math.nan
    within_limits_fraction_min: float = math.nan
    max_speed_median: float = math.nan
    loop_integral_min: float = math.nan
    loop_integral_max: float = math.nan

    def summary(self) -> dict[str, Any]:
        """The fields by name (units in the Attributes)."""
        return fields_summary(self)

    def table(self) -> Table:
        """One row of the numeric fields (the atlas's columns, :data:`COLUMN_UNITS`; ``closed`` 0/1)."""
        return record_table(self, {name: COLUMN_UNITS[name] for name in RESULT_COLUMNS if name not in STRING_COLUMNS})


RESULT_COLUMNS: tuple[str, ...] = tuple(f.name for f in fields(TargetResult))
#: Columns of :class:`TargetResult` that are not floats (in files and tables).
INTEGER_COLUMNS = {"index", "curves", "samples", "stable_points", "unstable_points", "singular_points"}
STRING_COLUMNS = {"status", "reason"}
BOOLEAN_COLUMNS = {"closed"}


def column_dtype(name: str) -> Any:
    """The NumPy dtype of a result column in tables and chunk files."""
    if name in INTEGER_COLUMNS:
        return np.int64
    if name in BOOLEAN_COLUMNS:
        return np.bool_
    if name in STRING_COLUMNS:
        return np.str_
    return np.float64


#: Units of the numeric atlas columns (``closed`` and ``ok`` are 0/1; "at 1 rad/s": per unit speed squared).
COLUMN_UNITS = {
    "index": "1", "x": "m", "y": "m", "z": "m", "roll": "rad", "pitch": "rad", "yaw": "rad", "ok": "1",
    "curves": "1", "closed": "1", "samples": "1", "length": "rad", "curvature_min": "1/rad", "curvature_max": "1/rad",
    "sustaining_torque_max": "N m at 1 rad/s", "stable_points": "1", "unstable_points": "1", "singular_points": "1",
    "unstable_fraction_plus": "1", "unstable_fraction_minus": "1", "lap_factor_plus": "1", "lap_factor_minus": "1",
    "max_speed": "rad/s", "within_limits_fraction": "1", "length_min": "rad", "length_max": "rad",
    "within_limits_fraction_min": "1", "max_speed_median": "rad/s", "loop_integral_min": "1",
    "loop_integral_max": "1",
}


class AtlasColumns(dict[str, np.ndarray]):  # name -> column array, as Atlas.table always was
    """:attr:`Atlas.table`: a dict name -> column; called, the :class:`Table` of the numeric columns, with units.

    The text columns ``status`` and ``reason`` are no float column: the table has ``ok`` (1 where the status is
    "ok") after ``index`` and the target coordinates instead.
    """

    def __call__(self) -> Table:
        names = [name for name in self if name not in STRING_COLUMNS]
        names.insert(names.index("curves"), "ok")
        values = [np.asarray(self["status"] == "ok", dtype=float) if name == "ok" else
                  np.asarray(self[name], dtype=float) for name in names]
        rows = len(self["index"])
        return Table(tuple(names), tuple(COLUMN_UNITS[name] for name in names),
                     np.column_stack(values) if values else np.empty((rows, 0)))


@dataclass(frozen=True)
class AtlasFiles:
    """Files written by :meth:`Atlas.write`.

    Attributes:
        csv: the table as CSV.
        table: the table as Parquet (``table_format == "parquet"``) or NPZ (``"npz"``).
        table_format: "parquet" (pyarrow installed) or "npz".
        manifest: the run's settings and fingerprint and each table's SHA-256 (JSON), written last.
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
        metadata: every setting behind the results (:func:`~selfmotion.atlases.metadata.run_metadata`),
            stored with the tables.
    """

    arm_name: str
    task_kind: str
    targets: Array
    results: tuple[TargetResult, ...]
    options: AtlasOptions
    fingerprint: str
    resumed: int = 0
    files: AtlasFiles | None = None
    metadata: Mapping[str, Any] = field(default_factory=dict)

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
    def table(self) -> AtlasColumns:
        """The table column by column: name -> array of length T (see :attr:`columns`).

        Called, ``atlas.table()`` is the :class:`~selfmotion.result_table.Table` of the numeric columns with
        their units (the result contract); ``atlas.table["status"]`` and the other columns stay as they were.
        """
        out: dict[str, np.ndarray] = {"index": np.arange(len(self.results), dtype=np.int64)}
        coordinates = target_coordinates(self.targets, self.task_kind)
        for position, name in enumerate(self.target_columns):
            out[name] = coordinates[:, position]
        for name in RESULT_COLUMNS[1:]:
            out[name] = np.array([getattr(row, name) for row in self.results], dtype=column_dtype(name))
        return AtlasColumns(out)

    def summary(self) -> dict[str, Any]:
        """``arm``, ``task_kind``, ``targets`` (a count), ``status_counts``, ``resumed``, ``fingerprint``, ``options``
        and the written ``files`` (paths, ``None`` without); per-target numbers: :attr:`table`."""
        files = None if self.files is None else {"csv": str(self.files.csv), "table": str(self.files.table),
                                                 "manifest": str(self.files.manifest)}
        return {"arm": self.arm_name, "task_kind": self.task_kind, "targets": len(self.targets),
                "status_counts": self.status_counts(), "resumed": self.resumed, "fingerprint": self.fingerprint,
                "options": dataclasses.asdict(self.options), "files": files}

    def column(self, name: str) -> np.ndarray:
        """One column of :attr:`table`."""
        if name not in self.columns:
            raise InvalidInputError(f"the atlas has no column {name!r}; columns: {', '.join(self.columns)}")
        return self.table[name]

    def status_counts(self) -> dict[str, int]:
        """How many targets have each status."""
        return dict(sorted(Counter(row.status for row in self.results).items()))

    def describe(self) -> dict[str, Any]:
        """The settings stored with the written tables (see :mod:`selfmotion.atlases.metadata`).

        ``metadata`` as :func:`~selfmotion.atlases.atlas` recorded it, or for an
        atlas built by hand the part known without the arm.
        """
        basic = {"format_version": FORMAT_VERSION, "selfmotion_version": __version__,
                 "fingerprint": self.fingerprint, "arm": self.arm_name, "task_kind": self.task_kind,
                 "targets": len(self.targets), "options": self.options.record(),
                 "trace_options": dataclasses.asdict(self.options.trace)}
        return dict(to_jsonable({**basic, **self.metadata}))

    def write(self, out_dir: str | os.PathLike[str], table_format: str = "auto") -> AtlasFiles:
        """Write ``atlas.csv``, ``atlas.parquet`` (or ``atlas.npz``), then ``manifest.json``, each atomically.

        ``table_format`` is "parquet" (needs pyarrow), "npz", or "auto": Parquet
        if pyarrow is installed, otherwise NPZ. The folder is created if missing
        (its parent must exist). Every table carries :meth:`describe` (Parquet
        key-value metadata, an NPZ entry ``metadata``; the CSV's is its sidecar
        ``manifest.json``). The manifest is removed first and written last, with
        the size and SHA-256 of each table: a folder with a manifest holds that
        run's tables, one without holds an unfinished write. A table of the other
        format left by an earlier run is removed. The folder is locked meanwhile
        (:func:`~selfmotion.atlases.lock.locked_folder`).
        """
        folder = Path(out_dir)
        fmt = resolve_table_format(table_format)
        metadata = self.describe()
        text = json.dumps(metadata, sort_keys=True, allow_nan=False)
        table = self.table
        names = list(self.columns)
        try:
            folder.mkdir(exist_ok=True)
        except OSError as exc:
            raise OutputError(f"cannot write the atlas into {folder}: {exc.strerror or exc}; "
                              "choose a writable folder whose parent exists") from exc
        with locked_folder(folder):  # re-entered when called by atlas(), which holds it
            try:
                for stale in (MANIFEST_NAME, "atlas.npz" if fmt == "parquet" else "atlas.parquet"):
                    (folder / stale).unlink(missing_ok=True)
            except OSError as exc:
                raise OutputError(f"cannot write the atlas into {folder}: {exc.strerror or exc}") from exc
            csv_path = write_csv(folder / "atlas.csv", names, zip(*(table[name].tolist() for name in names)))
            if fmt == "parquet":
                table_path = write_bytes(folder / "atlas.parquet", _parquet_bytes(table, names, text))
            else:
                buffer = _io.BytesIO()
                arrays: dict[str, Any] = {"metadata": np.array(text), **table}
                np.savez(buffer, **arrays)
                table_path = write_bytes(folder / "atlas.npz", buffer.getvalue())
            tables = {path.name: file_digest(path) for path in (csv_path, table_path)}
            manifest = write_json(folder / MANIFEST_NAME, {**metadata, "tables": tables,
                                                           "chunk_files": f"{CHUNK_DIRECTORY}/chunk-NNNNN.npz"})
        return AtlasFiles(csv=csv_path, table=table_path, table_format=fmt, manifest=manifest)


def resolve_table_format(requested: str) -> str:
    """"parquet" or "npz" for a requested "auto", "parquet" or "npz" (auto: Parquet if pyarrow is installed)."""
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


def _parquet_bytes(table: Mapping[str, np.ndarray], names: Sequence[str], metadata: str) -> bytes:
    import pyarrow as pa
    import pyarrow.parquet as pq

    buffer = pa.BufferOutputStream()
    columns = pa.table({name: table[name] for name in names})
    pq.write_table(columns.replace_schema_metadata({METADATA_KEY: metadata}), buffer)
    return buffer.getvalue().to_pybytes()
