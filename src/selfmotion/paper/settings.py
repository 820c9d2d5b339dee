"""What the reproduction computes: :class:`PaperSettings`, and the paper's constants."""

from __future__ import annotations

from dataclasses import dataclass

from ..simulation.run import DEFAULT_SPEED_CAP
from ..curves.travel import DIRECTIONS  # noqa: F401 - the two directions of the paper's runs, re-exported
from ..styles import VIEW_321  # noqa: F401 - the paper's line of sight for Fig. 3 (and our Fig. 5), re-exported

PAPER = ('A. A. Maciejewski, "Kinetic Limitations on the Use of Redundancy in Robotic Manipulators", '
         "IEEE Trans. Robotics and Automation 7(2), 1991")




@dataclass(frozen=True)
class PaperSettings:
    """What to reproduce, and how long to simulate.

    Attributes:
        targets: tip x positions (m), y = 0, of the Fig. 2/3/5 family.
        singular_target: the x (m) whose curves pass through S1..S3.
        highlight_target: the x (m) of Figs. 3 (A..D), 4, 6 and 7.
        speed: initial self-motion speed, rad/s (Figs. 4, 6, 7).
        schemes: simulated schemes (names of :data:`selfmotion.kinematics.schemes.SCHEMES`).
        stable_duration: simulated time from E, s.
        unstable_duration: simulated time from F when the speed law predicts no divergence, s.
        max_duration: longest simulation, s (F is simulated until just past the
            speed law's predicted divergence, at most this).
        speed_cap: joint-speed norm at which a run counts as diverged, rad/s.
        rtol: integrator tolerance (relative and absolute).
        samples_per_second: output samples per simulated second.
        mujoco_control_rate: control rate (Hz) of the MuJoCo re-runs of the Fig. 6/7
            torque-minimization runs (:mod:`selfmotion.paper.mujoco_claims`); ``None`` (default)
            skips them (they add about a minute; ``selfmotion paper --mujoco`` runs them at 1 kHz).
    """

    targets: tuple[float, ...] = (1.01, 1.25, 1.50, 1.75, 2.00, 2.25, 2.50, 2.75, 3.00)
    singular_target: float = 1.00
    highlight_target: float = 2.00
    speed: float = 1.0
    schemes: tuple[str, ...] = ("pseudoinverse", "torque-min", "stabilized")
    stable_duration: float = 8.0
    unstable_duration: float = 8.0
    max_duration: float = 40.0
    speed_cap: float = DEFAULT_SPEED_CAP
    rtol: float = 1e-8
    samples_per_second: float = 50.0
    mujoco_control_rate: float | None = None
