"""URDF text of a :class:`PlanarArm`, so the same arm can be run through Pinocchio.

Joint ``i`` (``joint1`` .. ``jointN``) rotates ``link_i`` about its z axis; it
sits at the distal end of ``link_{i-1}`` (``base`` for joint 1), an offset
``l_{i-1}`` along that link's x axis. Link ``i`` carries its mass at ``com_i``
along x and its moment of inertia ``izz = inertias_i`` about the centre of
mass. A fixed joint ``tip_joint`` attaches the massless link ``tip`` at the
distal end of the last link: its origin is the planar arm's task point.

The out-of-plane moments ``ixx = iyy`` are tiny positive numbers, so every
link inertia is positive definite; they do not enter the planar dynamics
(the angular velocities are all along z, a principal axis).

Joint limits come from ``arm.limits``; missing ones get generous defaults
(position ``+-2 pi`` rad, velocity ``DEFAULT_VELOCITY`` rad/s, effort
``DEFAULT_EFFORT`` N m), because URDF revolute joints must state limits.
"""

from __future__ import annotations

import math
from typing import Literal
from xml.sax.saxutils import quoteattr

import numpy as np

from ..errors import InvalidInputError
from .planar import PlanarArm

#: Velocity limit (rad/s) written when the arm has none.
DEFAULT_VELOCITY = 100.0
#: Effort limit (N m) written when the arm has none.
DEFAULT_EFFORT = 10_000.0
#: Position limit (rad) written, as +-, when the arm has none.
DEFAULT_POSITION = 2.0 * math.pi
#: Out-of-plane moments of inertia ``ixx = iyy`` (kg m^2): positive, irrelevant to planar motion.
OUT_OF_PLANE_INERTIA = 1e-6


def _number(value: float) -> str:
    """Full double precision, so the URDF arm equals the closed form to round-off."""
    return repr(float(value))


def _limit_values(values: np.ndarray | None, index: int, default: float) -> float:
    return default if values is None or not np.isfinite(values[index]) else float(values[index])


def planar_urdf(arm: PlanarArm, joint_type: Literal["revolute", "continuous"] = "revolute") -> str:
    """URDF text of ``arm``: revolute joints about z, links along x, a ``tip`` link at the end.

    Args:
        arm: the planar arm to describe.
        joint_type: ``"revolute"`` (position limits written) or ``"continuous"``
            (no position limits; Pinocchio represents each angle by its cos/sin).

    Gravity is not part of a URDF: give ``gravity=(0, -arm.gravity_acceleration, 0)``
    to :class:`~selfmotion.robots.urdf.UrdfArm` to reproduce the planar arm's gravity.
    """
    if not isinstance(arm, PlanarArm):
        raise InvalidInputError(f"planar_urdf needs a PlanarArm, got {type(arm).__name__}")
    if joint_type not in ("revolute", "continuous"):
        raise InvalidInputError(f"joint_type must be 'revolute' or 'continuous', got {joint_type!r}")
    limits = arm.limits
    lines = ['<?xml version="1.0"?>', f"<robot name={quoteattr(arm.name)}>", '  <link name="base"/>']
    parent, offset = "base", 0.0
    for i in range(arm.n):
        link = f"link{i + 1}"
        lower = _limit_values(limits.lower, i, -DEFAULT_POSITION)
        upper = _limit_values(limits.upper, i, DEFAULT_POSITION)
        velocity = _limit_values(limits.velocity, i, DEFAULT_VELOCITY)
        effort = _limit_values(limits.effort, i, DEFAULT_EFFORT)
        position_limits = (
            f'lower="{_number(lower)}" upper="{_number(upper)}" ' if joint_type == "revolute" else ""
        )
        lines += [
            f'  <joint name="joint{i + 1}" type="{joint_type}">',
            f'    <parent link="{parent}"/>',
            f'    <child link="{link}"/>',
            f'    <origin xyz="{_number(offset)} 0 0" rpy="0 0 0"/>',
            '    <axis xyz="0 0 1"/>',
            f'    <limit {position_limits}effort="{_number(effort)}" velocity="{_number(velocity)}"/>',
            "  </joint>",
            f'  <link name="{link}">',
            "    <inertial>",
            f'      <origin xyz="{_number(arm.com[i])} 0 0" rpy="0 0 0"/>',
            f'      <mass value="{_number(arm.masses[i])}"/>',
            f'      <inertia ixx="{_number(OUT_OF_PLANE_INERTIA)}" ixy="0" ixz="0" '
            f'iyy="{_number(OUT_OF_PLANE_INERTIA)}" iyz="0" izz="{_number(arm.inertias[i])}"/>',
            "    </inertial>",
            "  </link>",
        ]
        parent, offset = link, float(arm.lengths[i])
    lines += [
        '  <joint name="tip_joint" type="fixed">',
        f'    <parent link="{parent}"/>',
        '    <child link="tip"/>',
        f'    <origin xyz="{_number(offset)} 0 0" rpy="0 0 0"/>',
        "  </joint>",
        '  <link name="tip"/>',
        "</robot>",
        "",
    ]
    return "\n".join(lines)
