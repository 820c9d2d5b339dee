#!/usr/bin/env python
"""Speed of selfmotion against bare Pinocchio and the Robotics Toolbox for Python, measured side by side.

    python benchmarks/run.py            # full run (a few minutes on 2 cores)
    python benchmarks/run.py --quick    # smaller sizes, one atlas repeat (about a minute)

Every implementation computes the *same* quantities of the self-motion
kinetics at a configuration (eqs 12-24 of the paper; docs/theory.md): the Jacobian J, the
oriented unit null vector u, the bias acceleration Jdot u, the inertia H, the
Coriolis torque c(q, u), the curvature kappa = -J+ Jdot u, the sustaining
torque t = H kappa + c and k = u^T H t / |H u|^2; their results are checked
against selfmotion before they are timed. Times are medians of repeats, the
implementations interleaved repeat by repeat, so that a noisy machine slows
all of them alike: the ratios are what counts.

The process runs on one thread per library (OMP/OpenBLAS/MKL thread counts set
to 1 before NumPy loads, also inherited by the atlas's worker processes).
OPENBLAS_CORETYPE and OPENBLAS_L2_SIZE, set on some machines for old OpenBLAS
builds, slow a current NumPy down: they are removed from this process only
(``--keep-openblas-env`` keeps them); the BLAS kernel in use is printed.
"""

from __future__ import annotations

import os
import sys

_THREAD_VARIABLES = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMEXPR_NUM_THREADS",
                     "VECLIB_MAXIMUM_THREADS", "BLIS_NUM_THREADS")
_OPENBLAS_OVERRIDES = ("OPENBLAS_CORETYPE", "OPENBLAS_L2_SIZE")


def _prepare_environment(argv: list[str]) -> dict[str, str]:
    """Single-threaded libraries; the OpenBLAS overrides removed (before NumPy is imported)."""
    for name in _THREAD_VARIABLES:
        os.environ[name] = "1"
    if "--keep-openblas-env" in argv:
        return {}
    return {name: os.environ.pop(name) for name in _OPENBLAS_OVERRIDES if name in os.environ}


_REMOVED_ENVIRONMENT = _prepare_environment(sys.argv) if __name__ == "__main__" else {}

import argparse  # noqa: E402
import importlib.metadata  # noqa: E402
import json  # noqa: E402
import platform  # noqa: E402
import statistics  # noqa: E402
import subprocess  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
import warnings  # noqa: E402
from dataclasses import asdict, dataclass  # noqa: E402
from typing import Any, Callable  # noqa: E402

import numpy as np  # noqa: E402

import selfmotion as sm  # noqa: E402
from selfmotion.linalg import singularity_measure  # noqa: E402
from selfmotion.robots.planar import paper_arm  # noqa: E402

PANDA_START = np.array([0.0, -0.5, 0.0, -2.0, 0.0, 1.5, 0.7])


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


def median_times(cases: dict[str, Callable[[], Any]], repeats: int) -> dict[str, float]:
    """Median wall time of each case; one untimed warm-up, then the cases interleaved repeat by repeat."""
    for case in cases.values():
        case()
    times: dict[str, list[float]] = {name: [] for name in cases}
    for _ in range(repeats):
        for name, case in cases.items():
            start = time.perf_counter()
            case()
            times[name].append(time.perf_counter() - start)
    return {name: statistics.median(values) for name, values in times.items()}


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


# -- shared formulas (what every implementation does after its model calls) ---------------


def _finish(J: np.ndarray, u: np.ndarray, bias: np.ndarray, H: np.ndarray, c: np.ndarray) -> dict[str, Any]:
    """kappa = -J+ Jdot u (12/13), t = H kappa + c (15-17), k = u^T H t / |H u|^2 (24)."""
    gram = J @ J.T
    if gram.shape == (2, 2):  # closed-form 2 x 2 solve: np.linalg.solve costs more than the whole model here
        (a, b), (_, d) = gram.tolist()
        x, y = bias.tolist()
        det = a * d - b * b
        solved = np.array([(d * x - b * y) / det, (a * y - b * x) / det])
    else:
        solved = np.linalg.solve(gram, bias)
    kappa = -(J.T @ solved)
    t = H @ kappa + c
    Hu = H @ u
    return {"kappa": kappa, "t": t, "k": float(Hu.dot(t) / Hu.dot(Hu))}


def _planar_null_vector(J: np.ndarray) -> np.ndarray:
    """u for a 2 x 3 J: the cross product of its rows (the generalized cross product), normalized."""
    (a0, a1, a2), (b0, b1, b2) = J.tolist()
    w = np.array([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])
    return w / np.sqrt(w.dot(w))


def _pose_null_vector(J: np.ndarray) -> np.ndarray:
    """u for a 6 x 7 J: x = -J[:, :6]^-1 J[:, 6], u = (x, 1) oriented like the generalized cross product."""
    head = J[:, :6]
    x = np.linalg.solve(head, -J[:, 6])
    v = np.append(x, 1.0)
    # w_7 = (-1)^(7+1) det(J without column 7) = det(head): u_7 has the sign of det(head).
    return v * (np.sign(np.linalg.det(head)) / np.sqrt(v.dot(v)))


def _symmetric_crba(model: Any, data: Any) -> Callable[[np.ndarray], np.ndarray]:
    """CRBA, symmetrized only if this Pinocchio fills just the upper triangle (checked once)."""
    import pinocchio as pin

    probe = pin.crba(model, data, pin.neutral(model) + 0.3)
    if np.array_equal(probe, probe.T):
        return lambda q: pin.crba(model, data, q)
    lower = np.tril_indices(model.nv, -1)

    def full(q: np.ndarray) -> np.ndarray:
        H = pin.crba(model, data, q)
        H[lower] = H.T[lower]
        return H

    return full


# -- planar arm -------------------------------------------------------------------------


def planar_pinocchio(arm: Any) -> Callable[[np.ndarray], dict[str, Any]]:
    """Bare Pinocchio on the URDF of the planar arm (``planar_urdf``), one configuration."""
    import pinocchio as pin

    from selfmotion.robots.planar_urdf import planar_urdf

    model = pin.buildModelFromXML(planar_urdf(arm))
    model.gravity = pin.Motion.Zero()  # the paper's horizontal plane
    data = model.createData()
    tip = model.getFrameId("tip")
    world = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    zero = np.zeros(model.nv)
    inertia = _symmetric_crba(model, data)

    def compute(q: np.ndarray) -> dict[str, Any]:
        J = pin.computeFrameJacobian(model, data, q, tip, world)[:2]
        u = _planar_null_vector(J)
        pin.forwardKinematics(model, data, q, u, zero)
        bias = pin.getFrameClassicalAcceleration(model, data, tip, world).linear[:2]
        H = inertia(q)
        c = pin.nonLinearEffects(model, data, q, u)
        return _finish(J, u, bias, H, c)

    return compute


def planar_rtb_robots(arm: Any) -> tuple[Any, Any]:
    """The planar arm as an rtb DHRobot (standard DH, frame at the distal joint) and as an ETS Robot."""
    import roboticstoolbox as rtb
    from roboticstoolbox import ET, Link

    dh_links, ets_links, parent = [], [], None
    for i in range(arm.n):
        length, mass, com, inertia = (float(arm.lengths[i]), float(arm.masses[i]), float(arm.com[i]),
                                      float(arm.inertias[i]))
        friction = dict(Jm=0.0, B=0.0, Tc=[0.0, 0.0], G=1.0)  # no motor inertia, no friction: rigid-body dynamics only
        dh_links.append(rtb.RevoluteDH(a=length, m=mass, r=[com - length, 0.0, 0.0], I=[0.0, 0.0, inertia], **friction))
        ets = ET.Rz() if i == 0 else ET.tx(float(arm.lengths[i - 1])) * ET.Rz()
        parent = Link(ets, name=f"link{i + 1}", parent=parent, m=mass, r=[com, 0.0, 0.0], I=[0.0, 0.0, inertia],
                      **friction)
        ets_links.append(parent)
    ets_links.append(Link(ET.tx(float(arm.lengths[-1])), name="tip", parent=parent))
    gravity = [0.0, 0.0, 0.0]
    return (rtb.DHRobot(dh_links, name=f"{arm.name}-dh", gravity=gravity),
            rtb.Robot(ets_links, name=f"{arm.name}-ets", gravity=gravity))


def rtb_named(robot: Any, rows: slice, null_vector: Callable[[np.ndarray], np.ndarray]) -> Callable[[np.ndarray], dict]:
    """The rtb methods as named: jacob0, jacob0_dot, inertia, coriolis (the matrix C, then c = C u)."""

    def compute(q: np.ndarray) -> dict[str, Any]:
        J = robot.jacob0(q)[rows]
        u = null_vector(J)
        bias = (robot.jacob0_dot(q, u) @ u)[rows]
        return _finish(J, u, bias, robot.inertia(q), robot.coriolis(q, u) @ u)

    return compute


def rtb_fastest(kinematic: Any, dynamic: Any, rows: slice, null_vector: Callable[[np.ndarray], np.ndarray]) -> Callable:
    """rtb's fastest path: the C-accelerated ETS jacob0/jacob0_dot, DHRobot inertia and rne (C) for c = rne(q, u, 0)."""
    zero = np.zeros(dynamic.n)
    no_gravity = [0.0, 0.0, 0.0]

    def compute(q: np.ndarray) -> dict[str, Any]:
        J = kinematic.jacob0(q)[rows]
        u = null_vector(J)
        bias = (kinematic.jacob0_dot(q, u) @ u)[rows]
        return _finish(J, u, bias, dynamic.inertia(q), dynamic.rne(q, u, zero, gravity=no_gravity))

    return compute


def loop(compute: Callable[[np.ndarray], Any], configurations: np.ndarray) -> Callable[[], None]:
    def run() -> None:
        for q in configurations:
            compute(q)

    return run


def check(compute: Callable[[np.ndarray], dict], arm: Any, configurations: np.ndarray) -> float:
    return max(relative_deviation(sm.kinetics(arm, q), compute(q)) for q in configurations)


def bench_planar(sizes: Sizes, notes: list[str]) -> list[Row]:
    arm = paper_arm()
    section = "planar3 kinetics (paper's arm)"
    largest = max(sizes.planar_batches)
    configurations = regular_configurations(arm, largest, seed=1)
    sample = configurations[:25]
    cases: dict[str, Callable[[], Any]] = {}
    meta: dict[str, tuple[int, float | None, str]] = {}
    for batch in sizes.planar_batches:
        block = configurations[:batch]
        cases[f"selfmotion batched ({batch:.0e} configurations)"] = lambda block=block: sm.kinetics(arm, block)
        meta[f"selfmotion batched ({batch:.0e} configurations)"] = (batch, 0.0, "one call on (B, 3)")
    if largest > 100_000:
        # The same configurations in blocks: shows what the batch size alone costs (memory traffic of temporaries).
        name = f"selfmotion batched, blocks of 1e5 ({largest:.0e} configurations)"
        blocks = [configurations[start:start + 100_000] for start in range(0, largest, 100_000)]
        cases[name] = lambda: [sm.kinetics(arm, block) for block in blocks]
        meta[name] = (largest, 0.0, "10 calls on (1e5, 3)")
    pinocchio = planar_pinocchio(arm)
    deviation = check(pinocchio, arm, sample)
    cases["bare Pinocchio, loop over configurations"] = loop(pinocchio, configurations[:sizes.planar_pinocchio])
    meta["bare Pinocchio, loop over configurations"] = (sizes.planar_pinocchio, deviation,
                                                         "computeFrameJacobian, forwardKinematics + "
                                                         "getFrameClassicalAcceleration, crba, nonLinearEffects")
    try:
        dh, ets = planar_rtb_robots(arm)
    except ImportError:
        notes.append("roboticstoolbox-python is not installed: pip install -e '.[bench]' for the rtb rows")
    else:
        named = rtb_named(dh, slice(0, 2), _planar_null_vector)
        fastest = rtb_fastest(ets, dh, slice(0, 2), _planar_null_vector)
        cases["rtb DHRobot: jacob0, jacob0_dot, inertia, coriolis"] = loop(
            named, configurations[:sizes.planar_rtb_coriolis])
        meta["rtb DHRobot: jacob0, jacob0_dot, inertia, coriolis"] = (
            sizes.planar_rtb_coriolis, check(named, arm, sample[:5]), "coriolis() builds the n x n matrix C")
        cases["rtb fastest: ETS jacob0/jacob0_dot + DH inertia/rne"] = loop(fastest, configurations[:sizes.planar_rtb])
        meta["rtb fastest: ETS jacob0/jacob0_dot + DH inertia/rne"] = (
            sizes.planar_rtb, check(fastest, arm, sample), "c = rne(q, u, 0) without gravity (C extension)")
        notes.append("rtb's ETS Robot.coriolis() fails on this chain in roboticstoolbox-python "
                     f"{_version('roboticstoolbox-python')} (its rne looks links up in a copy); its Python rne and "
                     "inertia are ~50x slower than the DHRobot's C ones, hence the mix in 'rtb fastest'")
    times = median_times(cases, sizes.repeats)
    return _rows(section, times, meta, reference=next(iter(cases)))


def _rows(
    section: str, times: dict[str, float], meta: dict[str, tuple[int, float | None, str]], reference: str
) -> list[Row]:
    per_item = times[reference] / meta[reference][0]
    return [Row(section, name, meta[name][0], seconds, ratio=(seconds / meta[name][0]) / per_item,
                check=meta[name][1], note=meta[name][2]) for name, seconds in times.items()]


# -- Panda ----------------------------------------------------------------------------------


def panda_pinocchio(arm: Any) -> Callable[[np.ndarray], dict[str, Any]]:
    """The Pinocchio calls selfmotion.kinetics needs for the Panda, with no wrapper around them."""
    import pinocchio as pin

    model = arm.model
    data = model.createData()
    inertial = pin.Model(model)
    inertial.gravity = pin.Motion.Zero()  # c(q, u) without gravity
    inertial_data = inertial.createData()
    tip = arm.tip_frame_id
    world = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    zero = np.zeros(model.nv)
    inertia = _symmetric_crba(model, data)

    def compute(q: np.ndarray) -> dict[str, Any]:
        J = pin.computeFrameJacobian(model, data, q, tip, world)
        u = _pose_null_vector(J)
        pin.forwardKinematics(model, data, q, u, zero)
        bias = pin.getFrameClassicalAcceleration(model, data, tip, world).vector
        H = inertia(q)
        c = pin.nonLinearEffects(inertial, inertial_data, q, u)
        g = pin.computeGeneralizedGravity(model, data, q)
        out = _finish(J, u, bias, H, c)
        Hu = H @ u
        out["k_g"] = float(Hu @ g) / float(Hu @ Hu)
        return out

    return compute


def bench_panda(sizes: Sizes, notes: list[str]) -> list[Row]:
    from selfmotion.robots.catalog import load

    arm = load("panda")
    section = "panda kinetics (per configuration)"
    lower, upper = arm.limits.lower, arm.limits.upper
    rng = np.random.default_rng(2)
    configurations = np.array([q for q in lower + (upper - lower) * rng.random((4 * sizes.panda_loop, 7))
                               if singularity_measure(arm.jacobian(q)) > 1e-3][:sizes.panda_loop])
    cases: dict[str, Callable[[], Any]] = {}
    meta: dict[str, tuple[int, float | None, str]] = {}
    cases["selfmotion.kinetics(panda, q), loop"] = loop(lambda q: sm.kinetics(arm, q), configurations)
    meta["selfmotion.kinetics(panda, q), loop"] = (len(configurations), 0.0, "validation, u, kappa, t, k, g, max speed")
    bare = panda_pinocchio(arm)
    cases["bare Pinocchio calls (lower bound), loop"] = loop(bare, configurations)
    meta["bare Pinocchio calls (lower bound), loop"] = (len(configurations), check(bare, arm, configurations[:25]),
                                                        "same model; J, u, Jdot u, H, c, g, kappa, t, k")
    try:
        import roboticstoolbox as rtb
    except ImportError:
        notes.append("roboticstoolbox-python is not installed: no rtb Panda rows")
    else:
        dh = rtb.models.DH.Panda()
        ets = rtb.models.Panda()  # URDF model: kinematics only (its links carry no inertia)
        named = rtb_named(dh, slice(0, 6), _pose_null_vector)
        fastest = rtb_fastest(ets, dh, slice(0, 6), _pose_null_vector)
        cases["rtb DH Panda: jacob0, jacob0_dot, inertia, coriolis"] = loop(
            named, configurations[:sizes.panda_rtb_coriolis])
        meta["rtb DH Panda: jacob0, jacob0_dot, inertia, coriolis"] = (
            sizes.panda_rtb_coriolis, None, "rtb's own Panda model: timing only")
        cases["rtb fastest: URDF Panda jacob0/jacob0_dot + DH inertia/rne"] = loop(
            fastest, configurations[:sizes.panda_rtb])
        meta["rtb fastest: URDF Panda jacob0/jacob0_dot + DH inertia/rne"] = (
            sizes.panda_rtb, None, "rtb's own Panda models: timing only")
        notes.append("rtb's Panda models are its own (DH parameters and inertias of rtb.models.DH.Panda; the URDF "
                     "model has no inertias), not example-robot-data's: their rows time the same computations on a "
                     "comparable 7-joint arm, their numbers are not comparable")
    times = median_times(cases, sizes.repeats)
    return _rows(section, times, meta, reference=next(iter(cases)))


# -- tracing, paper, atlas ----------------------------------------------------------------------


def bench_tracing(sizes: Sizes, notes: list[str]) -> list[Row]:
    from selfmotion.robots.catalog import load

    planar = paper_arm()
    panda = load("panda")
    planar_curve = sm.trace(planar, target=[2.0, 0.0])
    panda_curve = sm.trace(panda, PANDA_START)
    cases = {
        "selfmotion.trace(planar3, target=[2, 0])": lambda: sm.trace(planar, target=[2.0, 0.0]),
        "selfmotion.trace(panda, q0)": lambda: sm.trace(panda, PANDA_START),
    }
    times = median_times(cases, sizes.trace_repeats)
    return [
        Row("tracing (one curve)", "selfmotion.trace(planar3, target=[2, 0])", 1,
            times["selfmotion.trace(planar3, target=[2, 0])"],
            note=f"x = 2.00 curve: {planar_curve.samples} samples, length {planar_curve.length:.4f} rad, "
                 f"{'closed' if planar_curve.closed else planar_curve.stop_reason}; IK from 24 seeds included"),
        Row("tracing (one curve)", "selfmotion.trace(panda, q0)", 1, times["selfmotion.trace(panda, q0)"],
            note=f"q0 = {PANDA_START.tolist()}: {panda_curve.samples} samples, length {panda_curve.length:.4f} rad, "
                 f"{'closed' if panda_curve.closed else panda_curve.stop_reason}"),
    ]


def bench_paper(notes: list[str]) -> list[Row]:
    command = [sys.executable, "-m", "selfmotion", "paper"]
    probe = subprocess.run(command + ["--help"], capture_output=True, text=True)
    if probe.returncode != 0:
        notes.append("`selfmotion paper` is not available in this checkout: no paper row")
        return []
    with tempfile.TemporaryDirectory() as folder:
        start = time.perf_counter()
        done = subprocess.run(command + ["--out", os.path.join(folder, "paper-output")], capture_output=True,
                              text=True, cwd=folder)
        seconds = time.perf_counter() - start
    if done.returncode != 0:
        notes.append(f"`selfmotion paper` failed (exit {done.returncode}): {done.stderr.strip()[-300:]}")
        return []
    return [Row("selfmotion paper (all figures)", "python -m selfmotion paper --out DIR", 1, seconds,
                note="one run, in a subprocess (includes interpreter start and imports)")]


@dataclass(frozen=True)
class CpuUse:
    """CPU seconds spent during a measured run: by this process and its (joined) children, and by everything else."""

    wall: float
    ours: float
    others: float | None


class cpu_accounting:
    """Context manager measuring :class:`CpuUse` (children count once joined, as the atlas's pool workers are)."""

    def __enter__(self) -> "cpu_accounting":
        self._start = (time.perf_counter(), _own_cpu(), _machine_busy())
        return self

    def __exit__(self, *exc: Any) -> None:
        wall, ours, busy = self._start
        machine_busy = _machine_busy()
        ours_now = _own_cpu()
        others = None if busy is None or machine_busy is None else max(0.0, machine_busy - busy - (ours_now - ours))
        self.use = CpuUse(time.perf_counter() - wall, ours_now - ours, others)


def _own_cpu() -> float:
    import resource

    total = 0.0
    for who in (resource.RUSAGE_SELF, resource.RUSAGE_CHILDREN):
        usage = resource.getrusage(who)
        total += usage.ru_utime + usage.ru_stime
    return total


def _machine_busy() -> float | None:
    """CPU seconds the whole machine has been busy (all cores), from /proc/stat."""
    try:
        with open("/proc/stat", encoding="utf-8") as stream:
            fields = [int(value) for value in stream.readline().split()[1:]]
    except (OSError, ValueError):
        return None
    user, nice, system, idle, iowait, irq, softirq = fields[:7]
    return (user + nice + system + irq + softirq) / os.sysconf("SC_CLK_TCK")


def bench_atlas(sizes: Sizes, notes: list[str]) -> list[Row]:
    from selfmotion.atlas import atlas, grid

    arm = paper_arm()
    targets = grid(arm, 18)[:sizes.atlas_targets]
    uses: dict[int, list[CpuUse]] = {1: [], 2: []}
    tables: dict[int, Any] = {}
    for _ in range(sizes.atlas_repeats):
        for workers in (1, 2):
            with cpu_accounting() as accounting:
                tables[workers] = atlas(arm, targets, workers=workers, progress=False)
            uses[workers].append(accounting.use)
    one, two = tables[1].table, tables[2].table
    identical = all(one[name].tobytes() == two[name].tobytes() for name in one)
    counts = tables[1].status_counts()
    medians = {workers: statistics.median(use.wall for use in uses[workers]) for workers in uses}
    best = {workers: min(use.wall for use in uses[workers]) for workers in uses}
    rows = []
    for workers in (1, 2):
        seconds = medians[workers]
        mine = statistics.median(use.ours for use in uses[workers])
        others = [use.others for use in uses[workers] if use.others is not None]
        cpu = (f"CPU s used by the atlas {mine:.1f}, by other processes meanwhile "
               f"{statistics.median(others):.1f}" if others else f"CPU s used by the atlas {mine:.1f}")
        head = (f"speed-up x{medians[1] / seconds:.2f} (medians), x{best[1] / best[2]:.2f} (best of "
                f"{sizes.atlas_repeats}); tables bit-identical: {'yes' if identical else 'NO'}"
                if workers == 2 else ", ".join(f"{k} {v}" for k, v in counts.items()))
        rows.append(Row(f"planar3 atlas ({len(targets)} targets)", f"process pool, {workers} worker{'s' * (workers > 1)}",
                        len(targets), seconds, ratio=seconds / medians[1], note=f"{head}; {cpu}"))
    if not identical:
        notes.append("the 1- and 2-worker atlas tables differ: a bug (they must be bit-identical)")
    if any(use.others and use.others > 0.2 * use.wall for runs in uses.values() for use in runs):
        notes.append("other processes used the CPUs during the atlas runs: the 2-worker speed-up is then lower "
                     "than on an idle machine (it needs both cores)")
    return rows


# -- report ---------------------------------------------------------------------------------------


def _version(distribution: str) -> str:
    try:
        return importlib.metadata.version(distribution)
    except importlib.metadata.PackageNotFoundError:
        return "not installed"


def machine() -> dict[str, Any]:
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
        "numpy": np.__version__, "scipy": _version("scipy"), "pinocchio": _version("pin"),
        "roboticstoolbox-python": _version("roboticstoolbox-python"), "selfmotion": sm.__version__,
        "dask": _version("distributed"), "blas": blas,
        "threads": {name: os.environ.get(name) for name in _THREAD_VARIABLES[:3]},
        "removed_environment": _REMOVED_ENVIRONMENT or "none (OPENBLAS_CORETYPE / OPENBLAS_L2_SIZE not set)",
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


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="smaller sizes and fewer repeats (about a minute)")
    parser.add_argument("--only", nargs="+", choices=("planar", "panda", "tracing", "paper", "atlas"),
                        help="run only these sections")
    parser.add_argument("--json", metavar="FILE", help="also write the machine and every row as JSON")
    parser.add_argument("--keep-openblas-env", action="store_true",
                        help="keep OPENBLAS_CORETYPE/OPENBLAS_L2_SIZE (removed from this process by default)")
    args = parser.parse_args(argv)
    sizes = QUICK if args.quick else FULL
    info = machine()
    print("# selfmotion benchmarks" + (" (--quick)" if args.quick else ""))
    for key, value in info.items():
        print(f"{key:22s} {value}")
    print("x time: time per item relative to the first row of its section; check: largest relative deviation "
          "of kappa, t and k from selfmotion.kinetics")
    notes: list[str] = []
    sections = {"planar": lambda: bench_planar(sizes, notes), "panda": lambda: bench_panda(sizes, notes),
                "tracing": lambda: bench_tracing(sizes, notes), "paper": lambda: bench_paper(notes),
                "atlas": lambda: bench_atlas(sizes, notes)}
    rows: list[Row] = []
    started = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # rtb and spatialmath deprecation chatter
        for name, run in sections.items():
            if args.only and name not in args.only:
                continue
            section_rows = run()
            rows += section_rows
            print(format_table(section_rows), flush=True)
    print(f"\ntotal benchmark time {time.perf_counter() - started:.0f} s")
    for note in notes:
        print(f"note: {note}")
    if args.json:
        with open(args.json, "w", encoding="utf-8") as stream:
            json.dump({"machine": info, "quick": args.quick, "notes": notes,
                       "rows": [asdict(row) | {"per_item_us": row.per_item_us, "rate": row.rate} for row in rows]},
                      stream, indent=2, default=str)
    return 0


if __name__ == "__main__":
    sys.exit(main())
