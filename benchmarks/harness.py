"""The benchmark harness: sizes, result rows, interleaved median timing, CPU accounting, the machine, the table."""

from __future__ import annotations

import importlib.metadata
import os
import platform
import statistics
import time
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

import selfmotion as sm
from selfmotion.kinematics.linalg import singularity_measure

@dataclass(frozen=True)
class Sizes:
    repeats: int
    planar_batches: tuple[int, ...]
    planar_pinocchio: int
    planar_rtb: int
    planar_rtb_coriolis: int
    panda_loop: int
    panda_rtb: int
    panda_rtb_coriolis: int
    trace_repeats: int
    atlas_targets: int
    atlas_repeats: int


FULL = Sizes(repeats=5, planar_batches=(100_000, 1_000_000), planar_pinocchio=20_000, planar_rtb=2_000,
             planar_rtb_coriolis=200, panda_loop=2_000, panda_rtb=500, panda_rtb_coriolis=50, trace_repeats=5,
             atlas_targets=200, atlas_repeats=3)
QUICK = Sizes(repeats=3, planar_batches=(10_000, 100_000), planar_pinocchio=5_000, planar_rtb=300,
              planar_rtb_coriolis=40, panda_loop=500, panda_rtb=100, panda_rtb_coriolis=10, trace_repeats=3,
              atlas_targets=40, atlas_repeats=1)


@dataclass(frozen=True)
class Row:
    """One line of the results table.

    Attributes:
        section: what is measured.
        implementation: who computes it.
        items: configurations (or curves, runs) per timed call.
        seconds: median wall time of one timed call, s.
        ratio: time per item relative to the section's reference row (selfmotion), x.
        check: largest deviation from selfmotion's results (``None``: not comparable).
        note: anything the numbers need to be read right.
    """

    section: str
    implementation: str
    items: int
    seconds: float
    ratio: float | None = None
    check: float | None = None
    note: str = ""

    @property
    def per_item_us(self) -> float:
        return self.seconds / self.items * 1e6

    @property
    def rate(self) -> float:
        return self.items / self.seconds


#: The clock of :func:`median_times`: this process's CPU time by default (on a shared machine the wall
#: clock also counts the time other processes run: a loop longer than a scheduler slice measured up to 3x
#: its CPU time under load); ``run.py --wall`` sets the wall clock.
CLOCK: Callable[[], float] = time.process_time


def median_times(cases: dict[str, Callable[[], Any]], repeats: int) -> dict[str, float]:
    """Median time of each case on :data:`CLOCK`; one untimed warm-up, then the cases interleaved repeat by repeat."""
    for case in cases.values():
        case()
    times: dict[str, list[float]] = {name: [] for name in cases}
    for _ in range(repeats):
        for name, case in cases.items():
            start = CLOCK()
            case()
            times[name].append(CLOCK() - start)
    return {name: statistics.median(values) for name, values in times.items()}


def rounds(cases: dict[str, Callable[[], Any]], count: int, clock: Callable[[], float]) -> dict[str, list[float]]:
    """Time of each case per round on ``clock``, the cases interleaved; one untimed warm-up."""
    for case in cases.values():
        case()
    times: dict[str, list[float]] = {name: [] for name in cases}
    for _ in range(count):
        for name, case in cases.items():
            start = clock()
            case()
            times[name].append(clock() - start)
    return times


def regular_configurations(arm: Any, count: int, seed: int, low: float = -np.pi, high: float = np.pi) -> np.ndarray:
    """``count`` random configurations away from singularities (measure > 1e-3)."""
    rng = np.random.default_rng(seed)
    out = np.empty((0, arm.n))
    while out.shape[0] < count:
        q = rng.uniform(low, high, (2 * count, arm.n))
        if hasattr(arm, "lengths"):
            keep = singularity_measure(arm.jacobian(q)) > 1e-3
        else:
            keep = np.array([singularity_measure(arm.jacobian(row)) > 1e-3 for row in q])
        out = np.vstack([out, q[keep]])
    return out[:count]


def relative_deviation(reference: Any, values: dict[str, np.ndarray]) -> float:
    """Largest |x - x_ref| / max(1, |x_ref|) over kappa, t and k."""
    pairs = ((reference.curvature, values["kappa"]), (reference.sustaining_torque, values["t"]),
             (reference.speed_decay_rate, values["k"]))
    return max(float(np.max(np.abs(a - np.asarray(b)) / np.maximum(1.0, np.abs(a)))) for a, b in pairs)


def loop(compute: Callable[[np.ndarray], Any], configurations: np.ndarray) -> Callable[[], None]:
    def run() -> None:
        for q in configurations:
            compute(q)

    return run


def check(compute: Callable[[np.ndarray], dict], arm: Any, configurations: np.ndarray) -> float:
    return max(relative_deviation(sm.kinetics(arm, q), compute(q)) for q in configurations)


def rows_against(
    section: str, times: dict[str, float], meta: dict[str, tuple[int, float | None, str]], reference: str
) -> list[Row]:
    per_item = times[reference] / meta[reference][0]
    return [Row(section, name, meta[name][0], seconds, ratio=(seconds / meta[name][0]) / per_item,
                check=meta[name][1], note=meta[name][2]) for name, seconds in times.items()]


@dataclass(frozen=True)
class CpuUse:
    """CPU seconds spent during a measured run: by this process and its (joined) children, and by everything else."""

    wall: float
    ours: float
    others: float | None


class cpu_accounting:
    """Context manager measuring :class:`CpuUse` (children count once joined, as the atlas's pool workers are)."""

    def __enter__(self) -> "cpu_accounting":
        self._start = (time.perf_counter(), own_cpu(), machine_busy())
        return self

    def __exit__(self, *exc: Any) -> None:
        wall, ours, busy = self._start
        busy_now = machine_busy()
        ours_now = own_cpu()
        others = None if busy is None or busy_now is None else max(0.0, busy_now - busy - (ours_now - ours))
        self.use = CpuUse(time.perf_counter() - wall, ours_now - ours, others)


def own_cpu() -> float:
    import resource

    total = 0.0
    for who in (resource.RUSAGE_SELF, resource.RUSAGE_CHILDREN):
        usage = resource.getrusage(who)
        total += usage.ru_utime + usage.ru_stime
    return total


def machine_busy() -> float | None:
    """CPU seconds the whole machine has been busy (all cores), from /proc/stat."""
    try:
        with open("/proc/stat", encoding="utf-8") as stream:
            fields = [int(value) for value in stream.readline().split()[1:]]
    except (OSError, ValueError):
        return None
    user, nice, system, idle, iowait, irq, softirq = fields[:7]
    return (user + nice + system + irq + softirq) / os.sysconf("SC_CLK_TCK")


def version(distribution: str) -> str:
    try:
        return importlib.metadata.version(distribution)
    except importlib.metadata.PackageNotFoundError:
        return "not installed"


def machine(removed_environment: dict[str, str], thread_variables: tuple[str, ...]) -> dict[str, Any]:
    """The CPU, memory, library versions, BLAS kernel and thread settings the numbers were measured with."""
    model = "unknown"
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as stream:
            for line in stream:
                if line.startswith("model name"):
                    model = line.split(":", 1)[1].strip()
                    break
    except OSError:
        model = platform.processor() or "unknown"
    memory = None
    try:
        with open("/proc/meminfo", encoding="utf-8") as stream:
            memory = f"{int(stream.readline().split()[1]) / 2**20:.1f} GiB"
    except (OSError, ValueError, IndexError):
        pass
    blas = "unknown (pip install threadpoolctl to see it)"
    try:
        from threadpoolctl import threadpool_info

        blas = "; ".join(f"{info.get('internal_api')} {info.get('version')} kernel {info.get('architecture')}, "
                         f"{info.get('num_threads')} thread(s)"
                         for info in threadpool_info() if info.get("user_api") == "blas")
    except ImportError:
        pass
    affinity = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    return {
        "cpu": model, "cores": os.cpu_count(), "cores_usable": affinity, "memory": memory,
        "python": platform.python_version(), "platform": platform.platform(),
        "numpy": np.__version__, "scipy": version("scipy"), "pinocchio": version("pin"),
        "roboticstoolbox-python": version("roboticstoolbox-python"), "selfmotion": sm.__version__,
        "dask": version("distributed"), "blas": blas,
        "threads": {name: os.environ.get(name) for name in thread_variables[:3]},
        "removed_environment": removed_environment or "none (OPENBLAS_CORETYPE / OPENBLAS_L2_SIZE not set)",
    }


def format_table(rows: list[Row]) -> str:
    header = (f"{'implementation':58s} {'items':>9s} {'median s':>10s} {'us/item':>11s} {'items/s':>12s} "
              f"{'x time':>8s} {'check':>8s}")
    lines, section = [], None
    for row in rows:
        if row.section != section:
            section = row.section
            lines += ["", f"## {section}", header, "-" * len(header)]
        check = "-" if row.check is None else f"{row.check:.0e}"
        ratio = "-" if row.ratio is None else f"{row.ratio:.3g}"
        lines.append(f"{row.implementation:58s} {row.items:>9d} {row.seconds:>10.4g} {row.per_item_us:>11.4g} "
                     f"{row.rate:>12.4g} {ratio:>8s} {check:>8s}")
        if row.note:
            lines.append(f"    {row.note}")
    return "\n".join(lines)
