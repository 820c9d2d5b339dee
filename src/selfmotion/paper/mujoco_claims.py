"""The Fig. 6/7 verdicts re-checked in MuJoCo: torque minimization from E and F as a sampled loop.

The torque-minimization runs of Figs. 6 and 7 are repeated with the MuJoCo
engine (:mod:`selfmotion.engines.mujoco`: the paper's arm from its planar URDF,
the controller at ``settings.mujoco_control_rate`` Hz with the torque held, task
feedback ``Kp = 100 1/s^2``, ``Kd = 20 1/s`` against the drift of the hold). The
claims: from E the self-motion slows down either way in MuJoCo too, at the
built-in engine's speed to 0.5 %; from F it diverges in MuJoCo in exactly the
directions it diverges in the built-in engine (times compared in the evidence:
the hold makes the sampled loop diverge a little earlier). Run by
``selfmotion paper --mujoco`` (``PaperSettings(mujoco_control_rate=1000.0)``).
"""

from __future__ import annotations

from typing import Mapping

from ..robots.planar import paper_arm
from ..simulation.run import SimulationResult, initial_self_motion, simulate
from .results import ChosenPoint, Claim
from .settings import DIRECTIONS, PaperSettings

#: Task feedback of the MuJoCo runs, (1/s^2, 1/s).
FEEDBACK = (100.0, 20.0)


def _mujoco_run(point: ChosenPoint, direction: str, settings: PaperSettings) -> SimulationResult:
    arm = paper_arm()
    qd0 = initial_self_motion(arm, point.q, settings.speed, direction)
    rate = settings.mujoco_control_rate
    return simulate(arm, point.q, qd0, "torque-min", point.duration, engine="mujoco",
                    control_rate=1000.0 if rate is None else rate, feedback_gains=FEEDBACK, speed_cap=settings.speed_cap,
                    samples=int(round(point.duration * settings.samples_per_second)) + 1)


def claims_mujoco(stable: ChosenPoint, unstable: ChosenPoint, runs: Mapping[tuple[str, str, str], SimulationResult],
                  settings: PaperSettings) -> list[Claim]:
    """Two claims, "Fig. 6" and "Fig. 7", on the torque-minimization runs re-run in MuJoCo."""
    rate = settings.mujoco_control_rate
    out = []
    evidence, ok = [], True
    for direction in DIRECTIONS:
        builtin, sampled = runs[("E", direction, "torque-min")], _mujoco_run(stable, direction, settings)
        slows = sampled.status == "completed" and sampled.speed[-1] < sampled.speed[0]
        difference = sampled.speed[-1] / builtin.speed[-1] - 1.0
        ok &= bool(slows and abs(difference) <= 5e-3)
        evidence.append(f"{direction}u: {sampled.speed[0]:.3g} -> {sampled.speed[-1]:.4g} rad/s in MuJoCo vs "
                        f"{builtin.speed[-1]:.4g} rad/s built-in ({100 * difference:+.3f} %), tip drift "
                        f"{sampled.max_task_error:.1e} m")
    out.append(Claim("Fig. 6", f"in MuJoCo too ({rate:g} Hz, torque held), torque minimization from {stable.label} "
                               "slows the self-motion either way, as fast as in the built-in engine (within 0.5 %)",
                     "supported" if ok else "contradicted", "; ".join(evidence)))
    evidence, same = [], True
    for direction in DIRECTIONS:
        builtin, sampled = runs[("F", direction, "torque-min")], _mujoco_run(unstable, direction, settings)
        same &= builtin.diverged == sampled.diverged
        describe = (lambda r: f"diverged at {r.final_time:.4g} s" if r.diverged
                    else f"{r.speed[-1]:.4g} rad/s at {r.final_time:.4g} s")
        timing = (f", {100 * (sampled.final_time / builtin.final_time - 1):+.2f} % in time"
                  if builtin.diverged and sampled.diverged else "")
        evidence.append(f"{direction}u: MuJoCo {describe(sampled)}, built-in {describe(builtin)}{timing}")
    out.append(Claim("Fig. 7", f"in MuJoCo too ({rate:g} Hz, torque held), torque minimization from {unstable.label} "
                               f"diverges (passes {settings.speed_cap:g} rad/s) in the same directions as in the "
                               "built-in engine",
                     "supported" if same else "contradicted",
                     "; ".join(evidence) + " (the hold lags the torque by half a period, which feeds the instability:"
                                           " the sampled loop diverges a little earlier)"))
    return out
