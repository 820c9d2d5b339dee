"""Figures: angle wrapping and view geometry (against Matplotlib's own projection), label placement,
and the figure builders of Figs. 2-7 on small inputs (axes, labels, markers, legends)."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from hypothesis import given  # noqa: E402
from hypothesis import strategies as st  # noqa: E402
from mpl_toolkits.mplot3d import proj3d  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Line3DCollection  # noqa: E402

from selfmotion import trace  # noqa: E402
from selfmotion.errors import InvalidInputError  # noqa: E402
from selfmotion.plotting.curve import plot_curve_kinetics  # noqa: E402
from selfmotion.plotting.joint_curves import (  # noqa: E402
    VIEW_321, direction_segments, merge_runs, plot_curve_family, plot_torque_reducing_direction,
)
from selfmotion.plotting.joint_view import (  # noqa: E402
    FamilyMember, PointMark, degrees_per_point, display_segments, face_images, joint_space_axes, view_angles,
    view_plane_coordinates, wrap_degrees,
)
from selfmotion.plotting.labels import place_labels, text_size  # noqa: E402
from selfmotion.plotting.simulation import SCHEME_STYLES, _tick_label, plot_simulation_comparison  # noqa: E402
from selfmotion.robots.planar import paper_arm  # noqa: E402
from selfmotion.simulation.run import initial_self_motion, simulate  # noqa: E402

ARM = paper_arm()


@pytest.fixture(autouse=True)
def close_figures():
    yield
    plt.close("all")


@pytest.fixture(scope="module")
def small_family():
    """Two short curves and the full-reach point (fast to trace)."""
    return {x: trace(ARM, target=[x, 0.0]) for x in (2.5, 2.75, 3.0)}


# -- wrapping ---------------------------------------------------------------------


@given(st.lists(st.floats(-50.0, 50.0), min_size=3, max_size=3))
def test_wrapped_degrees_are_in_range_and_the_same_angle(q):
    wrapped = wrap_degrees(q)
    assert np.all(wrapped > -180.0) and np.all(wrapped <= 180.0 + 1e-9)
    # Same angle: the difference is a whole number of turns.
    turns = (np.degrees(q) - wrapped) / 360.0
    np.testing.assert_allclose(turns, np.round(turns), atol=1e-9)


def test_minus_180_is_shown_at_plus_180_even_with_round_off():
    wrapped = wrap_degrees(np.radians([-180.0, 180.0, 540.0]) + np.array([-1e-12, 1e-12, 0.0]))
    np.testing.assert_allclose(wrapped, [180.0, 180.0, 180.0], atol=1e-6)


def test_a_curve_that_wraps_is_cut_at_the_jump_and_nowhere_else():
    # q1 runs from 170 to 190 deg (continuous), the others stay inside.
    q = np.radians(np.column_stack([np.linspace(170.0, 190.0, 21), np.full(21, 10.0), np.full(21, -20.0)]))
    pieces = display_segments(q)
    assert len(pieces) == 2
    assert sum(len(p) for p in pieces) == 21
    for piece in pieces:
        assert np.all(np.abs(np.diff(piece, axis=0)) < 180.0)
    assert pieces[0][-1, 0] == pytest.approx(180.0) and pieces[1][0, 0] == pytest.approx(-179.0)


def test_points_on_a_180_degree_face_are_drawn_on_both_copies_of_the_face():
    images = face_images([0.0, 180.0, 180.0])
    assert sorted(map(tuple, np.round(images, 6))) == sorted(
        [(0.0, 180.0, 180.0), (0.0, -180.0, 180.0), (0.0, 180.0, -180.0), (0.0, -180.0, -180.0)])
    # A straight piece along a face (x = 1 m: q1 = 0, q3 = 180 deg) is duplicated once.
    line = np.radians(np.column_stack([np.zeros(5), np.linspace(-90, 90, 5), np.full(5, -180.0)]))
    pieces = display_segments(line)
    assert len(pieces) == 2 and {float(p[0, 2]) for p in pieces} == {180.0, -180.0}


# -- views ------------------------------------------------------------------------


def test_view_321_has_the_papers_line_of_sight():
    view = view_angles(VIEW_321)
    assert view.elev == pytest.approx(np.degrees(np.arcsin(1.0 / np.sqrt(14.0))))
    assert view.azim == pytest.approx(np.degrees(np.arctan2(2.0, 3.0)))
    basis = np.array([view.right, view.up, view.direction])
    np.testing.assert_allclose(basis @ basis.T, np.eye(3), atol=1e-12)
    np.testing.assert_allclose(view.direction, np.array([3.0, 2.0, 1.0]) / np.sqrt(14.0))


def test_view_basis_matches_matplotlibs_projection():
    """Screen right/up computed here agree with where Matplotlib draws the points; the line of sight projects to a point."""
    view = view_angles((1.0, -0.7, 0.4))
    figure = plt.figure(figsize=(5, 5))
    axes = joint_space_axes(figure, view)
    axes.apply_aspect()

    def screen(point):
        x, y, _ = proj3d.proj_transform(*point, axes.get_proj())
        return axes.transData.transform((x, y))

    origin = screen(np.zeros(3))
    right = screen(100 * view.right) - origin
    up = screen(100 * view.up) - origin
    along = screen(100 * view.direction) - origin
    assert right[0] > 0 and abs(right[1]) < 1e-6 * abs(right[0])
    assert up[1] > 0 and abs(up[0]) < 1e-6 * abs(up[1])
    assert np.linalg.norm(along) < 1e-6 * np.linalg.norm(right)
    assert np.linalg.norm(right) == pytest.approx(np.linalg.norm(up), rel=1e-6)  # orthographic, equal aspect
    points = np.array([[30.0, -40.0, 50.0], [-10.0, 20.0, 80.0]])
    projected = view_plane_coordinates(points, view)
    pixels = np.array([screen(p) - origin for p in points])
    np.testing.assert_allclose(pixels / np.linalg.norm(right) * 100.0, projected, rtol=1e-6, atol=1e-6)
    assert degrees_per_point(axes, view) == pytest.approx(100.0 / (np.linalg.norm(right) * 72.0 / figure.dpi))


def test_bad_view_direction_is_refused():
    with pytest.raises(InvalidInputError, match="non-zero 3-vector"):
        view_angles((0.0, 0.0, 0.0))


# -- labels -----------------------------------------------------------------------


def overlaps(positions, sizes):
    for i in range(len(positions)):
        for j in range(i + 1, len(positions)):
            need = 0.5 * (sizes[i] + sizes[j])
            if np.all(np.abs(positions[i] - positions[j]) < need - 1e-9):
                return True
    return False


def test_labels_of_a_dense_cluster_do_not_overlap_and_sit_off_their_points():
    rng = np.random.default_rng(3)
    anchors = rng.uniform(-20.0, 20.0, size=(12, 2))
    sizes = np.tile([6.0, 3.0], (12, 1))
    placed = place_labels(anchors, sizes, distance=2.0)
    assert placed.shape == (12, 2)
    assert not overlaps(placed, sizes)
    # Every label's box clears its own point by at least the gap (Euclidean distance from point to box).
    clearance = np.linalg.norm(np.maximum(np.abs(placed - anchors) - 0.5 * sizes, 0.0), axis=1)
    assert np.all(clearance >= 2.0 - 1e-9)


def test_an_isolated_label_goes_straight_outward():
    placed = place_labels(np.array([[10.0, 0.0]]), np.array([[4.0, 2.0]]), distance=1.0)
    np.testing.assert_allclose(placed[0], [10.0 + 1.0 + 2.0, 0.0])


def test_text_size_grows_with_length_and_font():
    longer, short = text_size("F12", 8), text_size("F1", 8)
    assert longer[0] > short[0] and longer[1] == short[1]
    assert np.all(text_size("F1", 10) > short)


# -- joint-space figures ------------------------------------------------------------


def text_of(axes):
    return [t.get_text() for t in axes.texts]


def test_curve_family_figure_has_ortho_view_axes_labels_and_marks(small_family):
    members = [FamilyMember(f"x = {x:.2f} m", [c], color="C0") for x, c in small_family.items()]
    curve = small_family[2.5]
    marks = [PointMark(m.label, m.q, m.kind) for m in curve.curvature_extrema]
    figure = plot_curve_family(members, direction=VIEW_321, marks=marks, title="family")
    axes = figure.axes[0]
    assert axes.name == "3d" and not axes.axison
    assert axes.elev == pytest.approx(view_angles(VIEW_321).elev) and axes.azim == pytest.approx(view_angles(VIEW_321).azim)
    assert axes._focal_length == np.inf  # orthographic ("parallel projection")
    labels = text_of(axes)
    for name in ("$\\theta_1$", "$\\theta_2$", "$\\theta_3$"):
        assert name in labels
    assert {m.label for m in curve.curvature_extrema} <= set(labels)
    legend = [t.get_text() for t in axes.get_legend().get_texts()]
    assert "x = 2.50 m" in legend and "x = 3.00 m" in legend and "curvature maximum" in legend
    # Joint axes are 90 deg long.
    quivers = [c for c in axes.collections if type(c).__name__ == "Line3DCollection" and len(c._segments3d) >= 1]
    lengths = [np.linalg.norm(np.subtract(*np.asarray(c._segments3d[0])[:2])) for c in quivers[:3]]
    np.testing.assert_allclose(lengths, 90.0, rtol=1e-9)
    assert figure._suptitle.get_text() == "family"


def test_single_point_curve_is_drawn_as_a_dot_at_the_origin(small_family):
    figure = plot_curve_family([FamilyMember("x = 3.00 m", [small_family[3.0]])], legend=False, note=None)
    offsets = [np.asarray(c._offsets3d).ravel() for c in figure.axes[0].collections if hasattr(c, "_offsets3d")]
    assert any(np.allclose(o, 0.0, atol=1e-3) for o in offsets)


def test_marks_on_a_face_get_a_label_at_every_copy(small_family):
    singular = PointMark("S2", np.radians([0.0, 180.0, 180.0]), "singular")
    figure = plot_curve_family([FamilyMember("x = 2.50 m", [small_family[2.5]])], marks=[singular])
    assert text_of(figure.axes[0]).count("S2") == 4


def test_unknown_mark_kind_is_refused(small_family):
    with pytest.raises(InvalidInputError, match="unknown mark kind"):
        plot_curve_family([FamilyMember("x", [small_family[2.5]])], marks=[PointMark("Z", np.zeros(3), "zebra")])


def test_direction_segments_follow_the_sign_of_k(small_family):
    curve = small_family[2.5]
    segments, toward_plus = direction_segments(curve)
    assert len(segments) == curve.samples - 1
    k = curve.kinetics.speed_decay_rate
    expected = 0.5 * (k[1:] + k[:-1]) < 0
    assert toward_plus == list(expected)
    lines, kinds = merge_runs(segments, toward_plus)
    changes = int(np.count_nonzero(np.diff(expected.astype(int))))
    assert len(lines) == changes + 1 and sum(len(line) - 1 for line in lines) == len(segments)
    assert all(a != b for a, b in zip(kinds, kinds[1:]))


def test_torque_direction_figure_colours_both_ways_and_labels_e_and_f(small_family):
    curves = [small_family[2.5], small_family[3.0]]
    marks = [PointMark(m.label, m.q, m.kind) for m in curves[0].stable_points + curves[0].unstable_points]
    assert marks, "the x = 2.50 m curve has E and F points"
    figure = plot_torque_reducing_direction(curves, marks=marks)
    axes = figure.axes[0]
    collections = [c for c in axes.collections if isinstance(c, Line3DCollection) and c.get_linewidth()[0] == 1.6]
    colours = {tuple(np.round(rgba, 3)) for c in collections for rgba in c.get_colors()}
    assert len(colours) == 2
    assert {m.label for m in marks} <= set(text_of(axes))
    legend = [t.get_text() for t in figure.legends[0].get_texts()]
    assert any("+u" in t and "k<0" in t for t in legend) and any("-u" in t and "k>0" in t for t in legend)
    assert any(t.startswith("E:") for t in legend) and any(t.startswith("F:") for t in legend)


# -- Fig. 4 -------------------------------------------------------------------------


def test_curve_kinetics_panels_mark_the_extremes(small_family):
    curve = small_family[2.5]
    figure = plot_curve_kinetics(curve, 1.0)
    axes = figure.axes
    assert len(axes) == 3
    assert "acceleration" in axes[0].get_ylabel() and "inertial" in axes[1].get_ylabel() and "total" in axes[2].get_ylabel()
    assert {m.label for m in curve.curvature_extrema} == {t.get_text() for t in axes[0].texts}
    np.testing.assert_allclose(axes[0].lines[0].get_ydata(), np.linalg.norm(curve.kinetics.curvature, axis=1))
    # The total-torque panel repeats the inertial torque for comparison.
    np.testing.assert_allclose(axes[2].lines[0].get_ydata(), axes[1].lines[0].get_ydata())
    assert [t.get_text() for t in axes[2].get_legend().get_texts()] == ["inertial part alone"]


# -- Figs. 6 and 7 --------------------------------------------------------------------


@pytest.fixture(scope="module")
def short_runs():
    """Half a second from a configuration where torque minimization speeds "+" up (k < 0), and a forced divergence."""
    q0 = np.radians([-60.0, 120.0, -60.0])  # tip at (2, 0), k < 0 (see tests/simulation/test_run.py)
    runs = {}
    for direction in ("+", "-"):
        qd0 = initial_self_motion(ARM, q0, 1.0, direction)
        runs[direction] = {scheme: simulate(ARM, q0, qd0, scheme=scheme, duration=0.5, samples=26)
                           for scheme in ("pseudoinverse", "torque-min")}
    qd0 = initial_self_motion(ARM, q0, 1.0, "+")
    runs["+"]["torque-min"] = simulate(ARM, q0, qd0, scheme="torque-min", duration=3.0, samples=31, speed_cap=1.2)
    return runs


def test_simulation_figure_is_a_2x2_grid_with_norms_against_time(short_runs):
    figure = plot_simulation_comparison(short_runs, title="runs", log_scale=False)
    axes = figure.axes
    assert len(axes) == 4
    assert "velocity" in axes[0].get_ylabel() and "torque" in axes[2].get_ylabel()
    assert axes[2].get_xlabel() == "time (s)" and axes[3].get_xlabel() == "time (s)"
    assert "+u" in axes[0].get_title() and "-u" in axes[1].get_title()
    legend = [t.get_text() for t in figure.legends[0].get_texts()]
    assert legend == [SCHEME_STYLES["pseudoinverse"]["label"], SCHEME_STYLES["torque-min"]["label"]]
    pinv = short_runs["-"]["pseudoinverse"]
    np.testing.assert_allclose(axes[1].lines[0].get_ydata(), pinv.speed)
    np.testing.assert_allclose(axes[3].lines[0].get_ydata(), pinv.torque_norm)


def test_a_diverged_run_is_marked_where_it_stopped(short_runs):
    diverged = short_runs["+"]["torque-min"]
    assert diverged.diverged and diverged.final_time < 3.0
    figure = plot_simulation_comparison(short_runs, log_scale=False)
    speed_axes = figure.axes[0]
    crosses = [line for line in speed_axes.lines if line.get_marker() == "X"]
    assert len(crosses) == 1 and crosses[0].get_xdata()[0] == pytest.approx(diverged.final_time)
    assert any("diverged" in t.get_text() and f"{diverged.final_time:.2f}" in t.get_text() for t in speed_axes.texts)


def test_log_scale_is_chosen_for_a_wide_range_and_an_inset_zooms_on_the_start(short_runs):
    figure = plot_simulation_comparison(short_runs, log_scale=True, inset_until=0.2)
    assert figure.axes[0].get_yscale() == "log" and figure.axes[2].get_yscale() == "log"
    insets = [child for child in figure.axes[2].child_axes]
    assert len(insets) == 1 and insets[0].get_xlim() == pytest.approx((0.0, 0.2))
    assert plot_simulation_comparison(short_runs, log_scale="auto").axes[0].get_yscale() == "linear"


def test_empty_runs_are_refused():
    with pytest.raises(InvalidInputError):
        plot_simulation_comparison({})


@pytest.mark.parametrize("value, text", [(1.0, "1"), (0.2, "0.2"), (100.0, "100"), (1e5, "$10^{5}$"), (1e-4, "$10^{-4}$")])
def test_log_tick_labels_are_plain_numbers_or_powers_of_ten(value, text):
    assert _tick_label(value) == text
