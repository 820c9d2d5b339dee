"""The bench's frozen result: one row per law x arm x pose x test, and the statistics the summary quotes.

Every row holds the predicted and the simulated value, the pose (``q``), the seed and the versions of
selfmotion, MuJoCo and Pinocchio. The statistics per law and arm and test (:meth:`BenchResult.statistics`):
median and 90th percentile of the simulated value; the prediction's median relative error
``|p - s| / |s|`` and ``R^2 = 1 - sum (s - p)^2 / sum (s - mean s)^2`` over the rows with both values.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Sequence

import numpy as np
from .._version import __version__
from ..io import write_csv
from ..result_table import Table, fields_summary
from ..errors import MissingDependencyError
from ..io import write_bytes

#: The table's columns, in order.
COLUMNS = ("law", "arm", "pose", "test", "predicted", "simulated", "relative_error", "met", "note", "control_rate",
           "sim_seconds", "predict_seconds", "trace_seconds", "seed", "q", "selfmotion_version", "mujoco_version",
           "pinocchio_version")


def versions() -> dict[str, str]:
    """The versions of selfmotion, MuJoCo and Pinocchio in this process."""

    out = {"selfmotion": str(__version__)}
    for name in ("mujoco", "pinocchio"):
        try:
            module = __import__(name)
            out[name] = str(getattr(module, "__version__", "unknown"))
        except ImportError:
            out[name] = "not installed"
    return out


def relative_error(predicted: float, simulated: float) -> float:
    """``|p - s| / |s|``; NaN where either is missing or ``s = 0``."""
    if not (np.isfinite(predicted) and np.isfinite(simulated)) or simulated == 0:
        return float("nan")
    return float(abs(predicted - simulated) / abs(simulated))


def r_squared(predicted: Any, simulated: Any) -> float:
    """``1 - sum (s - p)^2 / sum (s - mean s)^2`` (NaN with fewer than 2 pairs or no spread)."""
    p, s = np.asarray(predicted, dtype=float), np.asarray(simulated, dtype=float)
    if s.size < 2:
        return float("nan")
    spread = float(np.sum((s - s.mean()) ** 2))
    return float("nan") if spread == 0 else 1.0 - float(np.sum((s - p) ** 2)) / spread


@dataclass(frozen=True)
class Statistic:
    """One test of one law on one arm (or all arms: ``arm = "all"``) over its poses."""

    law: str
    arm: str
    test: str
    runs: int
    pairs: int
    median: float
    p90: float
    median_relative_error: float
    r_squared: float
    met: int
    judged: int


@dataclass(frozen=True, eq=False)
class BenchResult:
    """The table (``rows``: a dict per row, keys :data:`COLUMNS`) and how it was made.

    Attributes:
        rows: the table.  laws, arms: as run.  poses: per arm.  seed: the pose seed.
        options: the tests' settings.  versions: of selfmotion, MuJoCo, Pinocchio.
        resumed: cases read back from an earlier run's chunks.  wall_seconds: this run's time.  engine: where it ran.
    """

    rows: tuple[dict[str, Any], ...] = field(repr=False)
    laws: tuple[str, ...]
    arms: tuple[str, ...]
    poses: int
    seed: int
    options: dict[str, Any]
    versions: dict[str, str]
    resumed: int
    wall_seconds: float
    engine: str

    @classmethod
    def from_rows(cls, rows: Sequence[dict[str, Any]], cases: Sequence[tuple[str, str, int, list[float]]],
                  spec: dict[str, Any], *, resumed: int, wall_seconds: float, engine: str) -> "BenchResult":
        poses = {(arm, pose): q for arm, _, pose, q in cases}
        seen = spec["versions"]
        table = []
        for row in rows:
            full = dict(row)
            full["relative_error"] = relative_error(row["predicted"], row["simulated"])
            full.setdefault("trace_seconds", float("nan"))  # a chunk written before the column
            full["seed"] = spec["seed"]
            full["q"] = json.dumps([round(v, 12) for v in poses[(row["arm"], row["pose"])]])
            full["selfmotion_version"], full["mujoco_version"] = seen["selfmotion"], seen["mujoco"]
            full["pinocchio_version"] = seen["pinocchio"]
            table.append({name: full[name] for name in COLUMNS})
        count = max((pose for _, _, pose, _ in cases), default=-1) + 1
        return cls(rows=tuple(table), laws=tuple(spec["laws"]), arms=tuple(spec["arms"]), poses=count,
                   seed=int(spec["seed"]), options=dict(spec["options"]), versions=dict(seen), resumed=resumed,
                   wall_seconds=float(wall_seconds), engine=engine)

    def select(self, **match: Any) -> list[dict[str, Any]]:
        """The rows whose columns equal ``match`` (``law="franka-ros", test="drift"``)."""
        return [row for row in self.rows if all(row[key] == value for key, value in match.items())]

    def column(self, name: str, **match: Any) -> np.ndarray:
        return np.array([row[name] for row in self.select(**match)], dtype=float)

    def statistic(self, law: str, arm: str, test: str) -> Statistic:
        """:class:`Statistic` of ``test`` for ``law`` on ``arm`` (``"all"``: every arm)."""
        match = {"law": law, "test": test} | ({} if arm == "all" else {"arm": arm})
        rows = self.select(**match)
        s = np.array([r["simulated"] for r in rows], dtype=float)
        p = np.array([r["predicted"] for r in rows], dtype=float)
        both = np.isfinite(s) & np.isfinite(p)
        finite = s[np.isfinite(s)]
        errors = np.array([r["relative_error"] for r in rows], dtype=float)
        errors = errors[np.isfinite(errors)]
        judged = [r["met"] for r in rows if r["met"] is not None]
        return Statistic(law=law, arm=arm, test=test, runs=len(rows), pairs=int(both.sum()),
                         median=float(np.median(finite)) if finite.size else float("nan"),
                         p90=float(np.quantile(finite, 0.9)) if finite.size else float("nan"),
                         median_relative_error=float(np.median(errors)) if errors.size else float("nan"),
                         r_squared=r_squared(p[both], s[both]), met=int(sum(bool(m) for m in judged)),
                         judged=len(judged))

    @property
    def tests(self) -> tuple[str, ...]:
        """The tests of the rows, in order of first appearance."""
        return tuple(dict.fromkeys(row["test"] for row in self.rows))

    def summary(self) -> dict[str, Any]:
        """How the bench ran (``wall_seconds`` s; ``options`` as given), ``rows`` (a count), ``tests`` and
        the :class:`Statistic` of every law and test over all arms (``median``/``p90`` in the test's unit)."""
        statistics = [fields_summary(self.statistic(law, "all", test)) for law in self.laws for test in self.tests]
        return {**fields_summary(self, skip=("rows",)), "rows": len(self.rows), "tests": list(self.tests),
                "statistics": statistics}

    def table(self) -> Table:
        """The numeric columns, one row per row of ``rows``: ``law_index``/``arm_index``/``test_index`` (into
        ``laws``, ``arms``, :attr:`tests`), ``pose``, ``predicted`` and ``simulated`` (the test's own unit,
        docs/benchmarks.md), ``relative_error`` (1), ``met`` (0/1, NaN: not judged), ``control_rate`` (Hz),
        ``sim_seconds``/``predict_seconds``/``trace_seconds`` (s), ``seed``. The full table with the text columns: :meth:`write_csv`."""
        tests = self.tests
        names = ("law_index", "arm_index", "test_index", "pose", "predicted", "simulated", "relative_error", "met",
                 "control_rate", "sim_seconds", "predict_seconds", "trace_seconds", "seed")
        units = ("1", "1", "1", "1", "test unit", "test unit", "1", "1", "Hz", "s", "s", "s", "1")

        def number(value: Any) -> float:
            return float("nan") if value is None else float(value)

        values = [[self.laws.index(row["law"]) if row["law"] in self.laws else float("nan"),
                   self.arms.index(row["arm"]) if row["arm"] in self.arms else float("nan"), tests.index(row["test"]),
                   *(number(row[name]) for name in names[3:])] for row in self.rows]
        return Table(names, units, np.array(values, dtype=float).reshape(len(self.rows), len(names)))

    def write_csv(self, path: str | Path) -> Path:
        """The table as CSV (written whole or not at all)."""

        return write_csv(path, COLUMNS, ([row[name] for name in COLUMNS] for row in self.rows))

    def write_parquet(self, path: str | Path) -> Path:
        """The table as Parquet (needs pyarrow: ``pip install pyarrow``)."""

        try:
            import pyarrow as pa
            import pyarrow.parquet as pq
        except ImportError:
            raise MissingDependencyError("Parquet output needs pyarrow: pip install pyarrow (or write CSV)") from None
        table = pa.table({name: [row[name] for row in self.rows] for name in COLUMNS})
        sink = pa.BufferOutputStream()
        pq.write_table(table, sink)
        return write_bytes(path, sink.getvalue().to_pybytes())
