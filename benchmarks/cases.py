"""The benchmark cases: planar kinetics, Panda kinetics, tracing, the paper, the atlas."""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import tempfile
import time
from typing import Any, Callable

import numpy as np

import selfmotion as sm
from harness import CpuUse, Row, Sizes, check, cpu_accounting, loop, median_times, regular_configurations, rows_against, version
from peers import panda_pinocchio, planar_null_vector, planar_pinocchio, planar_rtb_robots, pose_null_vector, rtb_fastest, rtb_named
from selfmotion.kinematics.linalg import singularity_measure
from selfmotion.robots.planar import paper_arm

PANDA_START = np.array([0.0, -0.5, 0.0, -2.0, 0.0, 1.5, 0.7])
#: The Panda's ready pose (example-robot-data's "qready"): the loop of issue 23's table.
PANDA_READY = np.array([0.0, -np.pi / 4, 0.0, -3 * np.pi / 4, 0.0, np.pi / 2, np.pi / 4])
#: The section and row names of the peer every ratio of issue 23 is taken against.
COMPUTE_ALL_TERMS = "bare Pinocchio computeAllTerms(q, u), loop"


#: The Panda row that reads every field of each result (the views a result makes on first read included).
READ_EVERY_FIELD = "selfmotion.kinetics(panda, q), every field read"
_FIELDS = ("q", "null_vector", "curvature", "radius_of_curvature", "torque_inertial", "torque_coriolis",
           "torque_gravity", "sustaining_torque", "indicator", "speed_decay_rate", "gravity_coefficient",
           "homogeneous_acceleration", "slowed_direction", "singularity")


def read_every_field(result: Any) -> None:
    for name in _FIELDS:
        getattr(result, name)
    speeds = result.max_speed
    speeds.torque, speeds.torque_without_gravity, speeds.velocity, speeds.overall  # noqa: B018


def all_terms_loop(arm: Any, configurations: np.ndarray) -> Callable[[], None]:
    """A bare loop of ``pinocchio.computeAllTerms(q, u)`` (the least a model-based step needs)."""
    import pinocchio as pin

    model, data = arm.model, arm.model.createData()
    velocities = np.random.default_rng(5).normal(size=configurations.shape)
    pairs = list(zip(configurations, velocities))

    def run() -> None:
        for q, qd in pairs:
            pin.computeAllTerms(model, data, q, qd)

    return run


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
        cases[f"selfmotion batched ({batch:.0e} configurations)"] = lambda block=block: sm.kinetics_batch(arm, block)
        meta[f"selfmotion batched ({batch:.0e} configurations)"] = (batch, 0.0, "one call on (B, 3)")
    if largest > 100_000:
        # The same configurations in blocks: shows what the batch size alone costs (memory traffic of temporaries).
        name = f"selfmotion batched, blocks of 1e5 ({largest:.0e} configurations)"
        blocks = [configurations[start:start + 100_000] for start in range(0, largest, 100_000)]
        cases[name] = lambda: [sm.kinetics_batch(arm, block) for block in blocks]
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
        named = rtb_named(dh, slice(0, 2), planar_null_vector)
        fastest = rtb_fastest(ets, dh, slice(0, 2), planar_null_vector)
        cases["rtb DHRobot: jacob0, jacob0_dot, inertia, coriolis"] = loop(
            named, configurations[:sizes.planar_rtb_coriolis])
        meta["rtb DHRobot: jacob0, jacob0_dot, inertia, coriolis"] = (
            sizes.planar_rtb_coriolis, check(named, arm, sample[:5]), "coriolis() builds the n x n matrix C")
        cases["rtb fastest: ETS jacob0/jacob0_dot + DH inertia/rne"] = loop(fastest, configurations[:sizes.planar_rtb])
        meta["rtb fastest: ETS jacob0/jacob0_dot + DH inertia/rne"] = (
            sizes.planar_rtb, check(fastest, arm, sample), "c = rne(q, u, 0) without gravity (C extension)")
        notes.append("rtb's ETS Robot.coriolis() fails on this chain in roboticstoolbox-python "
                     f"{version('roboticstoolbox-python')} (its rne looks links up in a copy); its Python rne and "
                     "inertia are ~50x slower than the DHRobot's C ones, hence the mix in 'rtb fastest'")
    times = median_times(cases, sizes.repeats)
    return rows_against(section, times, meta, reference=next(iter(cases)))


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
    cases[READ_EVERY_FIELD] = loop(lambda q: read_every_field(sm.kinetics(arm, q)), configurations)
    meta[READ_EVERY_FIELD] = (len(configurations), 0.0, "the same, then every field and max-speed field read "
                              "(a result makes its vector views on first read)")
    cases[COMPUTE_ALL_TERMS] = all_terms_loop(arm, configurations)
    meta[COMPUTE_ALL_TERMS] = (len(configurations), None, "H, nonlinear effects, Jacobians: the peer of issue 23's ratio")
    bare = panda_pinocchio(arm)
    cases["bare Pinocchio calls + NumPy glue, loop"] = loop(bare, configurations)
    meta["bare Pinocchio calls + NumPy glue, loop"] = (len(configurations), check(bare, arm, configurations[:25]),
                                                        "same model; J, u, Jdot u, H, c, g, kappa, t, k")
    try:
        import roboticstoolbox as rtb
    except ImportError:
        notes.append("roboticstoolbox-python is not installed: no rtb Panda rows")
    else:
        dh = rtb.models.DH.Panda()
        ets = rtb.models.Panda()  # URDF model: kinematics only (its links carry no inertia)
        named = rtb_named(dh, slice(0, 6), pose_null_vector)
        fastest = rtb_fastest(ets, dh, slice(0, 6), pose_null_vector)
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
    return rows_against(section, times, meta, reference=next(iter(cases)))


# -- tracing, paper, atlas ----------------------------------------------------------------------


def bench_tracing(sizes: Sizes, notes: list[str]) -> list[Row]:
    """The traces, and a computeAllTerms loop interleaved with them: x time is per computeAllTerms call."""
    from selfmotion.robots.catalog import load

    planar = paper_arm()
    panda = load("panda")
    curves = {"selfmotion.trace(planar3, target=[2, 0])": (lambda: sm.trace(planar, target=[2.0, 0.0]),
                                                          "x = 2.00 curve", "; IK from 24 seeds included"),
              "selfmotion.trace(panda, q0)": (lambda: sm.trace(panda, PANDA_START), f"q0 = {PANDA_START.tolist()}",
                                              ""),
              "selfmotion.trace(panda, ready pose)": (lambda: sm.trace(panda, PANDA_READY), "the ready pose's loop",
                                                      "")}
    calls = 1000
    cases: dict[str, Callable[[], Any]] = {COMPUTE_ALL_TERMS: all_terms_loop(panda, np.tile(PANDA_READY, (calls, 1)))}
    cases.update({name: run for name, (run, _, _) in curves.items()})
    times = median_times(cases, sizes.trace_repeats)
    per_call = times[COMPUTE_ALL_TERMS] / calls
    rows = [Row("tracing (one curve)", COMPUTE_ALL_TERMS, calls, times[COMPUTE_ALL_TERMS], ratio=1.0,
                note="Panda, the reference of x time in this section")]
    for name, (run, label, extra) in curves.items():
        curve = run()
        rows.append(Row("tracing (one curve)", name, 1, times[name], ratio=times[name] / per_call,
                        note=f"{label}: {curve.samples} samples, length {curve.length:.4f} rad, "
                             f"{'closed' if curve.closed else curve.stop_reason}{extra}; self-check included"))
    return rows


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


def bench_atlas(sizes: Sizes, notes: list[str]) -> list[Row]:
    from selfmotion.atlases import atlas, grid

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
