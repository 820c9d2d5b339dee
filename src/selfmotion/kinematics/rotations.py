"""Roll, pitch, yaw: the one conversion between three angles and a rotation matrix, used everywhere a
target or an orientation is given as angles (``selfmotion trace --target``, atlas orientations and tables).

``(roll, pitch, yaw)`` in rad are rotations about the fixed x, y and z axes, in that order (URDF's ``rpy``):
``R = Rz(yaw) Ry(pitch) Rx(roll)`` (SciPy's extrinsic ``"xyz"`` Euler angles). A pose is ``[[R, p], [0, 1]]``
with the position ``p`` in m.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ..errors import InvalidInputError
from ..typing import Array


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


#: How far from orthonormal (max entry of ``R^T R - I``) a given rotation may be.
ROTATION_TOLERANCE = 1e-6
_EYE3 = np.eye(3)


def _determinant3(a: Array) -> float:
    """det of a 3x3 matrix by cofactors (cheaper than a LAPACK call for one small matrix)."""
    (a00, a01, a02), (a10, a11, a12), (a20, a21, a22) = a.tolist()
    return float(a00 * (a11 * a22 - a12 * a21) - a01 * (a10 * a22 - a12 * a20) + a02 * (a10 * a21 - a11 * a20))


def check_rotation(rotation: Array) -> Array:
    """``rotation`` (3, 3) if it is orthonormal (to :data:`ROTATION_TOLERANCE`) with det +1, else
    :class:`~selfmotion.errors.InvalidInputError`; without allclose/det: this runs every Newton step."""
    if not (np.abs(rotation.T @ rotation - _EYE3).max() <= ROTATION_TOLERANCE and _determinant3(rotation) > 0):
        raise InvalidInputError("the target's rotation block is not a rotation matrix (orthonormal, det +1)")
    return rotation


def pose_parts(pose: ArrayLike) -> tuple[Array, Array]:
    """``(R, p)`` of a finite 4x4 homogeneous pose, the rotation checked by :func:`check_rotation`."""
    matrix = np.asarray(pose, dtype=float)
    if matrix.shape != (4, 4) or not np.all(np.isfinite(matrix)):
        raise InvalidInputError(
            f"a pose target is a finite 4x4 homogeneous matrix (or pinocchio.SE3), got shape {matrix.shape}")
    return check_rotation(matrix[:3, :3]), matrix[:3, 3]
