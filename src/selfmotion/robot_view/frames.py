"""World placements of an arm's bodies along a motion: what the robot view draws.

For a sequence of configurations ``Q`` (T, n) the arm's *bodies* are

* body 0, the base (fixed: the identity placement), and
* body ``i`` (1..n), the frame of joint ``i``: everything that joint ``i``
  moves and joint ``i + 1`` does not is rigidly attached to it.

Each placement is a 4x4 homogeneous matrix ``oMi`` (rotation and origin in
world axes, m). The tip pose ``oMtip`` is that of the arm's task point.

* Planar arms (closed form): joint ``i`` sits at the distal end of link
  ``i - 1`` and its frame is rotated by the absolute angle
  ``theta_i = q_1 + ... + q_i`` about z; the tip is the end of the last link,
  rotated by ``theta_n``. Everything lies in the plane z = 0.
* URDF arms: Pinocchio's forward kinematics over the arm's own (reduced)
  model, ``data.oMi`` for the joints and ``updateFramePlacement`` for the tip
  frame, i.e. exactly what :meth:`~selfmotion.robots.urdf.UrdfArm.task` computes.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, TypeGuard

import numpy as np
from numpy.typing import ArrayLike

from ..errors import InvalidInputError
from ..robots.base import Arm, Array
from ..robots.planar import PlanarArm
from ..validation import as_vector

if TYPE_CHECKING:
    from ..robots.urdf import UrdfArm


@dataclass(frozen=True, eq=False)
class MotionFrames:
    """Placements of the arm's bodies and tip at every configuration of a motion.

    Attributes:
        body_names: ``"base"`` then the arm's joint names (n + 1,).
        body_poses: world placement of each body, (T, n + 1, 4, 4); body 0 is the base.
        tip_poses: world placement of the tip (task) frame, (T, 4, 4).
        planar: True for a planar arm (everything in the plane z = 0).
    """

    body_names: tuple[str, ...]
    body_poses: Array
    tip_poses: Array
    planar: bool

    @property
    def count(self) -> int:
        """Number of configurations T."""
        return int(self.tip_poses.shape[0])

    @property
    def tip_positions(self) -> Array:
        """Origin of the tip frame at every configuration, m, (T, 3)."""
        return self.tip_poses[:, :3, 3]

    @property
    def joint_positions(self) -> Array:
        """Origins of the joint frames (bodies 1..n), then the tip, m, (T, n + 1, 3): the arm's skeleton."""
        return np.concatenate([self.body_poses[:, 1:, :3, 3], self.tip_positions[:, None, :]], axis=1)


def is_urdf_arm(arm: Arm) -> TypeGuard[UrdfArm]:
    """Whether ``arm`` wraps a Pinocchio model (a :class:`~selfmotion.robots.urdf.UrdfArm`)."""
    return all(hasattr(arm, name) for name in ("model", "to_pinocchio", "tip_frame_id"))


def configurations(arm: Arm, Q: ArrayLike) -> Array:
    """``Q`` as a validated float array (T, n), T >= 1."""
    n = int(arm.n)
    array = as_vector(Q, n, "Q (configurations, one row per frame)", batch=True)
    array = np.atleast_2d(array)
    if array.shape[0] < 1:
        raise InvalidInputError("Q needs at least one configuration (one row per frame)")
    return array


def _rotation_z(angles: Array) -> Array:
    """Rotations about z by ``angles`` (...,), (..., 3, 3)."""
    cos, sin = np.cos(angles), np.sin(angles)
    zero, one = np.zeros_like(angles), np.ones_like(angles)
    return np.stack([
        np.stack([cos, -sin, zero], axis=-1),
        np.stack([sin, cos, zero], axis=-1),
        np.stack([zero, zero, one], axis=-1),
    ], axis=-2)


def planar_frames(arm: PlanarArm, Q: ArrayLike) -> MotionFrames:
    """Body and tip placements of a planar arm, closed form (module docstring)."""
    Q = configurations(arm, Q)
    T, n = Q.shape
    theta = np.cumsum(Q, axis=1)  # absolute link angles (T, n)
    ends = np.cumsum(np.stack([np.cos(theta), np.sin(theta)], axis=-1) * arm.lengths[:, None], axis=1)
    origins = np.concatenate([np.zeros((T, 1, 2)), ends], axis=1)  # base, joints 2..n, tip: (T, n + 1, 2)
    bodies = np.tile(np.eye(4), (T, n + 1, 1, 1))
    bodies[:, 1:, :3, :3] = _rotation_z(theta)
    bodies[:, 1:, :2, 3] = origins[:, :n]
    tip = np.tile(np.eye(4), (T, 1, 1))
    tip[:, :3, :3] = _rotation_z(theta[:, -1])
    tip[:, :2, 3] = origins[:, n]
    return MotionFrames(("base", *arm.joint_names), bodies, tip, planar=True)


def urdf_frames(arm: UrdfArm, Q: ArrayLike) -> MotionFrames:
    """Body and tip placements of a URDF arm by Pinocchio's forward kinematics on ``arm.model``."""
    import pinocchio as pin

    Q = configurations(arm, Q)
    model = arm.model
    data = model.createData()  # our own workspace: the arm's is left untouched
    T, n = Q.shape
    bodies = np.empty((T, model.njoints, 4, 4))
    tip = np.empty((T, 4, 4))
    for k, q in enumerate(Q):
        pin.forwardKinematics(model, data, arm.to_pinocchio(q))
        for joint in range(model.njoints):
            bodies[k, joint] = data.oMi[joint].homogeneous
        tip[k] = pin.updateFramePlacement(model, data, arm.tip_frame_id).homogeneous
    return MotionFrames(("base", *arm.joint_names), bodies, tip, planar=False)


def motion_frames(arm: Arm, Q: ArrayLike) -> MotionFrames:
    """Placements of the bodies and tip of ``arm`` at each row of ``Q`` (T, n).

    Raises:
        InvalidInputError: ``Q`` is not (T, n) finite, or ``arm`` is neither a
            planar arm nor a URDF arm (the robot view draws only these).
    """
    if isinstance(arm, PlanarArm):
        return planar_frames(arm, Q)
    if is_urdf_arm(arm):
        return urdf_frames(arm, Q)
    raise InvalidInputError(
        f"the robot view draws planar arms (PlanarArm) and URDF arms (UrdfArm), got {type(arm).__name__}"
    )


def task_point(arm: Arm, frames: MotionFrames) -> Array:
    """The task value the drawn tip stands for: (T, 2) planar tip positions, (T, 3) positions or (T, 4, 4) poses."""
    if frames.planar:
        return frames.tip_positions[:, :2]
    if int(arm.m) == 3:
        return frames.tip_positions
    return frames.tip_poses
