"""Fast self-motion kinetics paths, registered per arm type (the kinetics layer knows the robots, not the reverse).

:func:`~selfmotion.pointwise.evaluate.kinetics` asks :func:`fast_path` for the arm's type: a registered
``one(arm, q, check_limits)`` computes one configuration (it must give the general path's values to
round-off, raise its :class:`~selfmotion.errors.SingularConfigurationError` and, with ``check_limits``,
warn as :func:`~selfmotion.kinematics.joint_coordinates.warn_outside_limits` does). Its ``q`` is a float64 array that
nobody checked, so that the hot path checks it once, in compiled code: ``one`` returns None for a ``q``
of another shape than (n,) or an arm without exactly one degree of redundancy (:func:`kinetics` then
checks them and raises, as for any arm), and refuses what :func:`~selfmotion.validation.as_configuration`
refuses (NaN, infinite, beyond :data:`~selfmotion.validation.MAX_JOINT_VALUE`) with its error. A registered ``batch(arm, q)``
computes a stack (B, n) and returns singular rows as NaN, flagged. An arm type with neither takes the
general path (J, Jdot, H, c, g), which is the check.

The planar closed form registers when this package is imported; the URDF path needs Pinocchio, so it is
registered by importing :mod:`selfmotion.pointwise.urdf` the first time a URDF arm asks (start-up time).
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from typing import Any, Callable

from ..robots.base import Arm

#: Batches are handed to a registered ``batch`` in blocks of this many rows (unless it says otherwise).
BLOCK = 65536

#: Arm classes' modules whose fast paths live in a module imported on first use (it needs Pinocchio).
_PROVIDERS = {"selfmotion.robots.urdf": "selfmotion.pointwise.urdf"}


@dataclass(frozen=True)
class FastPath:
    """The registered fast paths of one arm type (either may be None: the general path).

    Attributes:
        one: ``one(arm, q, check_limits) -> Kinetics | None`` for one float64 array ``q`` (module doc).
        batch: ``batch(arm, q) -> KineticsBatch`` for validated ``q`` (B, n).
        block: rows per call of ``batch`` (None: the whole stack at once, for a compiled closed form
            that makes no temporaries, where blocks would only add a concatenation).
    """

    one: Callable[[Any, Any, bool], Any] | None = None  # its q: a float64 array, shape and values unchecked
    batch: Callable[[Any, Any], Any] | None = None
    block: int | None = BLOCK


_REGISTRY: dict[type, FastPath] = {}
_NONE = FastPath()


def register_fast_path(arm_type: type, one: Callable[[Any, Any, bool], Any] | None = None,
                       batch: Callable[[Any, Any], Any] | None = None, block: int | None = BLOCK) -> None:
    """Register ``one`` / ``batch`` for ``arm_type`` and its subclasses."""
    _REGISTRY[arm_type] = FastPath(one, batch, block)


def fast_path(arm: Arm) -> FastPath:
    """The fast paths registered for ``arm``'s type (nearest in its MRO), or none."""
    path = _REGISTRY.get(arm.__class__)
    if path is not None:  # the arm's own type: the first of its MRO (one lookup on the hot path)
        return path
    for cls in type(arm).__mro__:
        path = _REGISTRY.get(cls)
        if path is None and cls.__module__ in _PROVIDERS:
            importlib.import_module(_PROVIDERS[cls.__module__])  # registers it (Pinocchio: start-up time)
            path = _REGISTRY.get(cls)
        if path is not None:
            return path
    return _NONE
