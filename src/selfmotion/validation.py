"""Input checks shared by every public function (shapes, finiteness)."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .errors import InvalidInputError


def as_vector(value: ArrayLike, size: int, name: str, *, batch: bool = False) -> NDArray[np.float64]:
    """Return ``value`` as a float array of shape ``(size,)`` (or ``(B, size)`` if ``batch``).

    Raises :class:`InvalidInputError` for a wrong length or a NaN/inf entry.
    """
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
    if not np.all(np.isfinite(array)):
        raise InvalidInputError(f"{name} contains NaN or infinite values: {array.tolist()}")
    return array


def as_positive(value: float, name: str) -> float:
    """A finite, strictly positive float."""
    number = float(value)
    if not np.isfinite(number) or number <= 0.0:
        raise InvalidInputError(f"{name} must be a finite positive number, got {value!r}")
    return number
