"""Simulations behind docs/nullspace-gains.md: the self-motion mode of a controller against MuJoCo at 1 kHz.

Prints the page's Markdown tables (every number of the page comes from here):

1. where the elbow settles and how (Panda, Baxter, TIAGo Pro; cartesian-impedance, operational-space and a
   mass-weighted law, robosuite's): a start pushed 0.2 rad of arc along the curve, the predicted equilibrium,
   damping ratio and 2 % settle time against MuJoCo's (fitted to the free response, and measured);
2. the other checks of issue 21 item 4: a posture beyond the centre of curvature (k < 0), a start in another
   basin, joint-torque biases inside and past the margin, gains for a 1 s settle time, the sampled-control
   limit of Franka's default task gains on light wrists;
3. the IsaacLab-like case: a soft null space and a 0.2 N m bias on joint 1 drive joint 5 into its limit;
   the k_ns that stops it;
4. Franka's zeta = 1 / sqrt(m) over an atlas of Panda poses (quantiles; the figure with --out DIR);
5. the presets of the controllers (franka-ros, franka-ros2, libfranka, robosuite-osc, isaaclab-osc), each at
   its own control rate, with and without the per-cycle options the MuJoCo engine turns on for franka-ros.

Run: python docs/scripts/nullspace_gains.py [--out DIR] [--only presets]   (about four minutes on 2 cores)
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

import numpy as np

import selfmotion as sm
from selfmotion.controllers import OperationalSpaceController, sampled_options
from selfmotion.controllers.nullspace_law import NullspaceLaw
from selfmotion.engines.mujoco import simulate_mujoco
from selfmotion.nullspace import nullspace_gains, nullspace_mode
from selfmotion.nullspace.fit import fit_mode
from selfmotion.simulation.run import build_controller

READY = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
BAXTER = np.array([0.0, -0.5, 0.0, 1.2, 0.0, 0.8, 0.0])
TIAGO_PRO = np.array([0.0, 0.3, 0.0, 1.2, 0.0, 0.6, 0.0])
ISAAC = np.array([-0.492, -0.057, -1.639, -1.094, -0.964, 2.987, -1.041])
STIFF_TASK = dict(stiffness=2500.0, task_damping=100.0)
PUSH = 0.2


class MassWeighted:
    """Operational-space task control plus ``(I - J^T Jbar^T) H (kp (q_n - q) - kv qd)``: robosuite's OSC."""

    name = "mass-weighted"

    def __init__(self, arm: Any, posture: np.ndarray, kp: float, kv: float, target: Any, **task: Any) -> None:
        self.arm, self.posture, self.kp, self.kv = arm, posture, kp, kv
        self.inner = OperationalSpaceController(arm, target=target, **task)
        self.last_qdd, self.last_tau = np.zeros(arm.n), np.zeros(arm.n)

    @property
    def nullspace_law(self) -> NullspaceLaw:
        n = self.arm.n
        return NullspaceLaw("mass-weighted", np.full(n, self.kp), np.full(n, self.kv), self.posture.copy(),
                            "dynamically-consistent", 0.0, True, True)

    def reset(self) -> None:
        self.inner.reset()

    def step(self, q: np.ndarray, qd: np.ndarray, t: float) -> np.ndarray:
        tau = self.inner.step(q, qd, t)
        J, H = self.arm.jacobian(q), self.arm.inertia(q)
        weighted = np.linalg.solve(H, J.T)
        jbar = weighted @ np.linalg.inv(J @ weighted)
        tau0 = H @ (self.kp * (self.posture - q) - self.kv * qd)
        tau = tau + tau0 - J.T @ (jbar.T @ tau0)
        self.last_tau, self.last_qdd = tau, self.inner.last_qdd
        return tau


class Biased:
    """A controller plus a constant joint torque (an unmodelled bias)."""

    def __init__(self, inner: Any, bias: np.ndarray) -> None:
        self.inner, self.bias, self.name, self.arm = inner, bias, inner.name, inner.arm

    @property
    def last_qdd(self) -> np.ndarray:
        return self.inner.last_qdd

    @property
    def last_tau(self) -> np.ndarray:
        return self.inner.last_tau + self.bias

    def reset(self) -> None:
        self.inner.reset()

    def step(self, q: np.ndarray, qd: np.ndarray, t: float) -> np.ndarray:
        return self.inner.step(q, qd, t) + self.bias


def preset(arm: Any, q0: np.ndarray, name: str, **options: Any) -> Any:
    return build_controller(arm, q0, name, None, None, 1.0, options)


def run(arm: Any, q0: np.ndarray, ctl: Any, duration: float, rate: float = 1000.0, qd0: Any = None) -> Any:
    return simulate_mujoco(arm, q0, np.zeros(arm.n) if qd0 is None else qd0, ctl, duration, control_rate=rate,
                           samples=int(duration * 500) + 1)


def measured_settle(t: np.ndarray, x: np.ndarray) -> float:
    """The last time ``|x|`` is above 2 % of ``|x(0)|``, s."""
    outside = np.flatnonzero(np.abs(x) > 0.02 * abs(x[0]))
    return float(t[outside[-1]]) if outside.size and outside[-1] + 1 < t.size else float("nan")


def settle_table() -> list[str]:
    rows = ["| arm | null-space law | gains | sigma* predicted (rad) | MuJoCo end (rad) | zeta predicted | zeta fitted |"
            " settle predicted (s) | settle fitted (s) | settle measured (s) | max tip error (mm) |",
            "|---|---|---|---|---|---|---|---|---|---|---|"]
    cases = [("panda", READY, "cartesian-impedance", dict(nullspace_stiffness=20.0, nullspace_damping=2.5), {}),
             ("panda", READY, "operational-space", dict(nullspace_stiffness=20.0, nullspace_damping=2.5), {}),
             ("panda", READY, "mass-weighted", dict(kp=64.0, kv=11.0), {}),
             ("baxter", BAXTER, "operational-space", dict(nullspace_stiffness=5.0, nullspace_damping=0.3), STIFF_TASK),
             ("baxter", BAXTER, "mass-weighted", dict(kp=64.0, kv=5.0), STIFF_TASK),
             ("tiago_pro", TIAGO_PRO, "operational-space", dict(nullspace_stiffness=5.0, nullspace_damping=0.5),
              STIFF_TASK)]
    for robot, q, law, gains, task in cases:
        arm = sm.load(robot)
        curve = sm.trace(arm, q)
        q0 = curve.configuration_at(PUSH)
        if law == "mass-weighted":
            ctl = MassWeighted(arm, q, gains["kp"], gains["kv"], curve.target, **task)
            mode = nullspace_mode(arm, curve, ctl).start_mode
        else:
            options = dict(posture=q, **gains, **task)
            mode = nullspace_mode(arm, curve, law, **options).start_mode
            ctl = preset(arm, q0, law, **options)
        result = run(arm, q0, ctl, 2.5)
        x = PUSH + result.arc_length - mode.equilibrium.arc_length
        fitted = fit_mode(result.t, x, mode.omega, mode.damping_ratio)
        listed = ", ".join(f"{k} {v:g}" for k, v in gains.items())
        rows.append(f"| {robot} | {law} | {listed} | {mode.equilibrium.arc_length:.4f} |"
                    f" {mode.equilibrium.arc_length + x[-1]:.4f} | {mode.damping_ratio:.3f} | {fitted.damping_ratio:.3f} |"
                    f" {mode.settle_time:.3f} | {fitted.settle_time:.3f} | {measured_settle(result.t, x):.3f} |"
                    f" {1e3 * result.task_error.max():.2f} |")
    return rows


def checks_table() -> list[str]:
    rows = ["| check | prediction | MuJoCo (1 kHz) |", "|---|---|---|"]
    panda = sm.load("panda")
    curve = sm.trace(panda, READY)
    star = curve.configuration_at(1.0)
    kappa = sm.kinetics(panda, star, joint_limits="ignore").curvature
    beyond = star + 1.5 * kappa / (kappa @ kappa)
    gains = dict(nullspace_stiffness=20.0, nullspace_damping=2.5, posture=beyond, **STIFF_TASK)
    mode = nullspace_mode(panda, curve, "operational-space", **gains)
    top = min(mode.equilibria, key=lambda e: abs(e.arc_length - 1.0))
    result = run(panda, curve.configuration_at(1.01), preset(panda, star, "operational-space", **gains), 2.5)
    rows.append(f"| posture 1.5 radii beyond the centre of curvature at sigma = 1 | k = {top.stiffness:.4g} N m/rad"
                f" (u^T K u {top.stiffness_spring:.4g}, curvature {top.stiffness_curvature:.4g}): unstable |"
                f" from sigma = 1.01 the elbow leaves: ends at {1.01 + result.arc_length[-1]:.4f} rad |")
    for start in (1.2, 0.8):
        target = mode.mode_at(start)
        result = run(panda, curve.configuration_at(start), preset(panda, star, "operational-space", **gains), 2.5)
        end = float(curve.wrap_arc_length(start + result.arc_length[-1]))
        rows.append(f"| start at sigma = {start} (nearest equilibrium: the maximum at 1) | ends at the minimum"
                    f" {target.equilibrium.arc_length:.4f} of its basin | ends at {end:.4f} |")
    ready = dict(nullspace_stiffness=20.0, nullspace_damping=2.5, posture=READY, **STIFF_TASK)
    mode = nullspace_mode(panda, curve, "operational-space", **ready)
    start = mode.start_mode
    u = start.equilibrium.tangent
    j = int(np.argmax(np.abs(u)))
    bias = np.zeros(7)
    bias[j] = 2.0 * np.sign(u[j])
    pushed = mode.disturbed(bias)
    result = run(panda, READY, Biased(preset(panda, READY, "operational-space", **ready), bias), 2.0)
    rows.append(f"| 2 N m on joint {j + 1} at the ready pose, K_n = 20 | moves {pushed.shift:.5f} rad (linear"
                f" u^T tau / k = {pushed.linear_shift:.5f}) | moves {result.arc_length[-1]:.5f} rad |")
    near = nullspace_mode(panda, curve, "operational-space", **gains)
    stable = near.mode_at(3.2)
    margin = stable.margin_plus
    u = stable.equilibrium.tangent
    j = int(np.argmax(np.abs(u)))
    for factor in (0.6, 1.3):
        bias = np.zeros(7)
        bias[j] = factor * margin.capacity / abs(u[j]) * np.sign(u[j])
        pushed = near.disturbed(bias, stable)
        q0 = stable.equilibrium.q
        result = run(panda, q0, Biased(preset(panda, q0, "operational-space", **gains), bias), 2.0)
        joint = margin.joint
        low, high = panda.limits.lower[joint], panda.limits.upper[joint]
        crossed = bool(np.any((result.q[:, joint] < low) | (result.q[:, joint] > high)))
        said = (f"joint {joint + 1} reaches its limit" if pushed.reaches_limit else f"moves {pushed.shift:.5f} rad")
        seen = (f"joint {joint + 1} {'passes' if crossed else 'stays inside'} its limit"
                + ("" if crossed else f", moves {result.arc_length[-1]:.5f} rad"))
        rows.append(f"| {bias[j]:.3g} N m on joint {j + 1}, {factor} x the margin's capacity"
                    f" ({margin.distance:.3f} rad of arc to joint {joint + 1}'s limit) | {said} | {seen} |")
    for robot, q, law, task in (("panda", READY, "operational-space", {}), ("panda", READY, "cartesian-impedance", {}),
                                ("baxter", BAXTER, "operational-space", STIFF_TASK)):
        arm = sm.load(robot)
        curve = sm.trace(arm, q)
        advice = nullspace_gains(arm, curve, law, settle_time=1.0, posture=q, **task)
        q0 = curve.configuration_at(PUSH)
        result = run(arm, q0, preset(arm, q0, law, posture=q, **advice.gains, **task), 3.0)
        m = advice.mode.start_mode
        x = PUSH + result.arc_length - m.equilibrium.arc_length
        fitted = fit_mode(result.t, x, m.omega, m.damping_ratio)
        listed = ", ".join(f"{k} {v:.4g}" for k, v in advice.gains.items())
        rows.append(f"| {robot} {law}: gains for a 1 s settle time | {listed} (zeta {advice.damping_ratio:.2g}) |"
                    f" settle fitted {fitted.settle_time:.3f} s, measured {measured_settle(result.t, x):.3f} s |")
    for robot, q in (("tiago_pro", TIAGO_PRO), ("xarm7", None), ("panda", READY)):
        arm = sm.load(robot)
        q = mid_pose(arm) if q is None else q
        mode = nullspace_mode(arm, q, "cartesian-impedance", nullspace_stiffness=10.0)
        s = mode.start_sampled
        qd0 = 0.01 * np.ones(arm.n)
        slow = run(arm, q, preset(arm, q, "cartesian-impedance", nullspace_stiffness=10.0, posture=q), 0.1, qd0=qd0)
        said = (f"largest eigenvalue of H^-1 G {s.controller_eigenvalue:.4g} 1/s: "
                + (f"unstable at 1 kHz, stable above {s.controller_min_rate:.4g} Hz" if not s.controller_stable
                   else f"stable at 1 kHz (limit {s.controller_min_rate:.4g} Hz)"))
        seen = f"1 kHz: {slow.status}" + (f" at t = {slow.t[-1] * 1e3:.1f} ms" if slow.status == "diverged" else "")
        if not s.controller_stable:
            rate = 1.25 * s.controller_min_rate
            fast = run(arm, q, preset(arm, q, "cartesian-impedance", nullspace_stiffness=10.0, posture=q), 0.05,
                       rate=rate, qd0=qd0)
            seen += f"; {rate:.0f} Hz: {fast.status}"
        rows.append(f"| {robot}, Franka's default task gains (200 N/m, 10 N m/rad, D = 2 sqrt(K)), smallest"
                    f" eigenvalue of H {np.linalg.eigvalsh(arm.inertia(q)).min():.2g} kg m^2 | {said} | {seen} |")
    return rows


def isaac_table() -> list[str]:
    panda = sm.load("panda")
    centre = 0.5 * (panda.limits.lower + panda.limits.upper)
    task = dict(stiffness=500.0, task_damping=2.0 * np.sqrt(500.0))
    first = nullspace_mode(panda, ISAAC, "operational-space", nullspace_stiffness=1.0, posture=centre, **task)
    near = min(first.modes, key=lambda m: m.margin_minus.distance).equilibrium
    curve = sm.trace(panda, near.q)  # traced from that equilibrium: it is the start's
    bias = np.zeros(7)
    bias[0] = -0.2
    advice = nullspace_gains(panda, curve, "operational-space", damping_ratio=0.7, disturbance=bias,
                             posture=centre, **task)
    needed = advice.gains["nullspace_stiffness"]
    start = advice.mode.start_mode
    rows = [f"Posture q_n = the joint-range centres (off the curve), tip held at its pose at q ="
            f" {np.round(ISAAC, 3).tolist()}; the equilibrium q* = {np.round(near.q, 3).tolist()} is"
            f" {start.margin_minus.distance:.3f} rad of arc from joint {start.margin_minus.joint + 1}'s limit. A -0.2 N m"
            " bias on joint 1 (friction, a cable, a model error); operational-space control, task stiffness 500"
            f" 1/s^2, D_n for zeta = 0.7. The linear rule `K_n >= |u^T tau_d| / (k1 margin)` asks K_n >= {needed:.3g}"
            " N m/rad.", "", "| K_n (N m/rad) | D_n (N m s/rad) | predicted | MuJoCo, 6 s | max tip error (mm) |",
            "|---|---|---|---|---|"]
    for stiffness in (0.1, 0.5 * needed, needed, 1.5 * needed, 10.0):
        damping = nullspace_gains(panda, curve, "operational-space", damping_ratio=0.7, posture=centre,
                                  nullspace_stiffness=stiffness, **task).gains["nullspace_damping"]
        options = dict(nullspace_stiffness=stiffness, nullspace_damping=damping, posture=centre, **task)
        mode = nullspace_mode(panda, curve, "operational-space", **options)
        here = mode.start_mode
        pushed = mode.disturbed(bias, here)
        q0 = here.equilibrium.q
        result = run(panda, q0, Biased(preset(panda, q0, "operational-space", **options), bias), 6.0)
        joint = here.margin_minus.joint
        low, high = panda.limits.lower[joint], panda.limits.upper[joint]
        outside = (result.q[:, joint] < low) | (result.q[:, joint] > high)
        said = f"joint {joint + 1} reaches its limit" if pushed.reaches_limit else f"moves {pushed.shift:.4f} rad"
        seen = (f"joint {joint + 1} passes its limit at t = {result.t[np.argmax(outside)]:.2f} s" if outside.any()
                else f"stays inside, moves {result.arc_length[-1]:.4f} rad")
        rows.append(f"| {stiffness:.3g} | {damping:.3g} | {said} | {seen} | {1e3 * result.task_error.max():.2f} |")
    return rows


def franka_atlas(out: Path | None) -> list[str]:
    panda = sm.load("panda")
    rng = np.random.default_rng(21)
    q = rng.uniform(panda.limits.lower, panda.limits.upper, (2000, 7))
    batch = sm.kinetics_batch(panda, q, joint_limits="ignore", on_singular="nan")
    keep = ~batch.singular
    u = batch.null_vector[keep]
    mass = np.array([ui @ panda.inertia(qi) @ ui for qi, ui in zip(q[keep], u)])
    zeta = 1.0 / np.sqrt(mass)
    quantiles = np.quantile(zeta, [0.0, 0.05, 0.5, 0.95, 1.0])
    rows = ["| | min | 5 % | median | 95 % | max |", "|---|---|---|---|---|---|",
            "| m = u^T H u (kg m^2) | " + " | ".join(f"{v:.3g}" for v in np.quantile(mass, [0, 0.05, 0.5, 0.95, 1]))
            + " |",
            "| zeta = 1 / sqrt(m), franka_ros's law | " + " | ".join(f"{v:.3g}" for v in quantiles) + " |",
            f"({keep.sum()} random Panda configurations inside the joint limits; a mass-weighted law with kv = 2 sqrt(kp)"
            " has zeta = 1 at every one of them.)"]
    if out is not None:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        figure, axes = plt.subplots(1, 2, figsize=(10, 3.8))
        reach = np.linalg.norm(np.array([panda.task(qi)[:3, 3] for qi in q[keep]]), axis=1)
        axes[0].hist(zeta, bins=60, color="C0")
        axes[0].set_xlabel("damping ratio $\\zeta = 1/\\sqrt{m}$ of franka_ros's null space")
        axes[0].set_ylabel("configurations")
        axes[1].scatter(reach, zeta, s=3, alpha=0.5)
        axes[1].set_xlabel("tip distance from the base (m)")
        axes[1].set_ylabel("$\\zeta$")
        axes[1].set_yscale("log")
        figure.tight_layout()
        out.mkdir(parents=True, exist_ok=True)
        figure.savefig(out / "franka_zeta_atlas.png", dpi=130)
    return rows


def mid_pose(arm: Any, seed: int = 0) -> np.ndarray:
    """A pose inside the joint ranges: their centres plus a seeded offset (the xArm 7's and the G1's)."""
    lo, hi = np.maximum(arm.limits.lower, -np.pi), np.minimum(arm.limits.upper, np.pi)
    return 0.5 * (lo + hi) + 0.3 * (hi - lo) * (np.random.default_rng(seed).random(arm.n) - 0.5)


def presets_table() -> list[str]:
    """Each preset at its own control rate: pushed 0.2 rad of arc, prediction beside MuJoCo."""
    rows = ["| arm | preset | options | rate (Hz) | per-cycle options | sigma* predicted (rad) | MuJoCo end (rad) |"
            " zeta predicted | zeta fitted | fast pole predicted (1/s) | settle predicted (s) | settle fitted (s) |"
            " settle measured (s) | max tip error (mm) |", "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    cases: list[tuple[str, str, dict[str, Any], float, bool]] = [
        ("panda", "franka-ros", {}, 14.0, False), ("panda", "franka-ros", {}, 14.0, True),
        ("panda", "franka-ros", {"nullspace_stiffness": 20.0}, 3.0, False),
        ("panda", "franka-ros", {"nullspace_stiffness": 20.0}, 3.0, True),
        ("panda", "franka-ros2", {}, 3.0, False), ("panda", "franka-ros2", {}, 3.0, True),
        ("panda", "robosuite-osc", {}, 4.0, False), ("panda", "robosuite-osc", {"uncouple_pos_ori": False}, 4.0, False),
        ("panda", "isaaclab-osc", {}, 4.0, False), ("panda", "isaaclab-osc", {"nullspace_damping_ratio": 0.7}, 3.0, False),
        ("g1", "robosuite-osc", {}, 3.0, False), ("g1", "isaaclab-osc", {"nullspace_damping_ratio": 0.7}, 3.0, False),
        ("baxter", "franka-ros", {"nullspace_stiffness": 20.0}, 3.0, False),
        ("baxter", "robosuite-osc", {}, 8.0, False), ("baxter", "robosuite-osc", {"kp": 2500.0}, 8.0, False)]
    for robot, name, options, duration, per_cycle in cases:
        arm = sm.load(robot)
        q = {"panda": READY, "baxter": BAXTER}.get(robot)
        q = mid_pose(arm) if q is None else q
        curve = sm.trace(arm, q)
        mode = nullspace_mode(arm, curve, name, posture=q, **options).start_mode
        rate = mode.sampled.control_rate
        q0 = curve.configuration_at(PUSH)
        extra = sampled_options(name) if per_cycle else {}
        result = run(arm, q0, preset(arm, q0, name, posture=q, **options, **extra), duration, rate=rate)
        x = PUSH + result.arc_length - mode.equilibrium.arc_length
        fitted = fit_mode(result.t, x, mode.omega, mode.damping_ratio)
        listed = ", ".join(f"{k} {v}" if isinstance(v, bool) else f"{k} {v:g}" for k, v in options.items()) or "defaults"
        cycle = ", ".join(f"{k} {v:g}" for k, v in extra.items()) or "off"
        zeta = mode.damping_ratio
        fast = mode.omega * (zeta + np.sqrt(zeta * zeta - 1.0)) if zeta > 1 else float("nan")  # over-damped only
        rows.append(f"| {robot} | {name} | {listed} | {rate:g} | {cycle} | {mode.equilibrium.arc_length:.4f} |"
                    f" {mode.equilibrium.arc_length + x[-1]:.4f} | {mode.damping_ratio:.3f} | {fitted.damping_ratio:.3f} |"
                    f" {fast:.3g} | {mode.settle_time:.3f} | {fitted.settle_time:.3f} | {measured_settle(result.t, x):.3f} |"
                    f" {1e3 * result.task_error.max():.2f} |")
    rows += ["", "| arm | preset | check | prediction | MuJoCo |", "|---|---|---|---|---|"]
    panda = sm.load("panda")
    curve = sm.trace(panda, READY)
    free = nullspace_mode(panda, curve, "libfranka")
    assert free.free is not None
    q0 = curve.configuration_at(PUSH)
    tau, duration = free.free.decay_time, 3.0
    u0 = curve.configuration_at(PUSH + 1e-5) - curve.configuration_at(PUSH - 1e-5)  # along the travel
    u0 /= np.linalg.norm(u0)
    for label, speed in (("at rest, pushed 0.2 rad", 0.0), ("pushed 0.2 rad and nudged 0.1 rad/s", 0.1)):
        result = run(panda, q0, preset(panda, q0, "libfranka"), duration, qd0=speed * u0)
        said = PUSH + speed * tau * (1.0 - np.exp(-duration / tau))
        rows.append(f"| panda | libfranka | {label} | free (no posture spring, m/d_arm = {tau:.3g} s): at"
                    f" {said:.4f} rad after {duration:g} s | {PUSH + result.arc_length[-1]:.4f} rad, tip error"
                    f" {1e3 * result.task_error.max():.2f} mm |")
    stiff = dict(nullspace_stiffness=20.0, stiffness=(800.0, 40.0))
    sampled = nullspace_mode(panda, curve, "franka-ros", posture=READY, **stiff).start_sampled
    slow = run(panda, READY, preset(panda, READY, "franka-ros", **stiff), 0.5, qd0=0.01 * np.ones(7))
    rows.append(f"| panda | franka-ros | task stiffness (800 N/m, 40 N m/rad), sampled-control check at 1 kHz |"
                f" {'stable' if sampled.controller_stable else 'unstable'}, stable above"
                f" {sampled.controller_min_rate:.4g} Hz | 1 kHz: {slow.status}"
                + (f" at t = {slow.t[-1] * 1e3:.1f} ms" if slow.status == "diverged" else "") + " |")
    g1 = sm.load("g1")
    q = mid_pose(g1)
    sampled = nullspace_mode(g1, q, "franka-ros", nullspace_stiffness=20.0, posture=q).start_sampled
    slow = run(g1, q, preset(g1, q, "franka-ros", nullspace_stiffness=20.0), 0.1, qd0=0.01 * np.ones(g1.n))
    fast_rate = 1.25 * sampled.controller_min_rate
    fast = run(g1, q, preset(g1, q, "franka-ros", nullspace_stiffness=20.0), 0.05, rate=fast_rate,
               qd0=0.01 * np.ones(g1.n))
    rows.append(f"| g1 | franka-ros | sampled-control check at 1 kHz | largest eigenvalue of H^-1 G"
                f" {sampled.controller_eigenvalue:.4g} 1/s: {'stable' if sampled.controller_stable else 'unstable'},"
                f" stable above {sampled.controller_min_rate:.4g} Hz | 1 kHz: {slow.status}"
                + (f" at t = {slow.t[-1] * 1e3:.1f} ms" if slow.status == "diverged" else "")
                + f"; {fast_rate:.0f} Hz: {fast.status} |")
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=None, help="folder for the figures")
    parser.add_argument("--only", choices=("settle", "checks", "isaac", "atlas", "presets"), nargs="*", default=None)
    args = parser.parse_args()
    sections = [("settle", "Where and how the elbow settles", settle_table),
                ("checks", "The other checks", checks_table),
                ("isaac", "A soft null space driven into a joint limit", isaac_table),
                ("atlas", "Franka's damping ratio across the workspace", lambda: franka_atlas(args.out)),
                ("presets", "The presets, each at its own control rate", presets_table)]
    for key, title, table in sections:
        if args.only and key not in args.only:
            continue
        print(f"### {title}\n")
        print("\n".join(table()))
        print()
        sys.stdout.flush()


if __name__ == "__main__":
    main()
