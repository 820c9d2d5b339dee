"""The settings of a bench run (frozen: they are part of its fingerprint, so a resumed run uses the same)."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

from ..errors import InvalidInputError

#: Longest MuJoCo timestep by arm, s: the xArm 7's URDF declares 2 N m s/rad of damping on a light wrist, which
#: MuJoCo's RK4 at 0.5 ms cannot integrate stably by itself (docs/nullspace-gains.md: 10 substeps at 1 kHz, 0.1 ms);
#: at 120 Hz that needs 84 substeps, not 10.
ARM_TIMESTEP = {"xarm7": 1e-4}


@dataclass(frozen=True)
class BenchOptions:
    """Durations and sizes of the tests (issue 22 item 1).

    Attributes:
        drift_speed: the self-motion nudge ``s0``, rad/s (``qd0 = s0 u``).
        drift_time: how long the drift run lasts; its last ``|qd|`` is the drift, s.
        push: arc length the settle run starts from its pose along the curve, rad.
        settle_band: the settle band as a fraction of the push (2 %).
        settle_cap: longest settle run, s (a run lasts ``1.5 T_settle + 0.5`` s predicted, at least 2 s).
        output_rate: samples per simulated second of the recorded runs, Hz.
        physics_substeps: MuJoCo steps per control period (at least as many as an arm of ARM_TIMESTEP needs).
    """

    drift_speed: float = 0.1
    drift_time: float = 5.0
    push: float = 0.2
    settle_band: float = 0.02
    settle_cap: float = 30.0
    output_rate: float = 200.0
    physics_substeps: int = 2

    def __post_init__(self) -> None:
        for name in ("drift_speed", "drift_time", "push", "settle_band", "settle_cap", "output_rate"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and value > 0 and value < float("inf")):
                raise InvalidInputError(f"{name} must be a positive finite number, got {value!r}")
        if not isinstance(self.physics_substeps, int) or self.physics_substeps < 1:
            raise InvalidInputError(f"physics_substeps must be a positive integer, got {self.physics_substeps!r}")

    def substeps(self, arm_name: str, control_rate: float, damping_rate: float = 0.0) -> int:
        """MuJoCo steps per control period for ``arm_name`` at ``control_rate`` (Hz); ``damping_rate``: the plant's
        own joint damping's fastest decay at the run's start (1/s, :func:`selfmotion.engines.mujoco.damping_rate`),
        integrated by RK4 at half its stability limit (TIAGo's 1 N m s/rad wrist at IsaacLab's 120 Hz: 2 steps of
        4.2 ms 'diverge' in 8 ms from the integrator alone)."""
        from ..engines.mujoco import damping_substeps

        longest = ARM_TIMESTEP.get(arm_name)
        needed = 1 if longest is None else math.ceil(1.0 / (control_rate * longest) - 1e-9)
        return max(self.physics_substeps, needed, damping_substeps(damping_rate, control_rate, margin=2.0))

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


#: The smoke bench's shorter runs (CI: 2 laws x 2 arms x 2 poses under a minute).
SMOKE_OPTIONS = BenchOptions(drift_time=1.0, settle_cap=3.0)
