"""Any serial arm described by a URDF, through Pinocchio.

The model is the chain of joints from the base to a tip frame; every other
joint (grippers, a second arm, a head, a torso you name in ``locked_joints``)
is *locked* with ``pinocchio.buildReducedModel``, which fixes it at a
configuration and merges the bodies it carries into their parent body, so
their mass still loads the arm.

Conventions (those of :mod:`selfmotion.robots.base`):

* Task ``"pose"`` (m = 6): ``x`` is the tip frame's placement; ``J`` is the
  frame Jacobian in ``LOCAL_WORLD_ALIGNED``, rows ``[v; w]`` = velocity of
  the tip-frame origin and angular velocity, both in world axes. Task
  ``"position"`` (m = 3): the first three rows.
* ``bias_acceleration(q, qd) = Jdot qd`` is the *classical* acceleration of
  the tip frame at ``qdd = 0``, so ``xdd = J qdd + Jdot qd`` (5).
* ``task_error`` is ``[p* - p; log3(R* R^T)]`` (world axes, like ``J``), so
  the Newton step ``dq = J+ e`` converges to the target.
* ``tau = H qdd + c + g`` (7): ``H`` from CRBA (full symmetric), ``c`` the
  nonlinear effects without gravity, ``g`` the generalized gravity.
* Continuous (unbounded revolute) joints, which Pinocchio stores as
  ``(cos q, sin q)``, are plain angles here: ``q`` always has ``n`` entries.

Units: rad and m, rad/s, N m and N, kg m^2.
"""

from __future__ import annotations

import copy
import math
import os
import warnings
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any, Literal, Mapping, Sequence, TypeGuard

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from ..errors import InvalidInputError, UrdfError, UrdfWarning
from ..kinematics.rotations import check_rotation, pose_parts
from ..validation import as_gravity_vector, as_vector
from .base import Array, JointLimits
from .urdf_joints import JointMap
from .urdf_model import (build_model, default_tip, find_frame, gravity_after_all_terms, parse_xml, read_source,
                         symmetric_after_all_terms)
from .urdf_reduce import (MIN_TOTAL_MASS, PLACEHOLDER_LIMIT,  # noqa: F401 (re-exported)
                          PRISMATIC_JOINTS, check_model_quality, model_limits, reduced_model)

TaskKind = Literal["pose", "position"]

_WORLD = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
_FLOAT = np.dtype(np.float64)
_isfinite = math.isfinite


class UrdfArm:
    """A serial arm from a URDF, its dynamics computed by Pinocchio.

    Args:
        urdf: path to a ``.urdf`` file, or the URDF XML text itself.
        tip: name of the tip frame (a link, or any frame of the model). Default:
            follow the kinematic tree from the base while it does not branch,
            and take the deepest link rigidly attached to the last joint before
            the first branching (Franka Panda: ``panda_hand_tcp``, the tool
            centre point, with the fingers locked).
        task: ``"pose"`` (6D, default) or ``"position"`` (3D) of the tip frame.
        locked_joints: joint name -> value (rad or m; continuous joints: an
            angle) at which to lock joints *on* the chain (a torso, say); they
            are removed from the arm. Joints off the chain are always locked, at
            these values if given, else at 0 clipped into their limits.
        gravity: gravitational acceleration in world axes, m/s^2 (3,); default
            Pinocchio's ``(0, 0, -9.81)``.
        name: short name for reports; default the URDF's robot name.

    Raises:
        UrdfError: unreadable file, malformed XML, a model Pinocchio rejects, no
            movable joint on the chain, an unsupported joint type on it, a
            ``<mimic>`` joint (or the joint it mimics) among the arm's moving joints,
            or zero total moving mass. Locked mimic joints keep their coupling.
        UnknownFrameError: ``tip`` is not a frame of the model.

    Warns:
        UrdfWarning: a link inertia that is not positive definite (a zero
            tensor with positive mass is a point mass, and fine), a joint-space
            inertia that is singular at the neutral configuration, joints of
            the arm without effort (torque) limits, a default tip chosen among
            several links on the last joint (named), or messages of the URDF parser.
    """

    #: The description format, as messages name it (:class:`~selfmotion.robots.mjcf.MjcfArm`: ``"MJCF"``).
    _FORMAT = "URDF"

    def __init__(
        self,
        urdf: str | os.PathLike[str],
        tip: str | None = None,
        task: TaskKind = "pose",
        locked_joints: Mapping[str, float | Sequence[float]] | None = None,
        gravity: ArrayLike | None = None,
        name: str | None = None,
    ) -> None:
        text, origin = read_source(urdf)
        self._build(text, origin, tip, task, locked_joints, gravity, name)

    @classmethod
    def from_xml(cls, text: str, **options: Any) -> "UrdfArm":
        """An arm from URDF XML text (same keywords as the constructor)."""
        if not isinstance(text, str):
            raise UrdfError(f"URDF text must be a str, got {type(text).__name__}")
        arm = cls.__new__(cls)
        arm._build(text, "the URDF text", **options)
        return arm

    # -- construction ----------------------------------------------------------
    def _build(
        self,
        text: str,
        origin: str,
        tip: str | None = None,
        task: TaskKind = "pose",
        locked_joints: Mapping[str, float | Sequence[float]] | None = None,
        gravity: ArrayLike | None = None,
        name: str | None = None,
    ) -> None:
        if task not in ("pose", "position"):
            raise InvalidInputError(f"task must be 'pose' (6D) or 'position' (3D), got {task!r}")
        if tip is not None and not isinstance(tip, str):
            raise InvalidInputError(f"tip must be a frame name (str), got {type(tip).__name__}")
        root, full = self._read_model(text, origin)
        if full.nv == 0:
            raise UrdfError(f"{origin} has no movable joints: nothing to analyse")

        fmt = self._FORMAT
        tip_index = default_tip(full, fmt) if tip is None else find_frame(full, tip, fmt)  # warns: stacklevel here
        model, tip_frame, locked = reduced_model(full, root, origin, tip_index, locked_joints, fmt)

        if gravity is None:
            gravity_vector = np.array(model.gravity.linear, dtype=float)
        else:
            gravity_vector = as_vector(gravity, 3, "gravity")
        self._gravity_fraction = self._felt_gravity_fraction(model)
        model.gravity = pin.Motion(self._gravity_fraction * gravity_vector, np.zeros(3))

        self._text = text
        self._origin = origin
        self._options = {"tip": tip_frame.name, "task": task, "locked_joints": dict(locked_joints or {}), "name": name}
        self._task_kind: TaskKind = task
        self._pose = task == "pose"
        self._model = model
        self._tip_name = tip_frame.name
        self._tip_id = int(model.getFrameId(tip_frame.name, tip_frame.type))
        self._gravity_vector = gravity_vector
        self._name = name or root.get("name") or (Path(origin).stem if origin != "the URDF text" else "urdf")
        self._locked_names = tuple(full.names[j] for j in locked)
        self._set_joint_maps()
        self._limits = model_limits(model, self._joints.plain_q, self._joints.plain_v)
        self._make_workspaces()
        check_model_quality(self._name, model, root, self._neutral_inertia, fmt)

    def _read_model(self, text: str, origin: str) -> tuple[ET.Element, pin.Model]:
        """The parsed XML and the full Pinocchio model of the description (a URDF here)."""
        return parse_xml(text, origin), build_model(text, origin)

    def _felt_gravity_fraction(self, model: pin.Model) -> float:
        """The fraction of gravity the arm's bodies feel, given its reduced ``model``: 1 for a URDF
        (:class:`~selfmotion.robots.mjcf.MjcfArm`: 1 - its bodies' ``gravcomp``). Pinocchio's model
        carries ``fraction * gravity``, so ``g(q)`` is the uncompensated part everywhere."""
        return 1.0

    def _set_joint_maps(self) -> None:
        """Index maps between user angles ``q`` (n,) and Pinocchio configurations (nq,)."""
        joints = self._joints = JointMap.of(self._model)
        self._identity_map, self._revolute, self._continuous = joints.identity, joints.revolute, joints.continuous
        self._configurations = self._configuration = joints.configurations

    def _make_workspaces(self) -> None:
        """One ``pin.Data`` per model, reused by every call; a gravity-free twin for ``c``."""
        self._data = self._model.createData()
        self._inertial_model = pin.Model(self._model)
        self._inertial_model.gravity = pin.Motion.Zero()
        self._inertial_data = self._inertial_model.createData()
        self._zero_v = np.zeros(self._model.nv)
        # The kernels' scratch arrays (factors of J^T, scalars) of one_kinetics: reused, like self._data.
        self._kernel_work = (np.empty((self._model.nv + 2, 6 if self._pose else 3)), np.empty(10))
        self._kernel_limits: tuple[Any, Array] = (None, np.empty((4, 0)))  # (limits, their rows): limit_rows
        self._shape = (self._model.nv,)
        # Pinocchio's Python crba returns the full matrix; symmetrize only if this build does not.
        probe = pin.crba(self._model, self._data, pin.neutral(self._model))
        self._symmetric_crba = self._model.nv < 2 or bool(np.any(np.tril(probe, -1) != 0.0))
        self._symmetric_terms = symmetric_after_all_terms(self._model)
        self._gravity_in_all_terms = gravity_after_all_terms(self._model)
        self._neutral_inertia = np.triu(probe) + np.triu(probe, 1).T

    # -- pickling and copies ---------------------------------------------------
    def __getstate__(self) -> dict[str, Any]:
        return {"text": self._text, "origin": self._origin, "options": self._options,
                "gravity": self._gravity_vector, "limits": self._limits}

    def __setstate__(self, state: dict[str, Any]) -> None:
        with warnings.catch_warnings():  # warned already when first loaded
            warnings.simplefilter("ignore", UrdfWarning)
            self._build(state["text"], state["origin"], gravity=state["gravity"], **state["options"])
        self._limits = state["limits"]

    def __copy__(self) -> "UrdfArm":
        """A copy sharing the (never modified) model, with its own workspaces; no re-parsing."""
        clone = object.__new__(type(self))
        clone.__dict__.update(self.__dict__)
        clone._make_workspaces()
        return clone

    def with_limits(self, **limits: ArrayLike | float | None) -> "UrdfArm":
        """A copy with new limits (keywords of :meth:`JointLimits.updated`); ``None`` keeps a field."""
        clone = copy.copy(self)
        clone._limits = self._limits.updated(self.n, **limits)
        return clone

    def with_gravity(self, gravity: ArrayLike | float) -> "UrdfArm":
        """A copy with gravity ``gravity``: a world vector (3,) in m/s^2, or a magnitude along -z."""
        vector = as_gravity_vector(gravity)
        clone = copy.copy(self)
        clone._model = pin.Model(self._model)
        clone._model.gravity = pin.Motion(self._gravity_fraction * vector, np.zeros(3))
        clone._gravity_vector = vector
        clone._make_workspaces()  # again: the new model needs its own Data
        return clone

    # -- description -----------------------------------------------------------
    @property
    def name(self) -> str:
        """Short name used in reports (default: the URDF file stem or the catalog name)."""
        return self._name

    @property
    def n(self) -> int:
        """Number of joints of the (reduced) arm."""
        return int(self._model.nv)

    @property
    def m(self) -> int:
        """Task dimension: 6 for the pose task, 3 for the position task."""
        return 6 if self._task_kind == "pose" else 3

    @property
    def task_kind(self) -> TaskKind:
        """``"pose"`` or ``"position"``."""
        return self._task_kind

    @property
    def limits(self) -> JointLimits:
        """Joint limits from the URDF (or as set by :meth:`with_limits`)."""
        return self._limits

    @property
    def revolute(self) -> NDArray[np.bool_]:
        """True for revolute and continuous joints, False for prismatic ones."""
        return self._revolute

    @property
    def continuous(self) -> NDArray[np.bool_]:
        """True for continuous (unbounded revolute) joints."""
        return self._continuous.copy()

    @property
    def joint_names(self) -> tuple[str, ...]:
        """Names of the arm's joints, base to tip."""
        return tuple(self._model.names[1:])

    @property
    def locked_joint_names(self) -> tuple[str, ...]:
        """Joints of the URDF that were locked (not part of the arm)."""
        return self._locked_names

    @property
    def model(self) -> pin.Model:
        """The reduced Pinocchio model (do not modify it: use :meth:`with_gravity`)."""
        return self._model

    @property
    def tip_frame(self) -> str:
        """Name of the tip frame."""
        return self._tip_name

    @property
    def tip_frame_id(self) -> int:
        """Index of the tip frame in :attr:`model`."""
        return self._tip_id

    @property
    def urdf_text(self) -> str:
        """The XML the arm was built from, URDF (or MJCF for an MJCF arm); :mod:`selfmotion.robot_view` draws it."""
        return self._text

    @property
    def urdf_source(self) -> str:
        """Path of the URDF (or MJCF) file, or ``"the URDF text"`` for an arm built from XML text."""
        return self._origin

    @property
    def gravity_vector(self) -> Array:
        """Gravitational acceleration in world axes, m/s^2."""
        return self._gravity_vector.copy()

    def __repr__(self) -> str:
        return (f"{type(self).__name__}(name={self._name!r}, n={self.n}, tip={self._tip_name!r},"
                f" task={self._task_kind!r})")

    # -- configurations ----------------------------------------------------------
    def to_pinocchio(self, q: ArrayLike) -> Array:
        """Pinocchio configuration (nq,) of the joint angles ``q`` (n,): continuous joints as (cos, sin)."""
        return self._configuration(as_vector(q, self.n, "q"))

    def from_pinocchio(self, configuration: ArrayLike) -> Array:
        """Joint angles ``q`` (n,) of a Pinocchio configuration (nq,)."""
        return self._joints.angles(as_vector(configuration, self._model.nq, "configuration"))

    # Per-call validation is the Python overhead over bare Pinocchio. The fast paths accept float64
    # arrays of the right shape whose dot product is finite: a NaN or inf in either factor makes
    # a.b non-finite (inf * 0 is NaN too). Anything else goes through as_vector, which converts
    # lists or raises InvalidInputError naming the culprit.
    def _is_plain(self, value: Any) -> TypeGuard[Array]:
        return value.__class__ is np.ndarray and value.dtype is _FLOAT and value.shape == self._shape

    def _q(self, q: ArrayLike) -> Array:
        if not (self._is_plain(q) and _isfinite(q.dot(q))):
            q = as_vector(q, self._shape[0], "q")
        return q if self._identity_map else self._configuration(q)

    def _state(self, q: ArrayLike, qd: ArrayLike) -> tuple[Array, Array]:
        """Pinocchio configuration and velocity, checked with one dot product."""
        if not (self._is_plain(q) and self._is_plain(qd) and _isfinite(q.dot(qd))):
            q, qd = as_vector(q, self._shape[0], "q"), as_vector(qd, self._shape[0], "qd")
        return (q if self._identity_map else self._configuration(q)), qd

    # -- kinematics ----------------------------------------------------------------
    def _placement(self, q: ArrayLike) -> pin.SE3:
        pin.forwardKinematics(self._model, self._data, self._q(q))
        return pin.updateFramePlacement(self._model, self._data, self._tip_id)

    def task(self, q: ArrayLike) -> Array:
        """Tip position (3,), m, for the position task; its 4x4 homogeneous placement for the pose task."""
        placement = self._placement(q)
        return placement.homogeneous if self._pose else placement.translation.copy()

    def task_error(self, q: ArrayLike, target: ArrayLike | pin.SE3) -> Array:
        """``p* - p`` (position), or ``[p* - p; log3(R* R^T)]`` (pose), in world axes: m and rad."""
        placement = self._placement(q)
        if self._task_kind == "position":
            return as_vector(target, 3, "target") - placement.translation
        if isinstance(target, pin.SE3):
            rotation, position = check_rotation(target.rotation), target.translation
        else:
            rotation, position = pose_parts(target)
        return np.concatenate([position - placement.translation, pin.log3(rotation @ placement.rotation.T)])

    def jacobian(self, q: ArrayLike) -> Array:
        """Frame Jacobian in ``LOCAL_WORLD_ALIGNED``: rows ``[v; w]`` (pose) or ``v`` (position), (m, n)."""
        J = pin.computeFrameJacobian(self._model, self._data, self._q(q), self._tip_id, _WORLD)
        return J if self._pose else J[:3]

    def bias_acceleration(self, q: ArrayLike, qd: ArrayLike) -> Array:
        """``Jdot qd``: classical acceleration of the tip frame at ``qdd = 0``, world axes (m,)."""
        configuration, qd = self._state(q, qd)
        pin.forwardKinematics(self._model, self._data, configuration, qd, self._zero_v)
        acceleration = pin.getFrameClassicalAcceleration(self._model, self._data, self._tip_id, _WORLD)
        return acceleration.vector if self._pose else acceleration.linear

    # -- dynamics ------------------------------------------------------------------
    def inertia(self, q: ArrayLike) -> Array:
        """Joint-space inertia ``H(q)`` (CRBA), full and symmetric, (n, n)."""
        H = pin.crba(self._model, self._data, self._q(q))
        if not self._symmetric_crba:
            lower = np.tril_indices(self.n, -1)
            H[lower] = H.T[lower]
        return H

    def coriolis(self, q: ArrayLike, qd: ArrayLike) -> Array:
        """Coriolis/centrifugal torques ``c(q, qd)`` (8): the nonlinear effects without gravity, (n,)."""
        configuration, qd = self._state(q, qd)
        return pin.nonLinearEffects(self._inertial_model, self._inertial_data, configuration, qd)

    def coriolis_matrix(self, q: ArrayLike, qd: ArrayLike) -> Array:
        """Pinocchio's Coriolis matrix ``C`` with ``c = C qd`` and ``Hdot - 2C`` skew-symmetric, (n, n)."""
        configuration, qd = self._state(q, qd)
        return pin.computeCoriolisMatrix(self._model, self._data, configuration, qd)

    def gravity(self, q: ArrayLike) -> Array:
        """Gravity torques ``g(q)``, (n,): holding the arm still takes ``tau = +g``."""
        return pin.computeGeneralizedGravity(self._model, self._data, self._q(q))

    def rnea(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> Array:
        """Inverse dynamics ``tau = H qdd + c + g`` (7) by the recursive Newton-Euler algorithm, (n,)."""
        configuration, qd = self._state(q, qd)
        if not (self._is_plain(qdd) and _isfinite(qdd.dot(qdd))):
            qdd = as_vector(qdd, self._shape[0], "qdd")
        return pin.rnea(self._model, self._data, configuration, qd, qdd)
