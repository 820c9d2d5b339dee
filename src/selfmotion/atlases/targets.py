"""Tip targets for an atlas: grids over the reachable workspace, positions, poses."""


from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from ..errors import InvalidInputError
from ..robots.base import Arm
from ..robots.planar import PlanarArm
from ..kinematics.rotations import matrix_to_rpy, rpy_to_matrix
from ..typing import Array


def task_kind(arm: Arm) -> str:
    """"planar" (2D tip position), "position" (3D) or "pose" (6D) from the arm's task dimension."""
    kinds = {2: "planar", 3: "position", 6: "pose"}
    if arm.m not in kinds:
        raise InvalidInputError(f"{arm.name} has a task of dimension {arm.m}; the atlas handles m = 2, 3 or 6")
    return kinds[arm.m]


def as_targets(arm: Arm, targets: ArrayLike) -> Array:
    """Validated targets: (T, 2) or (T, 3) positions in m, or (T, 4, 4) homogeneous poses."""
    kind = task_kind(arm)
    try:
        array = np.array(targets, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"targets must be numeric arrays, got {type(targets).__name__}") from exc
    if kind == "pose":
        if array.ndim == 2 and array.shape == (4, 4):
            array = array[None]
        if array.ndim != 3 or array.shape[1:] != (4, 4):
            raise InvalidInputError(
                f"{arm.name} holds the 6D pose of its tip: give targets as 4x4 homogeneous matrices, shape (T, 4, 4), "
                f"got shape {array.shape} (use poses_at(positions, rotation) for positions with a fixed orientation)"
            )
        rotations = array[:, :3, :3]
        orthonormal = np.allclose(np.einsum("tji,tjk->tik", rotations, rotations), np.eye(3), atol=1e-6)
        if not orthonormal or np.any(np.linalg.det(rotations) < 0) or not np.allclose(array[:, 3], [0, 0, 0, 1]):
            raise InvalidInputError("every pose target needs a rotation block (orthonormal, det +1) and last row 0 0 0 1")
    else:
        if array.ndim == 1 and array.size == arm.m:
            array = array[None]
        if array.ndim != 2 or array.shape[1] != arm.m:
            raise InvalidInputError(
                f"targets of {arm.name} are tip positions: shape (T, {arm.m}) in m, got shape {array.shape}"
            )
    if array.shape[0] == 0:
        raise InvalidInputError("the atlas needs at least one target")
    if not np.all(np.isfinite(array)):
        raise InvalidInputError("targets contain NaN or infinite values")
    return array


def target_coordinates(targets: Array, kind: str) -> Array:
    """Table coordinates of each target: positions as they are; poses as x, y, z, roll, pitch, yaw (xyz Euler)."""
    if kind != "pose":
        return targets
    angles = matrix_to_rpy(targets[:, :3, :3])
    return np.hstack([targets[:, :3, 3], angles])


def grid(arm: Arm, resolution: int, *, margin: float = 0.1) -> Array:
    """Tip targets (T, 2), m, on a square lattice over the disc that a planar arm can reach.

    The lattice has ``resolution`` points per side over ``[-R', R']^2`` with
    ``R' = (1 + margin) * reach``; points farther than ``R'`` from the base are
    dropped. Targets outside the reachable annulus (``r_min <= |x| <= reach``,
    ``r_min = max(0, 2 max(l) - sum(l))``) are kept: the atlas records them as
    unreachable.
    """
    if not isinstance(arm, PlanarArm):
        raise InvalidInputError(
            f"grid() makes targets for planar arms; for {getattr(arm, 'name', arm)!r} use position_grid() "
            "and poses_at() (a grid of positions with a fixed orientation)"
        )
    if not (isinstance(resolution, (int, np.integer)) and resolution >= 2):
        raise InvalidInputError(f"resolution must be an integer >= 2 (points per side), got {resolution!r}")
    if not (math.isfinite(margin) and margin >= 0):
        raise InvalidInputError(f"margin must be a finite non-negative number, got {margin!r}")
    extent = (1.0 + margin) * arm.reach
    axis = np.linspace(-extent, extent, int(resolution))
    x, y = np.meshgrid(axis, axis, indexing="xy")
    points = np.column_stack([x.ravel(), y.ravel()])
    keep = np.hypot(points[:, 0], points[:, 1]) <= extent * (1.0 + 1e-12)
    return points[keep]


def reachable_radii(arm: PlanarArm) -> tuple[float, float]:
    """Inner and outer radius (m) of the annulus a planar arm's tip reaches."""
    lengths = np.asarray(arm.lengths, dtype=float)
    return max(0.0, 2.0 * float(lengths.max()) - float(lengths.sum())), float(lengths.sum())


def position_grid(x: ArrayLike, y: ArrayLike, z: ArrayLike) -> Array:
    """Every combination of the coordinates ``x``, ``y``, ``z`` (1-D arrays or scalars, m): shape (T, 3), x fastest."""
    axes = [np.atleast_1d(np.asarray(values, dtype=float)) for values in (x, y, z)]
    for name, values in zip("xyz", axes):
        if values.ndim != 1 or values.size == 0 or not np.all(np.isfinite(values)):
            raise InvalidInputError(f"{name} must be a finite number or a non-empty 1-D list of numbers (m)")
    zz, yy, xx = np.meshgrid(axes[2], axes[1], axes[0], indexing="ij")
    return np.column_stack([xx.ravel(), yy.ravel(), zz.ravel()])


def poses_at(positions: ArrayLike, rotation: ArrayLike) -> Array:
    """Pose targets (T, 4, 4): every position (T, 3), m, with one orientation.

    ``rotation`` is a 3x3 rotation matrix, a 4x4 pose (its rotation block is
    used) or three angles roll, pitch, yaw (rad, xyz Euler, as ``selfmotion trace --target``).
    """
    positions = np.atleast_2d(np.asarray(positions, dtype=float))
    if positions.ndim != 2 or positions.shape[1] != 3:
        raise InvalidInputError(f"positions must have shape (T, 3) in m, got {positions.shape}")
    matrix = np.asarray(rotation, dtype=float)
    if matrix.shape == (3,):
        matrix = rpy_to_matrix(matrix)
    elif matrix.shape == (4, 4):
        matrix = matrix[:3, :3]
    if matrix.shape != (3, 3):
        raise InvalidInputError(f"rotation must be 3 angles, a 3x3 matrix or a 4x4 pose, got shape {matrix.shape}")
    poses = np.broadcast_to(np.eye(4), (positions.shape[0], 4, 4)).copy()
    poses[:, :3, :3] = matrix
    poses[:, :3, 3] = positions
    return poses

