"""Figures 2-7 and their data files."""


from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import Any, Iterable, Mapping, Sequence

import numpy as np

from ..io import save_figure, write_csv
from ..simulation.run import SimulationResult
from ..curves.curve import SelfMotionCurve
from ..typing import Array
from .curves import curve_kinetics
from .results import ChosenPoint
from .settings import DIRECTIONS, VIEW_321, PaperSettings
from ..robots.base import Arm


def _q_columns(prefix: str = "q") -> list[str]:
    return [f"{prefix}{i + 1}" for i in range(3)]


def _curve_rows(family: Mapping[float, Sequence[SelfMotionCurve]], view: Any | None) -> tuple[list[str], list[list[Any]]]:
    from ..plotting.joint_view import view_plane_coordinates, wrap_degrees

    header = ["target_x", "curve", "sample", "arc_length"] + _q_columns() + _q_columns("q_deg_wrapped_") + ["segment"]
    if view is not None:
        header += ["screen_right_deg", "screen_up_deg"]
    rows: list[list[Any]] = []
    for x, curves in sorted(family.items()):
        for index, curve in enumerate(curves):
            wrapped = wrap_degrees(curve.q)
            jumps = np.r_[0, np.cumsum(np.any(np.abs(np.diff(wrapped, axis=0)) > 180.0, axis=1))]
            screen = view_plane_coordinates(wrapped, view) if view is not None else None
            for i in range(curve.samples):
                row = [x, index + 1, i, float(curve.arc_length[i]), *map(float, curve.q[i]), *map(float, wrapped[i]),
                       int(jumps[i])]
                if screen is not None:
                    row += [float(screen[i, 0]), float(screen[i, 1])]
                rows.append(row)
    return header, rows


def _point_rows(points: Sequence[tuple[float, int, str, str, float, Array]]) -> tuple[list[str], list[list[Any]]]:
    from ..plotting.joint_view import wrap_degrees

    header = ["target_x", "curve", "label", "kind", "arc_length"] + _q_columns() + _q_columns("q_deg_wrapped_")
    rows = [[x, index, label, kind, arc, *map(float, q), *map(float, wrap_degrees(q))]
            for x, index, label, kind, arc, q in points]
    return header, rows


class FigureWriter:
    """Writes files into the output folder and remembers them."""

    def __init__(self, out_dir: Path) -> None:
        self.out_dir = out_dir
        self.files: list[Path] = []

    def figure(self, figure: Any, stem: str) -> dict[str, str]:
        import matplotlib.pyplot as plt

        names = {}
        for suffix in ("png", "svg"):
            path = save_figure(figure, self.out_dir / f"{stem}.{suffix}", dpi=150, bbox_inches="tight")
            self.files.append(path)
            names[suffix] = path.name
        plt.close(figure)
        return names

    def animation(self, arm: Arm, Q: Any, name: str, times: Any = None, title: str | None = None) -> str:
        """A small GIF of ``arm`` along ``Q`` (``GIF_FPS`` frames per second for ``GIF_DURATION`` s, ``GIF_SIZE``)."""
        from ..robot_view import save_animation

        path = save_animation(self.out_dir / name, arm, Q, times=times, fps=GIF_FPS, duration=GIF_DURATION,
                              title=title, size=GIF_SIZE, dpi=GIF_DPI)
        self.files.append(path)
        return path.name

    def csv(self, name: str, header: Sequence[str], rows: Iterable[Sequence[Any]]) -> str:
        path = write_csv(self.out_dir / name, header, rows)
        self.files.append(path)
        return path.name


def _family_members(family: Mapping[float, Sequence[SelfMotionCurve]], settings: PaperSettings) -> list[Any]:
    import matplotlib.pyplot as plt

    from ..plotting.joint_view import FamilyMember

    colors = plt.get_cmap("viridis")
    targets = sorted(settings.targets)
    members = []
    for i, x in enumerate(targets):
        bold = abs(x - settings.highlight_target) < 1e-9
        members.append(FamilyMember(f"x = {x:.2f} m", family[x], color=colors(0.9 * i / max(len(targets) - 1, 1)),
                                    linewidth=2.2 if bold else 1.1))
    members.append(FamilyMember(f"x = {settings.singular_target:.2f} m", family[settings.singular_target],
                                color="crimson", linewidth=0.9, linestyle="--"))
    return members


def figure_2_and_3(writer: FigureWriter, family: Mapping[float, Sequence[SelfMotionCurve]], settings: PaperSettings,
                   singular: Mapping[str, Array]) -> dict[str, dict[str, str]]:
    from ..plotting.joint_curves import VIEW_OBLIQUE, plot_curve_family
    from ..plotting.joint_view import PointMark, view_angles

    members = _family_members(family, settings)
    s_marks = [PointMark(label, q, "singular") for label, q in singular.items()]
    highlight = family[settings.highlight_target][0]
    abcd = [PointMark(m.label, m.q, m.kind) for m in highlight.curvature_extrema]
    out = {}
    figure = plot_curve_family(
        members, direction=VIEW_OBLIQUE, marks=s_marks,
        title=f"Fig. 2  Self-motion curves in joint space (deg), tip at (x, 0), x = {min(settings.targets):.2f} .. "
              f"{max(settings.targets):.2f} m; S1..S3 on x = {settings.singular_target:.2f} m")
    out["fig2"] = writer.figure(figure, "fig2")
    header, rows = _curve_rows(family, view_angles(VIEW_OBLIQUE))
    out["fig2"]["csv"] = writer.csv("fig2.csv", header, rows)
    points = [(settings.singular_target, 0, label, "singular", float("nan"), q) for label, q in singular.items()]
    out["fig2"]["points_csv"] = writer.csv("fig2_points.csv", *_point_rows(points))

    figure = plot_curve_family(
        members, direction=VIEW_321, marks=abcd + s_marks,
        title=f"Fig. 3  The same curves viewed along [3 2 1]; A..D: curvature extremes of x = "
              f"{settings.highlight_target:.2f} m")
    out["fig3"] = writer.figure(figure, "fig3")
    header, rows = _curve_rows(family, view_angles(VIEW_321))
    out["fig3"]["csv"] = writer.csv("fig3.csv", header, rows)
    points = [(settings.highlight_target, 1, m.label, m.kind, m.arc_length, m.q) for m in highlight.curvature_extrema]
    points += [(settings.singular_target, 0, label, "singular", float("nan"), q) for label, q in singular.items()]
    out["fig3"]["points_csv"] = writer.csv("fig3_points.csv", *_point_rows(points))
    return out


def figure_4(writer: FigureWriter, curve: SelfMotionCurve, speed: float, settings: PaperSettings) -> dict[str, str]:
    from ..plotting.curve import plot_curve_kinetics

    figure = plot_curve_kinetics(
        curve, speed, title=f"Fig. 4  Sustaining a {speed:g} rad/s self-motion around the x = "
                            f"{settings.highlight_target:.2f} m curve")
    figure.axes[-1].set_xlabel("arc length from A along the self-motion curve (rad)")
    names = writer.figure(figure, "fig4")
    kin = curve_kinetics(curve)
    s2 = speed**2
    header = (["arc_from_A"] + _q_columns() + ["acceleration_norm", "radius_of_curvature", "inertial_torque_norm",
                                               "coriolis_torque_norm", "total_torque_norm", "speed_decay_rate"])
    rows = np.column_stack([
        curve.arc_length, curve.q, s2 * np.linalg.norm(kin.curvature, axis=-1), kin.radius_of_curvature,
        s2 * np.linalg.norm(kin.torque_inertial, axis=-1), s2 * np.linalg.norm(kin.torque_coriolis, axis=-1),
        np.linalg.norm(kin.torque_at(speed), axis=-1), kin.speed_decay_rate,
    ])
    names["csv"] = writer.csv("fig4.csv", header, rows.tolist())
    return names


def figure_5(writer: FigureWriter, family: Mapping[float, Sequence[SelfMotionCurve]], settings: PaperSettings) -> dict[str, str]:
    from ..plotting.joint_curves import plot_torque_reducing_direction
    from ..plotting.joint_view import PointMark, wrap_degrees

    curves = [(x, c) for x in sorted(settings.targets) for c in family[x]]
    marks = [PointMark(m.label, m.q, m.kind) for _, c in curves for m in c.stable_points + c.unstable_points]
    figure = plot_torque_reducing_direction(
        [c for _, c in curves], direction=VIEW_321, marks=marks,
        title="Fig. 5  Direction of the torque-reducing homogeneous acceleration $-k\\,u$, viewed along [3 2 1]")
    names = writer.figure(figure, "fig5")
    header = ["target_x", "curve", "sample", "arc_length"] + _q_columns() + _q_columns("q_deg_wrapped_") + [
        "speed_decay_rate", "toward"]
    rows = []
    for x, curve in curves:
        if curve.kinetics is None:
            continue
        wrapped = wrap_degrees(curve.q)
        for i in range(curve.samples):
            k = float(curve.kinetics.speed_decay_rate[i])
            rows.append([x, 1, i, float(curve.arc_length[i]), *map(float, curve.q[i]), *map(float, wrapped[i]), k,
                         "+u" if k < 0 else "-u"])
    names["csv"] = writer.csv("fig5.csv", header, rows)
    points = [(x, 1, m.label, m.kind, m.arc_length, m.q) for x, c in curves for m in c.stable_points + c.unstable_points]
    names["points_csv"] = writer.csv("fig5_points.csv", *_point_rows(points))
    return names


def figure_simulation(writer: FigureWriter, stem: str, point: str, chosen: ChosenPoint,
                      runs: Mapping[tuple[str, str, str], SimulationResult], settings: PaperSettings,
                      title: str) -> dict[str, str]:
    from ..plotting.simulation import plot_simulation_comparison

    grouped: dict[str, dict[str, SimulationResult]] = {d: {s: runs[(point, d, s)] for s in settings.schemes}
                                                       for d in DIRECTIONS}
    long_run = chosen.duration > 12.0
    # A long run (to a divergence) spans decades: log axes, and a zoom on its first seconds.
    figure = plot_simulation_comparison(grouped, title=title, reference={"speed": settings.speed},
                                        log_scale="auto" if long_run else False,
                                        inset_until=3.0 if long_run else None)
    names = writer.figure(figure, stem)
    header = ["direction", "scheme", "t", "speed", "torque_norm", "task_error", "arc_length"] + _q_columns() + [
        f"tau{i + 1}" for i in range(3)]
    rows = []
    for d in DIRECTIONS:
        for s in settings.schemes:
            r = grouped[d][s]
            for i in range(len(r.t)):
                rows.append([f"{d}u", s, float(r.t[i]), float(r.speed[i]), float(r.torque_norm[i]), float(r.task_error[i]),
                             float(r.arc_length[i]), *map(float, r.q[i]), *map(float, r.torque[i])])
    names["csv"] = writer.csv(f"{stem}.csv", header, rows)
    return names


def interactive_report(writer: FigureWriter, family: Mapping[float, Sequence[SelfMotionCurve]], fig4_curve: SelfMotionCurve,
                       stable: ChosenPoint, unstable: ChosenPoint,
                       runs: Mapping[tuple[str, str, str], SimulationResult], settings: PaperSettings) -> dict[str, str]:
    """``report.html``: the curves in 3D (rotatable, hoverable landmarks) and the Fig. 4/6/7 panels, self-contained."""
    from ..report import RobotMotion, write_html_report

    curves, names = [], []
    for x, members in sorted(family.items()):
        for index, curve in enumerate(members):
            if curve.is_point:
                continue
            if curve.singular_points:
                # Through S the sign of k flips with u, so its E/F (and |kappa| extremes, ~0) are not the paper's.
                curve = replace(curve, stable_points=[], unstable_points=[], curvature_extrema=[])
            curves.append(curve)
            names.append(f"x = {x:.2f} m" + (f" ({index + 1})" if len(members) > 1 else ""))
    simulations = {
        f"Fig. {figure}: from {chosen.label} ({direction}u)": [runs[(point, direction, scheme)] for scheme in settings.schemes]
        for figure, point, chosen in ((6, "E", stable), (7, "F", unstable)) for direction in DIRECTIONS
    }
    panel, run = divergence_run(unstable, runs, settings)
    robots = [RobotMotion(curve=fig4_curve, title=f"The x = {settings.highlight_target:.2f} m self-motion: the tip "
                                                  "stays put while the arm sweeps round"),
              RobotMotion(simulation=(f"Fig. 7: from {unstable.label} ({panel}u)", settings.schemes.index(run)),
                          arm=fig4_curve.arm, title=f"Fig. 7: {run} from {unstable.label} along {panel}u")]
    path = write_html_report(writer.out_dir / "report.html", curves, fig4_curve=fig4_curve, simulations=simulations,
                             curve_names=names, title="Kinetic limitations on the use of redundancy: interactive figures",
                             robots=robots)
    writer.files.append(path)
    return {"html": path.name}


def divergence_run(unstable: ChosenPoint, runs: Mapping[tuple[str, str, str], SimulationResult],
                   settings: PaperSettings) -> tuple[str, str]:
    """(direction, scheme) of the Fig. 7 run to show moving: torque minimization from F in the direction where
    it diverged (else where it got fastest); another scheme if torque minimization was not simulated."""
    scheme = "torque-min" if "torque-min" in settings.schemes else settings.schemes[0]
    def score(direction: str) -> tuple[bool, float]:
        result = runs[("F", direction, scheme)]
        return result.diverged, float(np.max(result.speed))
    return max(DIRECTIONS, key=score), scheme


#: The paper's GIFs: frames per second, length (s), size (inches) and resolution (dpi): small files.
GIF_FPS, GIF_DURATION, GIF_SIZE, GIF_DPI = 10.0, 4.0, (4.0, 3.4), 64


def figure_animations(writer: FigureWriter, fig4_curve: SelfMotionCurve, unstable: ChosenPoint,
                      runs: Mapping[tuple[str, str, str], SimulationResult], settings: PaperSettings) -> dict[str, str]:
    """``selfmotion_x2.gif``: the arm along the x = 2.00 m self-motion (one lap, from A); ``fig7_divergence.gif``:
    the Fig. 7 run of :func:`divergence_run`, in its own timing."""
    direction, scheme = divergence_run(unstable, runs, settings)
    result = runs[("F", direction, scheme)]
    stem = f"selfmotion_x{settings.highlight_target:g}".replace(".", "_")
    return {
        "self_motion": writer.animation(fig4_curve.arm, fig4_curve.q, f"{stem}.gif",
                                        title=f"x = {settings.highlight_target:.2f} m self-motion"),
        "divergence": writer.animation(fig4_curve.arm, result.q, "fig7_divergence.gif", times=result.t,
                                       title=f"Fig. 7: {scheme}, {direction}u"),
    }
