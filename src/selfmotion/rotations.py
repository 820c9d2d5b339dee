"""Roll, pitch, yaw: the one conversion between three angles and a rotation matrix, used everywhere a
target or an orientation is given as angles (``selfmotion trace --target``, atlas orientations and tables).

``(roll, pitch, yaw)`` in rad are rotations about the fixed x, y and z axes, in that order (URDF's ``rpy``):
``R = Rz(yaw) Ry(pitch) Rx(roll)`` (SciPy's extrinsic ``"xyz"`` Euler angles). A pose is ``[[R, p], [0, 1]]``
with the position ``p`` in m.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from .typing import Array


def rpy_to_matrix(rpy: ArrayLike) -> Array:
    """``R = Rz(yaw) Ry(pitch) Rx(roll)`` of ``rpy`` (3,) or (K, 3), rad: shape (3, 3) or (K, 3, 3)."""
    from scipy.spatial.transform import Rotation  # SciPy on first use, not with selfmotion

    return np.asarray(Rotation.from_euler("xyz", np.asarray(rpy, dtype=float)).as_matrix())


def matrix_to_rpy(matrix: ArrayLike) -> Array:
    """The ``(roll, pitch, yaw)`` (rad; pitch in [-pi/2, pi/2]) of a rotation (3, 3) or a stack (K, 3, 3)."""
    from scipy.spatial.transform import Rotation

    return np.asarray(Rotation.from_matrix(np.asarray(matrix, dtype=float)).as_euler("xyz"))


def pose_from_position_rpy(values: ArrayLike) -> Array:
    """The 4x4 pose of ``x y z`` (m) and ``roll pitch yaw`` (rad): six values."""
    values = np.asarray(values, dtype=float)
    pose = np.eye(4)
    pose[:3, :3] = rpy_to_matrix(values[3:])
    pose[:3, 3] = values[:3]
    return pose
