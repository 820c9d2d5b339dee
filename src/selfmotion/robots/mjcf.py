"""An arm described by an MJCF file (MuJoCo's format), read by Pinocchio for the controller's model.

:class:`MjcfArm` is a :class:`~selfmotion.robots.urdf.UrdfArm` whose full model
comes from ``pinocchio.buildModelFromMJCF`` instead of the URDF parser; everything
else (the chain to the tip, locked joints, limits, the task) is the same, so the
MuJoCo engine and the controller use one description. What is taken:

* joints: the chain from the world to the tip frame (default: the deepest body of
  the unbranched chain, like URDF arms); every other joint is locked at 0
  clipped into its range (the MuJoCo engine removes locked joints from the MJCF
  and needs that value to be 0);
* tip frame: a body of the MJCF (Pinocchio names body frames after the bodies);
* limits: the joints' ``range`` (position); MJCF has no velocity limits, and
  ``actuatorfrcrange`` is what Pinocchio reads as effort, if given;
* gravity: the MJCF's ``<option gravity>``, as MuJoCo compiles it (Pinocchio's
  reader would take its own default), unless ``gravity`` is given.
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from ..errors import UrdfError
from .urdf import UrdfArm
from .urdf_model import native_stderr, read_source


def is_mjcf(text: str) -> bool:
    """Whether XML text is an MJCF model (root element ``<mujoco>``)."""
    try:
        return ET.fromstring(text).tag == "mujoco"
    except ET.ParseError:
        return False


class MjcfArm(UrdfArm):
    """A serial arm from an MJCF file (same keywords as :class:`~selfmotion.robots.urdf.UrdfArm`).

    Args:
        mjcf: path to an MJCF ``.xml`` file (a path, so that its includes and assets resolve).
        **options: ``tip``, ``task``, ``locked_joints``, ``gravity``, ``name``.
    """

    def __init__(self, mjcf: str | os.PathLike[str], **options: Any) -> None:
        text, origin = read_source(mjcf)
        if not is_mjcf(text):
            raise UrdfError(f"{origin} is not an MJCF file: its root element is not <mujoco>")
        if options.get("gravity") is None:
            options["gravity"] = _mujoco_gravity(origin)
        self._build(text, origin, **options)

    def _read_model(self, text: str, origin: str) -> tuple[ET.Element, pin.Model]:
        root = ET.fromstring(text)
        if not Path(origin).is_file():
            raise UrdfError("an MJCF arm needs its file path (includes and assets are relative to it)")
        with native_stderr() as log:
            try:
                model = pin.buildModelFromMJCF(str(origin))
            except Exception as exc:  # C++ errors
                failure: Exception | None = exc
            else:
                failure = None
        if failure is not None:
            raise UrdfError(f"Pinocchio cannot build a model from {origin}: {'; '.join(log) or failure}") from None
        root.set("name", root.get("model", Path(origin).stem))
        return root, model


def _mujoco_gravity(origin: str) -> np.ndarray:
    from ..engines.mujoco_model import compile_mjcf

    return np.array(compile_mjcf(origin).opt.gravity, dtype=float)
