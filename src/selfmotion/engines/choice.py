"""The engines of :func:`~selfmotion.simulation.run.simulate` as objects that hold their own options.

* :class:`BuiltinEngine`: the controller's joint acceleration integrated exactly as an ODE (SciPy);
  its options are the integrator's (``rtol``, ``atol``, ``method``, ``max_time_step`` in s).
* :class:`MujocoEngine`: MuJoCo integrates the arm under the controller's torque, sampled at
  ``control_rate`` (Hz) and held between updates, ``physics_substeps`` MuJoCo steps per control period;
  ``keep_joint_damping`` keeps the URDF's joint damping in the simulated plant.

:data:`ENGINES` is the registry: name -> engine class; ``simulate(engine="mujoco")`` is shorthand for
``simulate(engine=MujocoEngine())`` (with the engine keywords of ``simulate`` as its options).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Any, ClassVar, Union

from ..errors import InvalidInputError

#: Loosest integrator tolerance accepted (``rtol``, ``atol``).
MAX_TOLERANCE = 1e-2
#: SciPy integrators accepted by ``method``.
INTEGRATORS = ("DOP853", "RK45", "RK23", "Radau", "BDF", "LSODA")
#: Default number of MuJoCo physics steps per control period.
DEFAULT_SUBSTEPS = 2


def _positive(value: Any, name: str, allow_inf: bool = False) -> float:
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise InvalidInputError(f"{name} must be a positive number, got {value!r}") from None
    if not (number > 0.0) or (math.isinf(number) and not allow_inf):
        raise InvalidInputError(f"{name} must be a positive {'time step (s) or inf' if allow_inf else 'number'},"
                                f" got {value!r}")
    return number


@dataclass(frozen=True)
class BuiltinEngine:
    """The built-in engine and its integrator's options (see the module doc).

    Attributes:
        rtol, atol: relative and absolute tolerances of the integrator (on ``q``, ``qd`` and the arc length),
            at most :data:`MAX_TOLERANCE`.
        method: a SciPy integrator (:data:`INTEGRATORS`).
        max_time_step: largest integrator step, s (inf: no limit).
    """

    rtol: float = 1e-10
    atol: float = 1e-10
    method: str = "DOP853"
    max_time_step: float = math.inf
    name: ClassVar[str] = "builtin"

    def __post_init__(self) -> None:
        rtol, atol = _positive(self.rtol, "rtol"), _positive(self.atol, "atol")
        if rtol > MAX_TOLERANCE or atol > MAX_TOLERANCE:
            raise InvalidInputError(
                f"rtol={rtol:g} and atol={atol:g} must be at most {MAX_TOLERANCE:g}: looser tolerances let the "
                "integrator take steps that mean nothing; the default is 1e-10")
        if self.method not in INTEGRATORS:
            raise InvalidInputError(f"unknown integrator {self.method!r}; choose one of: {', '.join(INTEGRATORS)}")
        object.__setattr__(self, "max_time_step", _positive(self.max_time_step, "max_time_step", allow_inf=True))
        object.__setattr__(self, "rtol", rtol)
        object.__setattr__(self, "atol", atol)


@dataclass(frozen=True)
class MujocoEngine:
    """The MuJoCo engine and its options (see the module doc).

    Attributes:
        control_rate: control updates per second, Hz; ``None``: the preset's own rate (Franka 1000,
            robosuite 500, IsaacLab 120), else 1000.
        physics_substeps: MuJoCo steps per control period (timestep = 1 / (rate * substeps)).
        keep_joint_damping: keep the URDF's ``<dynamics damping>`` in the plant (``False``: the same plant as
            the built-in engine; the controller's model never has it).
    """

    control_rate: float | None = None
    physics_substeps: int = DEFAULT_SUBSTEPS
    keep_joint_damping: bool = True
    name: ClassVar[str] = "mujoco"

    def __post_init__(self) -> None:
        if self.control_rate is not None:
            object.__setattr__(self, "control_rate", _positive(self.control_rate, "control_rate"))
        substeps = self.physics_substeps
        if isinstance(substeps, bool) or not isinstance(substeps, int) or substeps < 1:
            raise InvalidInputError(f"physics_substeps must be a positive integer, got {substeps!r}")


Engine = Union[BuiltinEngine, MujocoEngine]

#: The registry of engines: name -> class (the names are ``simulate``'s ``engine=`` shorthands).
ENGINES: dict[str, type[BuiltinEngine] | type[MujocoEngine]] = {"builtin": BuiltinEngine, "mujoco": MujocoEngine}


def as_engine(engine: str | Engine, **settings: Any) -> Engine:
    """The engine object of ``engine``: a registered name (built with those of ``settings`` it takes; the
    others are ignored, as they apply to the other engine), or an engine object as it is (then every
    setting must be at its default: an option is given in one place)."""
    if isinstance(engine, (BuiltinEngine, MujocoEngine)):
        defaults = {f.name: f.default for cls in ENGINES.values() for f in fields(cls)}
        given = sorted(name for name, value in settings.items() if name in defaults and value != defaults[name]
                       and not (value is defaults[name]))
        if given:
            raise InvalidInputError(f"give {', '.join(given)} in {type(engine).__name__}(...), not as keywords of"
                                    " simulate as well")
        return engine
    cls = ENGINES.get(engine) if isinstance(engine, str) else None
    if cls is None:
        raise InvalidInputError(f"unknown engine {engine!r}; choose one of: {', '.join(ENGINES)}"
                                " (or pass BuiltinEngine(...) / MujocoEngine(...))")
    names = {f.name for f in fields(cls)}
    return cls(**{name: value for name, value in settings.items() if name in names})
