"""The whole linearized loop: its hold discretization against an ODE solver, its settle time against the
iterated map, its modes against the 1-D mode, and its slow coupled mode against MuJoCo."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import selfmotion as sm
from selfmotion.bench.filtered_loop import hold_discretization
from selfmotion.bench.full_loop import LinearLoop, linear_loop

READY = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])


def test_the_hold_discretization_is_the_held_plant_integrated():
    rng = np.random.default_rng(0)
    n, period = 3, 0.01
    a = rng.normal(size=(n, n))
    inertia, gravity, damping = a @ a.T + n * np.eye(n), rng.normal(size=(n, n)), np.diag(rng.uniform(0, 2, n))
    x0, u = rng.normal(size=2 * n), rng.normal(size=n)
    phi, gamma = hold_discretization(inertia, gravity, damping, period)

    def plant(_, x):
        return np.concatenate([x[n:], np.linalg.solve(inertia, u - gravity @ x[:n] - damping @ x[n:])])

    exact = solve_ivp(plant, (0, period), x0, rtol=1e-12, atol=1e-14).y[:, -1]
    np.testing.assert_allclose(phi @ x0 + gamma @ u, exact, rtol=0, atol=1e-11)


def _oscillator(rate: float, omega: float, zeta: float) -> LinearLoop:
    """A unit-inertia joint under ``tau = -omega^2 q - 2 zeta omega qd``, sampled at ``rate`` (one joint, t = 1)."""
    phi, gamma = hold_discretization(np.eye(1), np.zeros((1, 1)), np.zeros((1, 1)), 1.0 / rate)
    one_period = phi + gamma @ np.array([[-omega ** 2, -2 * zeta * omega]])
    multipliers, modes = np.linalg.eig(one_period)
    return LinearLoop(np.zeros(1), rate, multipliers, modes, np.ones(1)), one_period


@pytest.mark.parametrize("zeta", [0.2, 1.5])
def test_settle_time_is_the_last_exit_of_the_iterated_map(zeta):
    loop, one_period = _oscillator(1000.0, 3.0, zeta)
    x, arcs = np.array([0.2, 0.0]), []
    for _ in range(20_000):
        arcs.append(x[0])
        x = one_period @ x
    arcs = np.array(arcs)
    np.testing.assert_allclose(loop.arc_response(np.array([0.2]), np.arange(200.0)), arcs[:200], atol=1e-12)
    last = int(np.flatnonzero(np.abs(arcs) > 0.004)[-1])
    assert loop.settle_time(np.array([0.2]), 0.004) == pytest.approx((last + 1) / 1000.0)
    assert loop.stable and loop.slowest_decay == pytest.approx(zeta * 3.0 if zeta < 1 else
                                                               3.0 * (zeta - np.sqrt(zeta ** 2 - 1)), rel=1e-2)
    unstable, _ = _oscillator(1000.0, 3.0, -0.1)
    assert not unstable.stable and unstable.settle_time(np.array([0.2]), 0.004) == float("inf")


def test_the_full_loop_holds_the_1d_modes_roots():
    """Sampled fast (20 kHz, near the continuous loop) at the Panda ready pose, robosuite-osc's linearized loop has
    the 1-D null-space mode's roots ``-zeta omega +- omega sqrt(zeta^2 - 1)`` among its rates (within 1 %)."""
    from selfmotion.simulation.run import build_controller

    arm = sm.load("panda")
    curve = sm.trace(arm, READY)
    stable = sm.nullspace_mode(arm, curve, "robosuite-osc").mode_at(0.0)
    ctl = build_controller(arm, READY, "robosuite-osc", None, None, 1.0, {"posture": READY})
    rates = linear_loop(arm, ctl, READY, 20_000.0).rates
    root = np.sqrt(complex(stable.damping_ratio ** 2 - 1.0))
    for expected in (-stable.damping_ratio * stable.omega + stable.omega * root,
                     -stable.damping_ratio * stable.omega - stable.omega * root):
        assert np.min(np.abs(rates - expected)) < 0.01 * abs(expected)


@pytest.mark.slow
def test_a_slow_coupled_mode_is_what_mujoco_shows():
    """robosuite-osc on TIAGo (bench pose 8, the URDF's 1 N m s/rad joint damping, a soft task): the 1-D mode says
    5.7 s, the whole loop a 0.081 1/s mode and 27.7 s; MuJoCo's 2 % settle time is the whole loop's (10 %)."""
    from selfmotion.bench.metrics import run_case
    from selfmotion.bench.options import BenchOptions
    from selfmotion.bench.poses import sample_poses

    arm = sm.load("tiago")
    q = sample_poses(arm, 9, 0, 2)[8]
    rows = {row.test: row for row in run_case(arm, "robosuite-osc", 8, q, BenchOptions(drift_time=0.5))}
    full, one_d = rows["settle-full"], rows["settle"]
    assert full.simulated == pytest.approx(full.predicted, rel=0.10)
    assert one_d.predicted < 0.3 * one_d.simulated  # the 1-D mode cannot see it
    assert rows["end"].met and "slowest mode -0.081" in full.note


def test_a_slow_mode_of_tiny_weight_does_not_stall_the_settle_scan():
    """Two decoupled joints: 0.99 per cycle carrying the push, 1 - 1e-12 per cycle with 1e-6 rad of it (under the
    band from the start). The exit is the fast joint's (iterated: cycle 390), found at once; before, the scan
    started back from the slow mode's envelope bound, 3.9e12 cycles."""
    multipliers = np.array([0.99, 1.0 - 1e-12, 0.5, 0.5])
    loop = LinearLoop(np.zeros(2), 1000.0, multipliers, np.eye(4), np.ones(2))
    start = np.array([0.2, 1e-6])
    j = np.arange(2000.0)
    arcs = 0.2 * 0.99 ** j + 1e-6 * (1.0 - 1e-12) ** j
    last = int(np.flatnonzero(np.abs(arcs) > 0.004)[-1])
    assert loop.settle_time(start, 0.004) == pytest.approx((last + 1) / 1000.0)
    assert loop.settle_time(start, 0.3) == 0.0


@pytest.mark.parametrize("start, band", [([np.nan], 0.004), ([0.2], 0.0), ([0.2], -1.0), ([0.2], np.inf),
                                         ([0.2, 0.1], 0.004)])
def test_a_settle_time_of_a_bad_start_or_band_is_refused(start, band):
    """A NaN start or a band that is not positive would never let the envelope scan end: refused in one line."""
    from selfmotion.errors import InvalidInputError

    loop, _ = _oscillator(1000.0, 3.0, 0.7)
    with pytest.raises(InvalidInputError):
        loop.settle_time(np.array(start), band)
