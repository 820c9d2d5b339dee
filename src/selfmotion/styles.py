"""Styles shared by the Matplotlib figures and the Plotly report (no plotting library imported here).

One place for what both back ends must agree on, so a figure and the HTML
page of the same data look alike:

* the joint-space display: angles in degrees wrapped to (-180, 180]
  (:func:`wrap_degrees`), lines cut where consecutive samples jump by more than
  :data:`WRAP_JUMP_DEG` (a wrap round a revolute joint), and the paper's lines
  of sight (:data:`VIEW_321` for Figs. 3 and 5, :data:`VIEW_OBLIQUE` for Fig. 2);
* the colours of the direction of the torque-reducing homogeneous acceleration
  ``-k u`` (eq. 18; the paper's Fig. 5): :data:`DIRECTION_COLORS` keyed by
  "toward +u" (``k < 0``), with :func:`segment_toward_plus` deciding it per
  segment of a sampled curve;
* the schemes' line styles and legend labels (the paper's Figs. 6 and 7):
  :data:`SCHEME_STYLES`;
* the landmark kinds' descriptions (:data:`MARK_DESCRIPTIONS`).

Each back end translates these into its own keywords (Matplotlib's
``linestyle="--"``, Plotly's ``dash="dash"``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from .typing import Array


__all__ = [
    "VIEW_321", "VIEW_OBLIQUE", "WRAP_TOLERANCE_DEG", "WRAP_JUMP_DEG", "wrap_degrees", "wrap_jumps",
    "DIRECTION_COLORS", "segment_toward_plus", "SchemeStyle", "SCHEME_STYLES", "FALLBACK_COLORS",
    "scheme_style", "MARK_DESCRIPTIONS",
]

#: The paper's Fig. 3 line of sight: normal of the plane the far-reach curves nearly lie in.
VIEW_321 = (3.0, 2.0, 1.0)
#: An oblique line of sight for the paper's Fig. 2 (the paper does not state its view):
#: elevation 30 deg, azimuth -20 deg, about 51 deg away from [3 2 1], so the loops show their depth.
VIEW_OBLIQUE = (float(np.cos(np.radians(30)) * np.cos(np.radians(-20))),
                float(np.cos(np.radians(30)) * np.sin(np.radians(-20))), float(np.sin(np.radians(30))))

#: Angles this close to -180 deg are drawn at +180 deg, so round-off cannot flip a point between faces.
WRAP_TOLERANCE_DEG = 1e-6
#: A step of more than this (deg) between consecutive wrapped samples is a wrap jump: the line is cut there.
WRAP_JUMP_DEG = 180.0


def wrap_degrees(q: ArrayLike) -> Array:
    """Joint angles (rad) to degrees wrapped to (-180, 180] (within :data:`WRAP_TOLERANCE_DEG` of -180 -> +180)."""
    degrees = np.degrees(np.asarray(q, dtype=float))
    wrapped = np.mod(degrees + 180.0, 360.0) - 180.0  # [-180, 180)
    return np.where(wrapped <= -180.0 + WRAP_TOLERANCE_DEG, wrapped + 360.0, wrapped)


def wrap_jumps(points_deg: ArrayLike) -> NDArray[np.bool_]:
    """For wrapped samples (S, d), deg: whether the segment i -> i+1 jumps across the cube (S - 1,)."""
    points = np.asarray(points_deg, dtype=float)
    return np.asarray(np.any(np.abs(np.diff(points, axis=0)) > WRAP_JUMP_DEG, axis=1))


#: Colours of Fig. 5 by the direction of the torque-reducing acceleration ``-k u``:
#: ``True`` = toward +u (``k < 0``), ``False`` = toward -u (``k > 0``).
DIRECTION_COLORS = {True: "#1f77b4", False: "#d95f02"}


def segment_toward_plus(speed_decay_rate: ArrayLike) -> NDArray[np.bool_]:
    """Per segment i -> i+1 of a sampled curve (S - 1,): whether ``-k u`` points along +u there.

    Decided by the mean of ``k`` (1/rad, along the curve's ``u``) at the two ends: ``< 0`` is toward +u.
    """
    k = np.asarray(speed_decay_rate, dtype=float)
    return np.asarray(0.5 * (k[1:] + k[:-1]) < 0.0)


@dataclass(frozen=True)
class SchemeStyle:
    """How a scheme's lines look in Figs. 6/7 (both back ends).

    Attributes:
        label: legend text, with the paper's equation numbers.
        color: hex colour.
        dash: Plotly's dash name ("solid", "dash", "dashdot", "dot"); see :data:`MATPLOTLIB_DASHES`.
        width: line width in Matplotlib points (Plotly px: :attr:`plotly_width`).
    """

    label: str
    color: str
    dash: str
    width: float

    @property
    def matplotlib_linestyle(self) -> str:
        """The same dash as a Matplotlib ``linestyle``."""
        return MATPLOTLIB_DASHES[self.dash]

    @property
    def plotly_width(self) -> float:
        """Line width for Plotly (px), which draws thinner than Matplotlib at the same number."""
        return round(PLOTLY_WIDTH_SCALE * self.width, 2)


#: Plotly's dash names in Matplotlib's ``linestyle`` spelling.
MATPLOTLIB_DASHES = {"solid": "-", "dash": "--", "dashdot": "-.", "dot": ":"}
#: Plotly line width per Matplotlib point.
PLOTLY_WIDTH_SCALE = 1.4

#: Line styles of the schemes of :mod:`selfmotion.kinematics.schemes`.
SCHEME_STYLES: dict[str, SchemeStyle] = {
    "pseudoinverse": SchemeStyle("pseudoinverse (12)", "#404040", "dash", 1.4),
    "torque-min": SchemeStyle("torque minimization (10)/(18)", "#c0392b", "solid", 1.6),
    "stabilized": SchemeStyle("stabilized torque minimization", "#2471a3", "dashdot", 1.4),
}
#: Colours for schemes without a style of their own, in turn.
FALLBACK_COLORS = ("#e69f00", "#009e73", "#cc79a7", "#56b4e9", "#d55e00", "#0072b2")


def scheme_style(scheme: str, index: int = 0) -> SchemeStyle:
    """The style of ``scheme``; an unknown scheme gets a solid line in the ``index``-th fallback colour."""
    known = SCHEME_STYLES.get(scheme)
    if known is not None:
        return known
    return SchemeStyle(scheme, FALLBACK_COLORS[index % len(FALLBACK_COLORS)], "solid", 1.4)


#: What each landmark kind is (legends, hover texts and tables).
MARK_DESCRIPTIONS = {
    "curvature-max": "curvature maximum",
    "curvature-min": "curvature minimum",
    "stable": "stable point of torque minimization (k crosses 0 upward)",
    "unstable": "unstable point of torque minimization (k crosses 0 downward)",
    "singular": "singular configuration (J loses rank, ρ → 0)",
}
