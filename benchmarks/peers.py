"""The peers selfmotion is measured against: bare Pinocchio and the Robotics Toolbox for Python.

Each peer computes the same quantities as :func:`selfmotion.kinetics` from its
own model calls and then the shared formulas of :func:`finish`.
"""

from __future__ import annotations

from typing import Any, Callable

import numpy as np


# -- shared formulas (what every implementation does after its model calls) ---------------


def finish(J: np.ndarray, u: np.ndarray, bias: np.ndarray, H: np.ndarray, c: np.ndarray) -> dict[str, Any]:
    """kappa = -J+ Jdot u (12/13), t = H kappa + c (15-17), k = u^T H t / |H u|^2 (24)."""
    gram = J @ J.T
    if gram.shape == (2, 2):  # closed-form 2 x 2 solve: np.linalg.solve costs more than the whole model here
        (a, b), (_, d) = gram.tolist()
        x, y = bias.tolist()
        det = a * d - b * b
        solved = np.array([(d * x - b * y) / det, (a * y - b * x) / det])
    else:
        solved = np.linalg.solve(gram, bias)
    kappa = -(J.T @ solved)
    t = H @ kappa + c
    Hu = H @ u
    return {"kappa": kappa, "t": t, "k": float(Hu.dot(t) / Hu.dot(Hu))}


def planar_null_vector(J: np.ndarray) -> np.ndarray:
    """u for a 2 x 3 J: the cross product of its rows (the generalized cross product), normalized."""
    (a0, a1, a2), (b0, b1, b2) = J.tolist()
    w = np.array([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])
    return w / np.sqrt(w.dot(w))


def pose_null_vector(J: np.ndarray) -> np.ndarray:
    """u for a 6 x 7 J: x = -J[:, :6]^-1 J[:, 6], u = (x, 1) oriented like the generalized cross product."""
    head = J[:, :6]
    x = np.linalg.solve(head, -J[:, 6])
    v = np.append(x, 1.0)
    # w_7 = (-1)^(7+1) det(J without column 7) = det(head): u_7 has the sign of det(head).
    return v * (np.sign(np.linalg.det(head)) / np.sqrt(v.dot(v)))


def symmetric_crba(model: Any, data: Any) -> Callable[[np.ndarray], np.ndarray]:
    """CRBA, symmetrized only if this Pinocchio fills just the upper triangle (checked once)."""
    import pinocchio as pin

    probe = pin.crba(model, data, pin.neutral(model) + 0.3)
    if np.array_equal(probe, probe.T):
        return lambda q: pin.crba(model, data, q)
    lower = np.tril_indices(model.nv, -1)

    def full(q: np.ndarray) -> np.ndarray:
        H = pin.crba(model, data, q)
        H[lower] = H.T[lower]
        return H

    return full


# -- planar arm -------------------------------------------------------------------------


def planar_pinocchio(arm: Any) -> Callable[[np.ndarray], dict[str, Any]]:
    """Bare Pinocchio on the URDF of the planar arm (``planar_urdf``), one configuration."""
    import pinocchio as pin

    from selfmotion.robots.planar_urdf import planar_urdf

    model = pin.buildModelFromXML(planar_urdf(arm))
    model.gravity = pin.Motion.Zero()  # the paper's horizontal plane
    data = model.createData()
    tip = model.getFrameId("tip")
    world = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    zero = np.zeros(model.nv)
    inertia = symmetric_crba(model, data)

    def compute(q: np.ndarray) -> dict[str, Any]:
        J = pin.computeFrameJacobian(model, data, q, tip, world)[:2]
        u = planar_null_vector(J)
        pin.forwardKinematics(model, data, q, u, zero)
        bias = pin.getFrameClassicalAcceleration(model, data, tip, world).linear[:2]
        H = inertia(q)
        c = pin.nonLinearEffects(model, data, q, u)
        return finish(J, u, bias, H, c)

    return compute


def planar_rtb_robots(arm: Any) -> tuple[Any, Any]:
    """The planar arm as an rtb DHRobot (standard DH, frame at the distal joint) and as an ETS Robot."""
    import roboticstoolbox as rtb
    from roboticstoolbox import ET, Link

    dh_links, ets_links, parent = [], [], None
    for i in range(arm.n):
        length, mass, com, inertia = (float(arm.lengths[i]), float(arm.masses[i]), float(arm.com[i]),
                                      float(arm.inertias[i]))
        friction = dict(Jm=0.0, B=0.0, Tc=[0.0, 0.0], G=1.0)  # no motor inertia, no friction: rigid-body dynamics only
        dh_links.append(rtb.RevoluteDH(a=length, m=mass, r=[com - length, 0.0, 0.0], I=[0.0, 0.0, inertia], **friction))
        ets = ET.Rz() if i == 0 else ET.tx(float(arm.lengths[i - 1])) * ET.Rz()
        parent = Link(ets, name=f"link{i + 1}", parent=parent, m=mass, r=[com, 0.0, 0.0], I=[0.0, 0.0, inertia],
                      **friction)
        ets_links.append(parent)
    ets_links.append(Link(ET.tx(float(arm.lengths[-1])), name="tip", parent=parent))
    gravity = [0.0, 0.0, 0.0]
    return (rtb.DHRobot(dh_links, name=f"{arm.name}-dh", gravity=gravity),
            rtb.Robot(ets_links, name=f"{arm.name}-ets", gravity=gravity))


def rtb_named(robot: Any, rows: slice, null_vector: Callable[[np.ndarray], np.ndarray]) -> Callable[[np.ndarray], dict]:
    """The rtb methods as named: jacob0, jacob0_dot, inertia, coriolis (the matrix C, then c = C u)."""

    def compute(q: np.ndarray) -> dict[str, Any]:
        J = robot.jacob0(q)[rows]
        u = null_vector(J)
        bias = (robot.jacob0_dot(q, u) @ u)[rows]
        return finish(J, u, bias, robot.inertia(q), robot.coriolis(q, u) @ u)

    return compute


def rtb_fastest(kinematic: Any, dynamic: Any, rows: slice, null_vector: Callable[[np.ndarray], np.ndarray]) -> Callable:
    """rtb's fastest path: the C-accelerated ETS jacob0/jacob0_dot, DHRobot inertia and rne (C) for c = rne(q, u, 0)."""
    zero = np.zeros(dynamic.n)
    no_gravity = [0.0, 0.0, 0.0]

    def compute(q: np.ndarray) -> dict[str, Any]:
        J = kinematic.jacob0(q)[rows]
        u = null_vector(J)
        bias = (kinematic.jacob0_dot(q, u) @ u)[rows]
        return finish(J, u, bias, dynamic.inertia(q), dynamic.rne(q, u, zero, gravity=no_gravity))

    return compute


# -- Panda ----------------------------------------------------------------------------------


def panda_pinocchio(arm: Any) -> Callable[[np.ndarray], dict[str, Any]]:
    """The Pinocchio calls selfmotion.kinetics needs for the Panda, with no wrapper around them."""
    import pinocchio as pin

    model = arm.model
    data = model.createData()
    inertial = pin.Model(model)
    inertial.gravity = pin.Motion.Zero()  # c(q, u) without gravity
    inertial_data = inertial.createData()
    tip = arm.tip_frame_id
    world = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    zero = np.zeros(model.nv)
    inertia = symmetric_crba(model, data)

    def compute(q: np.ndarray) -> dict[str, Any]:
        J = pin.computeFrameJacobian(model, data, q, tip, world)
        u = pose_null_vector(J)
        pin.forwardKinematics(model, data, q, u, zero)
        bias = pin.getFrameClassicalAcceleration(model, data, tip, world).vector
        H = inertia(q)
        c = pin.nonLinearEffects(inertial, inertial_data, q, u)
        g = pin.computeGeneralizedGravity(model, data, q)
        out = finish(J, u, bias, H, c)
        Hu = H @ u
        out["k_g"] = float(Hu @ g) / float(Hu @ Hu)
        return out

    return compute
