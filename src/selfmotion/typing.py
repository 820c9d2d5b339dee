"""Type aliases shared by every module.

``Array`` is a NumPy array of float64: joint values (rad, or m for prismatic
joints), torques (N m) and every other real-valued quantity; its shape is
stated where it is used.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

#: A float64 NumPy array (shapes are given in each docstring).
Array = NDArray[np.float64]

__all__ = ["Array"]
