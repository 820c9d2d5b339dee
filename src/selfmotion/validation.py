"""Input checks shared by every public function (shapes, finiteness)."""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .errors import InvalidInputError


def as_vector(value: ArrayLike, size: int, name: str, *, batch: bool = False) -> NDArray[np.float64]:
    """Return ``value`` as a float array of shape ``(size,)`` (or ``(B, size)`` if ``batch``).

    Raises :class:`InvalidInputError` for a wrong length or a NaN/inf entry.
    """
    array = _as_array(value, size, name, batch)
    if not np.all(np.isfinite(array)):
        _refuse_non_finite(array, name)
    return array


def _as_array(value: ArrayLike, size: int, name: str, batch: bool) -> NDArray[np.float64]:
    """``value`` as a float array of shape ``(size,)`` (or ``(B, size)``), not yet checked for finiteness."""
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"{name} must be numeric, got {value!r}") from exc
    ok_shapes = array.ndim == 1 or (batch and array.ndim == 2)
    if not ok_shapes or array.shape[-1] != size:
        expected = f"({size},)" + (f" or (batch, {size})" if batch else "")
        raise InvalidInputError(
            f"{name} must have shape {expected}, got shape {array.shape}: give exactly {size} values"
        )
    return array


def _refuse_non_finite(array: NDArray[np.float64], name: str) -> None:
    raise InvalidInputError(f"{name} contains NaN or infinite values: {array.tolist()}")


def as_positive(value: float, name: str) -> float:
    """A finite, strictly positive float."""
    number = float(value)
    if not np.isfinite(number) or number <= 0.0:
        raise InvalidInputError(f"{name} must be a finite positive number, got {value!r}")
    return number


#: Largest joint value accepted, rad (or m): beyond it a float's spacing exceeds 1e-10 and
#: sums of angles overflow for 1e308; reduce revolute angles modulo 2 pi.
MAX_JOINT_VALUE = 1e6


def as_configuration(value: ArrayLike, size: int, name: str = "q", *, batch: bool = False) -> NDArray[np.float64]:
    """:func:`as_vector` for joint values: also refuses ``|q_i| > MAX_JOINT_VALUE`` (rad or m).

    Such a value is finite but meaningless: its float spacing is coarser than
    1e-10 rad, and near 1e308 the sums of joint angles overflow to infinity
    (NumPy warnings, then a failed SVD) instead of giving an answer.
    """
    array = _as_array(value, size, name, batch)
    # Two reductions without temporaries (the batched hot path): NaN fails both comparisons.
    if array.size and not (-MAX_JOINT_VALUE <= array.min() and array.max() <= MAX_JOINT_VALUE):
        if not np.all(np.isfinite(array)):
            _refuse_non_finite(array, name)
        largest = float(np.max(np.abs(array)))
        raise InvalidInputError(
            f"{name} has a joint value of magnitude {largest:.3g}, beyond {MAX_JOINT_VALUE:.0e} rad (or m), where "
            "floating point loses the angle; reduce revolute angles modulo 2 pi"
        )
    return array


def as_arm(arm: object, function: str) -> None:
    """Refuse anything but an arm model (a catalog name, for instance) with a message that says what to pass."""
    if isinstance(arm, (str, bytes)) or not all(hasattr(arm, name) for name in ("n", "m", "jacobian", "inertia")):
        shown = repr(arm) if isinstance(arm, (str, bytes)) else type(arm).__name__
        example = f"sm.load({arm!r})" if isinstance(arm, str) else "sm.load('planar3')"
        raise InvalidInputError(f"{function} needs an arm model, got {shown}: pass {example}")


def available_memory() -> int | None:
    """Bytes of memory available to a new computation (``MemAvailable`` of /proc/meminfo), or ``None`` if unknown."""
    try:
        with open("/proc/meminfo", encoding="ascii") as stream:
            for line in stream:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        import os

        return int(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_AVPHYS_PAGES"))
    except (ValueError, OSError, AttributeError):
        return None


def check_memory(needed: float, what: str, fix: str) -> None:
    """Refuse up front a computation estimated to need more than the available memory.

    Args:
        needed: estimated bytes.
        what: what needs them, e.g. ``"planar100000's 100000 x 100000 matrices"``.
        fix: what to do instead, e.g. ``"choose fewer links"``.
    """
    available = available_memory()
    if available is not None and needed > available:
        raise InvalidInputError(
            f"{what} would need about {_bytes(needed)}, more than the {_bytes(available)} of memory available; {fix}"
        )


def _bytes(count: float) -> str:
    for unit, size in (("TB", 1e12), ("GB", 1e9), ("MB", 1e6)):
        if count >= size:
            return f"{count / size:.3g} {unit}"
    return f"{count / 1e3:.3g} kB"


def as_gravity_vector(gravity: ArrayLike | float) -> NDArray[np.float64]:
    """Gravity in world axes (3,), m/s^2, from a 3-vector or a magnitude (a number: along -z)."""
    try:
        vector = np.asarray(gravity, dtype=float)
    except (TypeError, ValueError):
        raise InvalidInputError(f"gravity is a number or a 3-vector in m/s^2, got {gravity!r}") from None
    if vector.ndim == 0:
        vector = np.array([0.0, 0.0, -float(vector)]) + 0.0  # + 0.0: no negative zero
    return as_vector(vector, 3, "gravity")


def renamed_keyword(options: dict[str, Any], old: str, new: str, value: Any, default: Any) -> Any:
    """The value of keyword ``new``, or of its deprecated old name ``old`` popped from ``options`` (with a
    ``DeprecationWarning``); both given is an :class:`~selfmotion.errors.InvalidInputError`."""
    if old not in options:
        return value
    old_value = options.pop(old)
    if value is not default and value != default:
        raise InvalidInputError(f"give {new}= only ({old}= is its old name)")
    warnings.warn(f"the keyword {old}= is now {new}=; the old name will be removed", DeprecationWarning, stacklevel=3)
    return old_value
