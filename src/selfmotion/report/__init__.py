"""A self-contained interactive HTML report of self-motion curves (Plotly, works offline).

One ``.html`` file, with plotly.js bundled in it once (no network needed), holding:

* the self-motion curves in 3D joint space, degrees, each joint wrapped to
  (-180, 180] and the lines cut where they jump between faces of the cube; an
  orthographic view that the reader can rotate, starting along the line of
  sight [3, 2, 1] (the paper's Figs. 3 and 5). The curves are coloured by the
  direction of the torque-reducing homogeneous acceleration ``-k u`` (18):
  toward ``+u`` where ``k < 0``, toward ``-u`` where ``k > 0`` (the colours of
  the paper's Fig. 5; :mod:`selfmotion.styles`) -- :mod:`.joint_space`;
* hoverable markers at the curvature extremes A, B, C, D (, A', ...), the
  stable (E) and unstable (F) points of torque minimization and the singular
  configurations S1, S2, ...; the hover text gives the label, ``q`` (deg and
  rad), the arc length ``sigma`` and the kinetics there: ``|kappa|`` (1/rad),
  ``rho = 1/|kappa|`` (rad), the sustaining-torque norm ``|t|`` (N m at
  1 rad/s, (15)-(17)), ``k`` (1/rad, eq 24 over ``|H u|^2``) and the direction
  of travel torque minimization slows -- :mod:`.markers`, :mod:`.text`;
* the paper's Fig. 4 panels for one curve and Figs. 6/7 panels for
  simulations -- :mod:`.panels`;
* robot views (:mod:`.robot`): the arm animated along a curve or a simulated
  run, with play/pause and a slider, linked both ways to the 3D plot and the
  panels (``assets/robot_links.js``);
* links between them: hovering (or clicking) a point of a 2D panel puts a
  cursor on the 3D plot at that configuration, and hovering the Fig. 4 curve
  in 3D draws a cursor line at its arc length in the Fig. 4 panels
  (``assets/links.js``).

The page is put together by :mod:`.page` (a template and package-data CSS/JS;
more figures and scripts plug in as :class:`~selfmotion.report.page.Section`
and script assets) from what :mod:`.build` decides to show. Importing this
package does not import Matplotlib.
"""

from __future__ import annotations

from ..errors import MissingDependencyError

try:
    import plotly  # noqa: F401
except ImportError as exc:  # pragma: no cover - depends on the environment
    raise MissingDependencyError(
        "the HTML report needs Plotly: pip install plotly (or pip install 'selfmotion[test]')") from exc

from .build import build_html_report, write_html_report  # noqa: E402
from .joint_figure import LEGEND_TOWARD_MINUS, LEGEND_TOWARD_PLUS  # noqa: E402
from .markers import ReportMarker, report_markers, series_at  # noqa: E402
from .page import PageFigure, Section, render_page  # noqa: E402
from .robot import RobotMotion  # noqa: E402

__all__ = ["ReportMarker", "report_markers", "series_at", "build_html_report", "write_html_report",
           "LEGEND_TOWARD_PLUS", "LEGEND_TOWARD_MINUS", "PageFigure", "Section", "render_page", "RobotMotion"]
