"""From a URDF's full Pinocchio model to the arm's: the chain to the tip, locked joints, limits, quality warnings.

:class:`~selfmotion.robots.urdf.UrdfArm` builds itself with these; the model
loading (XML, mimic joints, default tip) is in :mod:`selfmotion.robots.urdf_model`.
"""

from __future__ import annotations

import warnings
import xml.etree.ElementTree as ET
from typing import Any, Mapping, Sequence

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from ..errors import InvalidInputError, UrdfError, UrdfWarning
from ..typing import Array
from .base import JointLimits
from .urdf_model import (
    BODY_WORDS,
    CONTINUOUS_JOINTS,
    check_mimic_joints,
    couple_locked_mimics,
    few_names,
    link_inertias,
    lock_configuration,
    mimic_couplings,
    native_stderr,
)

#: Limits at or beyond this magnitude are "unlimited" placeholders, not limits.
PLACEHOLDER_LIMIT = 1e6
#: A moving total mass below this (kg) means the URDF has no usable inertial data.
MIN_TOTAL_MASS = 1e-9
#: Pinocchio joint models of a revolute (bounded) joint.
REVOLUTE_JOINTS = {"JointModelRX", "JointModelRY", "JointModelRZ", "JointModelRevoluteUnaligned"}
#: Pinocchio joint models of a prismatic joint.
PRISMATIC_JOINTS = {"JointModelPX", "JointModelPY", "JointModelPZ", "JointModelPrismaticUnaligned"}


def reduced_model(
    full: pin.Model,
    root: ET.Element,
    origin: str,
    tip_index: int,
    locked_joints: Mapping[str, float | Sequence[float]] | None,
    fmt: str = "URDF",
) -> tuple[pin.Model, pin.Frame, list[int]]:
    """The arm's model: ``full`` with every joint off the chain to the tip frame ``tip_index``
    (and every joint of ``locked_joints``) locked; returns it, the tip frame and the locked joint
    ids of ``full``. ``fmt`` (``"URDF"`` or ``"MJCF"``) names the description format in messages.

    Raises:
        UrdfError: no joint moves the tip, every joint is locked, a joint type other than
            revolute, continuous or prismatic on the chain, a moving ``<mimic>`` joint, or
            no moving mass.
        InvalidInputError: ``locked_joints`` names a joint the model does not have.
    """
    tip_frame = full.frames[tip_index]
    chain: list[int] = []
    joint = tip_frame.parentJoint
    while joint > 0:
        chain.append(joint)
        joint = full.parents[joint]
    if not chain:
        raise UrdfError(f"the tip frame {tip_frame.name!r} is fixed to the base: no joint moves it")

    requested: dict[int, Any] = {}
    for joint_name, value in dict(locked_joints or {}).items():
        if not full.existJointName(joint_name):
            raise InvalidInputError(
                f"locked_joints names an unknown joint {joint_name!r}; joints: {few_names(list(full.names)[1:])}"
            )
        requested[full.getJointId(joint_name)] = value
    locked = sorted(set(range(1, full.njoints)) - set(chain) | set(requested))
    couplings = mimic_couplings(root)
    check_mimic_joints(couplings, {full.names[j] for j in range(1, full.njoints) if j not in locked}, origin)
    q_lock = couple_locked_mimics(full, lock_configuration(full, requested), couplings,
                                  {full.names[j] for j in requested})
    try:
        with native_stderr():
            model = pin.buildReducedModel(full, locked, q_lock) if locked else pin.Model(full)
    except Exception as exc:  # a C++ error from Pinocchio
        names = few_names([full.names[j] for j in locked])
        raise UrdfError(f"Pinocchio cannot lock the joints {names}: {exc}") from None
    if model.nv == 0:
        raise UrdfError(f"every joint moving {tip_frame.name!r} is locked: no joint left to analyse")
    unsupported = [
        f"{model.names[j]} ({model.joints[j].shortname()})" for j in range(1, model.njoints)
        if model.joints[j].shortname() not in REVOLUTE_JOINTS | CONTINUOUS_JOINTS | PRISMATIC_JOINTS
    ]
    if unsupported:
        raise UrdfError(
            f"unsupported joint type on the chain to {tip_frame.name!r}: {', '.join(unsupported)};"
            " only revolute, continuous and prismatic joints are supported: lock the others with locked_joints"
        )
    moving_mass = sum(model.inertias[j].mass for j in range(1, model.njoints))
    if moving_mass < 0.0:
        raise UrdfError(
            f"the {BODY_WORDS[fmt][1]} moved by the arm's joints have a negative total mass ({moving_mass:g} kg):"
            f" a mass is not physical; fix the {'<mass value=...>' if fmt == 'URDF' else '<inertial mass=...>'}"
            f" of the {BODY_WORDS[fmt][1]}"
        )
    if moving_mass < MIN_TOTAL_MASS:
        links = BODY_WORDS[fmt][1]
        fix = "add <mass> and <inertia> to the links" if fmt == "URDF" else "add <inertial mass=... > to the bodies"
        raise UrdfError(
            f"the {links} moved by the arm's joints have total mass {moving_mass:g} kg: the {fmt} lacks"
            f" <inertial> data, so there are no dynamics to analyse; {fix}"
        )
    return model, tip_frame, locked


def model_limits(model: pin.Model, plain_q: NDArray[np.int_], plain_v: NDArray[np.int_]) -> JointLimits:
    """Limits from the URDF; placeholders (0, huge, infinite) become "no limit".

    ``plain_q`` / ``plain_v``: configuration and velocity indices of the joints with a position range.
    """
    n = model.nv
    lower, upper = np.full(n, -np.inf), np.full(n, np.inf)
    for q_index, v_index in zip(plain_q, plain_v):
        low, high = model.lowerPositionLimit[q_index], model.upperPositionLimit[q_index]
        if not low < high:  # urdfdom reads an omitted lower/upper as 0: no usable range
            continue
        if abs(low) < PLACEHOLDER_LIMIT:
            lower[v_index] = low
        if abs(high) < PLACEHOLDER_LIMIT:
            upper[v_index] = high

    def rate(values: ArrayLike) -> Array | None:
        values = np.array(values, dtype=float)
        values[~np.isfinite(values) | (values <= 0) | (values >= PLACEHOLDER_LIMIT)] = np.inf
        return None if np.all(np.isinf(values)) else values

    return JointLimits.create(
        n,
        lower=None if np.all(np.isinf(lower)) else lower,
        upper=None if np.all(np.isinf(upper)) else upper,
        velocity=rate(model.velocityLimit),
        effort=rate(model.effortLimit),
    )


def check_model_quality(name: str, model: pin.Model, root: ET.Element, neutral_inertia: Array,
                        fmt: str = "URDF") -> None:
    """Warn (:class:`~selfmotion.errors.UrdfWarning`) about link inertias that are not positive definite,
    a joint-space inertia ``neutral_inertia`` singular at the neutral configuration, and joints without
    effort limits. Called by the arm's constructor: ``stacklevel`` points at its caller. ``fmt``
    (``"URDF"`` or ``"MJCF"``) names the description format in the messages.
    """
    inertias = link_inertias(root)
    moving_links = [
        frame.name for frame in model.frames
        if frame.type == pin.FrameType.BODY and frame.parentJoint > 0 and frame.name in inertias
    ]
    # A zero tensor is a point mass (a common idiom for sensor and tool frames): a valid body.
    not_definite = [
        link for link in moving_links
        if inertias[link][0] < 0 or (
            np.any(inertias[link][1] != 0.0) and np.linalg.eigvalsh(inertias[link][1]).min() <= 0.0
        )
    ]
    if not_definite:
        warnings.warn(
            f"{name}: the inertia of link(s) {', '.join(not_definite)} is not positive definite"
            " (negative mass, or a singular or indefinite rotational inertia); dynamics may be unphysical:"
            " fix their <inertial> elements",
            UrdfWarning, stacklevel=4,
        )
    eigenvalues = np.linalg.eigvalsh(neutral_inertia)
    if eigenvalues[0] <= 1e-12 * max(1.0, eigenvalues[-1]):
        warnings.warn(
            f"{name}: the joint-space inertia H is singular at the neutral configuration"
            f" (smallest eigenvalue {eigenvalues[0]:.3g}): some joint moves no inertia;"
            f" check the {BODY_WORDS[fmt][1]}' <inertial>",
            UrdfWarning, stacklevel=4,
        )
    effort = model.effortLimit
    no_effort = [
        model.names[j] for j in range(1, model.njoints)
        if not (0.0 < effort[model.joints[j].idx_v] < PLACEHOLDER_LIMIT)
    ]
    if no_effort:
        warnings.warn(
            f"{name}: joint(s) {', '.join(no_effort)} have no (or zero) effort limit in the {fmt}"
            + (" (no actuatorfrcrange, and no actuator with a forcerange, or a motor with a ctrlrange)"
               if fmt == "MJCF" else "")
            + ", so torque limits are unknown; give them with arm.with_limits(effort=...)",
            UrdfWarning, stacklevel=4,
        )
