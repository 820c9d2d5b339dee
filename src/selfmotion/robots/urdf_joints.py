"""The map between an arm's ``n`` joint coordinates and Pinocchio's configuration (nq,) and velocity (nv,).

A continuous (unbounded revolute) joint is one angle ``q_i`` here and two entries ``(cos q_i, sin q_i)`` in
Pinocchio's configuration; every other joint is one entry in both. ``v`` always has one entry per joint.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..typing import Array
from .urdf_model import CONTINUOUS_JOINTS
from .urdf_reduce import PRISMATIC_JOINTS

Index = NDArray[np.intp]


@dataclass(frozen=True, eq=False)
class JointMap:
    """Index maps of a Pinocchio model's joints (see the module doc).

    Attributes:
        plain_q, plain_v: configuration and velocity indices of the one-entry joints.
        round_q, round_v: first configuration index (cos; sin follows) and velocity index of the continuous ones.
        identity: ``q`` is Pinocchio's configuration as it is (no continuous joint, nq = nv, same order).
        revolute: (n,) whether each joint is an angle (rad; else a length, m); read-only.
        continuous: (n,) whether each joint is continuous.
        nq: size of Pinocchio's configuration.
    """

    plain_q: Index
    plain_v: Index
    round_q: Index
    round_v: Index
    identity: bool
    revolute: NDArray[np.bool_]
    continuous: NDArray[np.bool_]
    nq: int

    @classmethod
    def of(cls, model: Any) -> "JointMap":
        """The maps of ``model``'s joints 1..njoints-1 (joint 0 is the universe)."""
        plain_q, plain_v, round_q, round_v, revolute = [], [], [], [], []
        for joint in range(1, model.njoints):
            jm = model.joints[joint]
            kind = jm.shortname()
            if kind in CONTINUOUS_JOINTS:
                round_q.append(jm.idx_q)
                round_v.append(jm.idx_v)
            else:
                plain_q.append(jm.idx_q)
                plain_v.append(jm.idx_v)
            revolute.append(kind not in PRISMATIC_JOINTS)
        pq, pv = np.array(plain_q, dtype=int), np.array(plain_v, dtype=int)
        rq, rv = np.array(round_q, dtype=int), np.array(round_v, dtype=int)
        angles = np.array(revolute, dtype=bool)
        angles.setflags(write=False)
        continuous = np.zeros(model.nv, dtype=bool)
        continuous[rv] = True
        identity = not round_q and model.nq == model.nv and np.array_equal(pq, pv)
        return cls(pq, pv, rq, rv, bool(identity), angles, continuous, int(model.nq))

    def configurations(self, q: Array) -> Array:
        """Pinocchio configurations (..., nq) of validated joint coordinates ``q`` (..., n): one or a batch."""
        if self.identity:
            return np.ascontiguousarray(q)
        configurations = np.empty(q.shape[:-1] + (self.nq,))
        configurations[..., self.plain_q] = q[..., self.plain_v]
        angles = q[..., self.round_v]
        configurations[..., self.round_q] = np.cos(angles)
        configurations[..., self.round_q + 1] = np.sin(angles)
        return configurations

    def angles(self, configuration: Array) -> Array:
        """Joint coordinates ``q`` (n,) of a validated Pinocchio configuration (nq,)."""
        if self.identity:
            return configuration.copy()
        q = np.empty(len(self.continuous))
        q[self.plain_v] = configuration[self.plain_q]
        q[self.round_v] = np.arctan2(configuration[self.round_q + 1], configuration[self.round_q])
        return q
