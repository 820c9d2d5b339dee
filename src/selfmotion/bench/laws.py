"""The null-space laws of the bench: which presets, at which rate, with which options per test.

Every law runs at its preset's own control rate (``selfmotion controllers --json``: franka_ros, franka_ros2,
libfranka, Khatib's operational space and the paper's schemes at 1 kHz, robosuite's OSC at 500 Hz, IsaacLab's
at 120 Hz). The **drift** test turns the posture spring off (``K_n = 0``: every preset's null-space damping
is then its own default, ``2 sqrt(K_n) = 0`` for the impedance laws); the **settle** test keeps the preset's
default posture gains. Khatib's ``operational-space`` has ``K_n = 0`` by default: the bench gives it
franka_ros2's ``K_n = 20`` (``D_n = 2 sqrt(K_n)``), so that the two differ only in the projector (kinematic
damped pseudoinverse against dynamically consistent): Hermus et al.'s question.
"""

from __future__ import annotations

from typing import Any

from ..errors import InvalidInputError
from ..controllers import CONTROLLERS
from ..controllers.listing import describe

#: The default laws: the six published presets and two of the paper's schemes.
DEFAULT_LAWS = ("franka-ros", "franka-ros2", "libfranka", "robosuite-osc", "isaaclab-osc", "operational-space",
                "torque-min", "stabilized")

#: The option that is the posture stiffness, per law that has one (set to 0 for the drift test).
_SPRING = {"franka-ros": "nullspace_stiffness", "franka-ros2": "nullspace_stiffness",
           "robosuite-osc": "nullspace_kp", "isaaclab-osc": "nullspace_stiffness",
           "operational-space": "nullspace_stiffness", "cartesian-impedance": "nullspace_stiffness"}

#: Posture gains the bench sets where the preset's default has none (module docstring).
_SETTLE_GAINS: dict[str, dict[str, float]] = {"operational-space": {"nullspace_stiffness": 20.0}}

#: Laws without a posture law: no settle test (nothing pulls the elbow back).
NO_POSTURE = ("libfranka", "torque-min", "stabilized", "pseudoinverse", "inertia-weighted", "null-space-damping")


def check_laws(laws: Any) -> tuple[str, ...]:
    """The laws as a tuple of known controller names, or :class:`InvalidInputError`."""

    chosen = tuple(laws)
    if not chosen:
        raise InvalidInputError("give at least one null-space law (e.g. franka-ros)")
    unknown = [law for law in chosen if law not in CONTROLLERS]
    if unknown:
        raise InvalidInputError(f"unknown law(s) {', '.join(map(repr, unknown))}; "
                                f"choose from: {', '.join(CONTROLLERS)}")
    if len(set(chosen)) != len(chosen):
        raise InvalidInputError("a law is named twice; name each once")
    return chosen


def control_rate(law: str) -> float:
    """The preset's control rate, Hz (``selfmotion controllers``)."""

    return float(describe(law)["control_rate"])


def drift_options(law: str) -> dict[str, Any]:
    """The controller options of the drift test: the posture spring off."""
    key = _SPRING.get(law)
    return {} if key is None else {key: 0.0}


def settle_options(law: str) -> dict[str, Any] | None:
    """The controller options of the settle test (the preset's defaults), ``None`` for a law with no posture law."""
    if law in NO_POSTURE:
        return None
    return dict(_SETTLE_GAINS.get(law, {}))
