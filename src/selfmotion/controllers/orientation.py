"""Orientation errors of the published controllers, all as *target minus current* in world axes (rad-like, (3,)).

With ``R`` the current and ``R_d`` the desired tip rotation (world from tip), ``R_e = R_d R^T`` the
rotation still to go, ``theta`` in [0, pi] its angle and ``a`` its unit axis (world axes):

* :func:`log_error`, ``theta a`` (``log3(R_d R^T)``): the textbook axis-angle error (Khatib's OSC here,
  ``cartesian-impedance`` with ``orientation_error="log"``);
* :func:`quaternion_error`, ``sin(theta / 2) a``: the vector part of the error quaternion after the
  hemisphere alignment, Franka's ``error.tail(3) = -R vec(orientation^-1 orientation_d)`` (franka_ros,
  franka_ros2, libfranka) with Franka's sign turned around (Franka's error is current minus desired);
* :func:`cross_product_error`, ``1/2 sum_i r_i x r_d,i`` over the columns of ``R`` and ``R_d``, which is
  ``sin(theta) a``: robosuite 1.5's ``orientation_error(desired, current)``.

All three agree to first order (``theta a``); at 0.5 rad the quaternion error is 2 % short of ``theta``
halved, i.e. Franka's rotational spring is half as stiff as the same ``K`` on ``log3``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pinocchio as pin

from .base import Array


def target_rotation(target: Any) -> Array:
    """The rotation block (3, 3) of a pose target, a 4x4 homogeneous matrix or a ``pinocchio.SE3``."""
    if isinstance(target, pin.SE3):
        return np.asarray(target.rotation)
    return np.asarray(target, dtype=float)[:3, :3]


def target_position(target: Any) -> Array:
    """The position (3,) of a pose target, a 4x4 homogeneous matrix or a ``pinocchio.SE3``."""
    if isinstance(target, pin.SE3):
        return np.asarray(target.translation)
    return np.asarray(target, dtype=float)[:3, 3]


def log_error(target_rotation: Array, rotation: Array) -> Array:
    """``log3(R_d R^T) = theta a`` (3,), rad."""
    result: Array = pin.log3(target_rotation @ rotation.T)
    return result


def quaternion_of(rotation: Array) -> Array:
    """The unit quaternion ``(x, y, z, w)`` of a rotation matrix, ``w >= 0`` (Shepperd's method, as Eigen's)."""
    quaternion: Array = pin.Quaternion(rotation).coeffs()  # (x, y, z, w)
    return -quaternion if quaternion[3] < 0.0 else np.array(quaternion)


def quaternion_error(target_rotation: Array, rotation: Array) -> Array:
    """``sin(theta / 2) a`` (3,): the vector part of the quaternion of ``R_d R^T`` on the ``w >= 0`` hemisphere.

    Franka's code aligns ``orientation`` with ``orientation_d`` (``q . q_d >= 0``) and takes
    ``-R vec(q^-1 q_d)``; ``q^-1 q_d`` is the rotation ``R^T R_d`` in tip axes, so ``R`` times its vector
    part is the vector part of ``R_d R^T`` in world axes, and the alignment is ``w >= 0``.
    """
    return quaternion_of(target_rotation @ rotation.T)[:3]


def cross_product_error(target_rotation: Array, rotation: Array) -> Array:
    """``1/2 (r_1 x r_d1 + r_2 x r_d2 + r_3 x r_d3) = sin(theta) a`` (3,): robosuite's ``orientation_error``."""
    r, d = rotation, target_rotation  # column i of each: r_i, d_i; written out (np.cross costs more than this)
    x = (r[1] * d[2] - r[2] * d[1]).sum()
    y = (r[2] * d[0] - r[0] * d[2]).sum()
    z = (r[0] * d[1] - r[1] * d[0]).sum()
    return 0.5 * np.array([x, y, z])


def slerp(start: Array, end: Array, fraction: float) -> Array:
    """The rotation a ``fraction`` of the way from ``start`` to ``end`` along the shorter arc (Eigen's ``slerp``).

    Eigen interpolates linearly where ``|q_0 . q_1| >= 1 - 1e-12`` (``dummy_precision``); so does this.
    """
    q0, q1 = quaternion_of(start), quaternion_of(end)
    dot = float(q0 @ q1)
    magnitude = abs(dot)
    if magnitude >= 1.0 - 1e-12:
        scale0, scale1 = 1.0 - fraction, fraction
    else:
        theta = np.arccos(magnitude)
        sine = np.sin(theta)
        scale0, scale1 = np.sin((1.0 - fraction) * theta) / sine, np.sin(fraction * theta) / sine
    if dot < 0.0:
        scale1 = -scale1
    blended = scale0 * q0 + scale1 * q1
    blended /= np.linalg.norm(blended)
    x, y, z, w = blended
    return np.asarray(pin.Quaternion(w, x, y, z).toRotationMatrix())
