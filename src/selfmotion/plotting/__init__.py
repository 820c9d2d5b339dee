"""Figures in the style of the paper (Matplotlib); every function returns the figure.

The plot functions are imported on first use, so ``import selfmotion`` and
``import selfmotion.plotting`` do not import Matplotlib. No module here selects
a Matplotlib backend: a script that only writes files may run with
``MPLBACKEND=Agg`` (the ``selfmotion`` command selects Agg itself).
"""

from __future__ import annotations

import importlib
from typing import Any

# Public names, imported on first use: name -> module.
_PUBLIC = {
    "plot_curve_kinetics": "selfmotion.plotting.curve",
    "plot_curve_family": "selfmotion.plotting.joint_curves",
    "plot_torque_reducing_direction": "selfmotion.plotting.joint_curves",
    "FamilyMember": "selfmotion.plotting.joint_view",
    "PointMark": "selfmotion.plotting.joint_view",
    "plot_simulation_comparison": "selfmotion.plotting.simulation",
    "plot_atlas": "selfmotion.plotting.atlas",
    "plot_fastest": "selfmotion.plotting.fastest",
    "plot_nullspace_mode": "selfmotion.plotting.nullspace",
}

__all__ = sorted(_PUBLIC)


def __getattr__(name: str) -> Any:
    if name in _PUBLIC:
        return getattr(importlib.import_module(_PUBLIC[name]), name)
    raise AttributeError(f"module 'selfmotion.plotting' has no attribute {name!r}")


def __dir__() -> list[str]:
    return __all__
