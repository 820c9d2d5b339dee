"""``selfmotion paper`` end to end: every promised file, the report's keys and values, and checks of
its numbers against independent computations (closed-form kinematics, geometry of the CSV samples,
the speed law vs. the simulator). The whole reproduction runs once per module (about 15-25 s)."""

from __future__ import annotations

import csv
import json
import xml.etree.ElementTree as ElementTree

import numpy as np
import pytest

from selfmotion import trace, trace_all
from selfmotion.cli import build_parser, main
from selfmotion.pointwise import kinetics
from selfmotion.paper import PaperSettings, distinct_singular_points, rolled_curve
from selfmotion.robots.planar import paper_arm

ARM = paper_arm()
SETTINGS = PaperSettings()
FIGURES = ("fig2", "fig3", "fig4", "fig5", "fig6", "fig7")
WITH_POINTS = ("fig2", "fig3", "fig5")
SCHEMES = ("pseudoinverse", "torque-min", "stabilized")
ANIMATIONS = ("selfmotion_x2.gif", "fig7_divergence.gif")


@pytest.fixture(scope="module")
def output(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper")
    code = main(["paper", "--out", str(out), "--no-progress"])
    assert code == 0
    return out


@pytest.fixture(scope="module")
def report(output):
    return json.loads((output / "report.json").read_text())


def read_csv(path):
    with open(path, newline="") as stream:
        return list(csv.DictReader(stream))


def tip(q):
    """Forward kinematics of three 1 m links, written out here."""
    angles = np.cumsum(q, axis=-1)
    return np.stack([np.cos(angles).sum(axis=-1), np.sin(angles).sum(axis=-1)], axis=-1)


def jacobian(q):
    angles = np.cumsum(q)
    return np.array([[-np.sin(angles[i:]).sum() for i in range(3)], [np.cos(angles[i:]).sum() for i in range(3)]])


# -- files ---------------------------------------------------------------------------


@pytest.mark.slow
def test_every_promised_file_exists_and_is_not_empty(output, report):
    expected = {f"{name}.{suffix}" for name in FIGURES for suffix in ("png", "svg", "csv")}
    expected |= {f"{name}_points.csv" for name in WITH_POINTS} | {"report.md", "report.json", "report.html"}
    expected |= set(ANIMATIONS)
    for name in expected:
        assert (output / name).stat().st_size > 0, name
    assert set(report["files"]) == expected
    assert not list(output.glob(".*.part"))  # atomic writes leave no temporaries


@pytest.mark.slow
def test_interactive_report_is_self_contained_and_has_every_figure(output):
    page = (output / "report.html").read_text()
    assert "<script src=" not in page  # plotly.js is inside the page
    for text in ("Fig. 4", "Fig. 6: from E", "Fig. 7: from F", "S1", "x = 2.00 m"):
        assert text in page, text


@pytest.mark.slow
def test_animations_are_small_gifs_of_the_two_motions(output, report):
    from PIL import Image

    from selfmotion.paper.figures import GIF_DURATION, GIF_FPS

    assert report["figures"]["animations"] == {"self_motion": ANIMATIONS[0], "divergence": ANIMATIONS[1]}
    for name in ANIMATIONS:
        assert (output / name).stat().st_size < 400_000, name
        with Image.open(output / name) as image:
            assert image.n_frames == round(GIF_FPS * GIF_DURATION)
            assert image.width <= 400


@pytest.mark.slow
def test_interactive_report_animates_the_self_motion_and_the_divergence(output):
    page = (output / "report.html").read_text()
    assert page.count("selfmotionRobotView.mount(") == 2
    assert "The x = 2.00 m self-motion" in page and "Fig. 7: torque-min from F" in page


@pytest.mark.slow
def test_images_are_real_png_and_svg(output):
    for name in FIGURES:
        assert (output / f"{name}.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        root = ElementTree.parse(output / f"{name}.svg").getroot()
        assert root.tag.endswith("svg")


@pytest.mark.slow
def test_report_json_has_the_promised_keys(report):
    for key in ("paper", "arm", "settings", "curves", "singular_configurations", "landmarks", "simulations",
                "claims", "figures", "files", "elapsed_seconds"):
        assert key in report, key
    assert set(report["figures"]) >= set(FIGURES)
    for name in FIGURES:
        assert report["figures"][name]["png"] == f"{name}.png"
    assert 0 < report["elapsed_seconds"] < 120


@pytest.mark.slow
def test_report_md_names_every_figure_and_the_start_points(output, report):
    text = (output / "report.md").read_text()
    for name in FIGURES:
        assert f"`{name}.png`" in text
    sims = report["simulations"]
    assert f"**{sims['stable_point']['label']}**" in text and f"**{sims['unstable_point']['label']}**" in text
    # Every claim appears with its verdict; pipes inside cells are escaped, so every table row keeps its columns.
    for claim in report["claims"]:
        assert f"**{claim['verdict']}**" in text
    claim_rows = [line for line in text.splitlines() if line.startswith("| Fig.")]
    assert len(claim_rows) == len(report["claims"])
    for row in claim_rows:
        assert row.replace("\\|", "").count("|") == 5


def test_default_output_folder_is_documented_and_unwritable_folders_fail_fast(tmp_path, capsys):
    args = build_parser().parse_args(["paper"])
    assert args.out == "paper-output"
    blocker = tmp_path / "file"
    blocker.write_text("x")
    assert main(["paper", "--out", str(blocker / "sub"), "--no-progress"]) == 2
    assert "cannot create the output folder" in capsys.readouterr().err


# -- curves ---------------------------------------------------------------------------


def curve_entries(report, x):
    return [c for c in report["curves"] if abs(c["target_x"] - x) < 1e-9]


@pytest.mark.slow
def test_the_family_closes_and_full_reach_is_a_point(report):
    for x in SETTINGS.targets:
        entries = curve_entries(report, x)
        assert len(entries) == 1
        assert entries[0]["closed"]
    point = curve_entries(report, 3.0)[0]
    assert point["single_point"] and point["length"] == 0.0
    x2 = curve_entries(report, 2.0)[0]
    assert x2["length"] > 10.0 and x2["stable_points"] and x2["unstable_points"]
    factors = x2["lap_speed_factors"]
    assert factors["+"] * factors["-"] == pytest.approx(1.0)
    assert factors["+"] == pytest.approx(np.exp(-x2["loop_integral"]))
    for entry in report["curves"]:
        for mark in entry.get("stable_points", []) + entry.get("unstable_points", []):
            np.testing.assert_allclose(tip(np.array(mark["q"])), [entry["target_x"], 0.0], atol=1e-9)


@pytest.mark.slow
def test_the_x_1_curves_meet_at_three_singular_configurations(report):
    assert len(curve_entries(report, 1.0)) == 3
    singular = report["singular_configurations"]
    assert [s["label"] for s in singular] == ["S1", "S2", "S3"]
    for s in singular:
        q = np.array(s["q"])
        np.testing.assert_allclose(tip(q), [1.0, 0.0], atol=1e-9)
        assert np.linalg.svd(jacobian(q), compute_uv=False)[-1] < 1e-6
    # All three links collinear: (0, 0, 180), (0, 180, 180), (180, 180, 0) deg, in some order.
    got = sorted(tuple(np.round(np.abs(s["q_deg"]), 3)) for s in singular)
    assert got == [(0.0, 0.0, 180.0), (0.0, 180.0, 180.0), (180.0, 180.0, 0.0)]


@pytest.mark.slow
def test_landmarks_a_to_d_have_consistent_geometry_and_torques(report):
    marks = {m["label"]: m for m in report["landmarks"]}
    assert {"A", "B", "C", "D"} <= set(marks)
    assert marks["A"]["arc_from_A"] == pytest.approx(0.0, abs=1e-12)
    assert marks["A"]["kind"] == "curvature-max"
    for m in marks.values():
        assert m["radius_of_curvature"] == pytest.approx(1.0 / m["curvature"])
        np.testing.assert_allclose(tip(np.array(m["q"])), [2.0, 0.0], atol=1e-9)
    maxima = [m["curvature"] for m in marks.values() if m["kind"] == "curvature-max"]
    minima = [m["curvature"] for m in marks.values() if m["kind"] == "curvature-min"]
    assert min(maxima) > max(minima)


@pytest.mark.slow
def test_fig4_csv_starts_at_a_and_its_acceleration_is_the_curvature_of_its_samples(output, report):
    rows = read_csv(output / "fig4.csv")
    arc = np.array([float(r["arc_from_A"]) for r in rows])
    q = np.array([[float(r[f"q{i}"]) for i in (1, 2, 3)] for r in rows])
    acceleration = np.array([float(r["acceleration_norm"]) for r in rows])
    length = curve_entries(report, 2.0)[0]["length"]
    assert abs(arc[0]) < 0.05 and arc[-1] - arc[0] == pytest.approx(length)
    np.testing.assert_allclose(tip(q), np.tile([2.0, 0.0], (len(q), 1)), atol=1e-9)
    # Independent: |d^2 q / dsigma^2| of a periodic spline through the CSV samples (a closed curve).
    from scipy.interpolate import CubicSpline

    spline = CubicSpline(arc, q, bc_type="periodic")
    geometric = np.linalg.norm(spline(arc, 2), axis=1)
    assert np.max(np.abs(geometric - acceleration)) < 1e-2 * np.max(acceleration)
    # A is a maximum of the acceleration norm.
    assert acceleration[0] == pytest.approx(np.max(acceleration), rel=1e-3)


@pytest.mark.slow
def test_fig2_csv_holds_wrapped_angles_of_the_same_configurations(output):
    rows = read_csv(output / "fig2.csv")
    q = np.array([[float(r[f"q{i}"]) for i in (1, 2, 3)] for r in rows])
    wrapped = np.array([[float(r[f"q_deg_wrapped_{i}"]) for i in (1, 2, 3)] for r in rows])
    assert np.all(wrapped > -180.0) and np.all(wrapped <= 180.0 + 1e-6)
    turns = (np.degrees(q) - wrapped) / 360.0
    np.testing.assert_allclose(turns, np.round(turns), atol=1e-6)
    targets = np.array([float(r["target_x"]) for r in rows])
    np.testing.assert_allclose(tip(q)[:, 0], targets, atol=1e-8)
    assert set(np.round(targets, 2)) == set(SETTINGS.targets) | {1.0}


@pytest.mark.slow
def test_fig5_points_are_every_e_and_f_of_the_report(output, report):
    points = read_csv(output / "fig5_points.csv")
    listed = {(round(float(p["target_x"]), 2), p["label"]) for p in points}
    expected = {(round(c["target_x"], 2), m["label"]) for c in report["curves"] if c["target_x"] in SETTINGS.targets
                for m in c.get("stable_points", []) + c.get("unstable_points", [])}
    assert listed == expected and len(expected) > 10


# -- simulations -------------------------------------------------------------------------


def runs(report, point):
    return {(o["direction"], o["scheme"]): o for o in report["simulations"]["runs"] if o["point"] == point}


@pytest.mark.slow
def test_twelve_runs_from_an_e_and_an_f_of_the_x2_curve(report):
    sims = report["simulations"]
    assert len(sims["runs"]) == 12
    x2 = curve_entries(report, 2.0)[0]
    e, f = sims["stable_point"], sims["unstable_point"]
    assert e["label"] in {m["label"] for m in x2["stable_points"]}
    assert f["label"] in {m["label"] for m in x2["unstable_points"]}
    # The rule: the E with the largest score, the F with the smallest (earliest divergence).
    assert e["scores"][e["label"]] is None or e["scores"][e["label"]] == max(v for v in e["scores"].values() if v is not None)
    assert f["scores"][f["label"]] == min(v for v in f["scores"].values() if v is not None)
    for o in sims["runs"]:
        assert o["initial_speed"] == pytest.approx(SETTINGS.speed, rel=1e-9)
        assert o["max_task_error"] < 1e-5


@pytest.mark.slow
def test_pseudoinverse_keeps_the_speed_and_torque_min_shapes_it_as_the_paper_says(report):
    e, f = runs(report, "E"), runs(report, "F")
    for d in ("+", "-"):
        for table in (e, f):
            assert table[(d, "pseudoinverse")]["status"] == "completed"
            assert table[(d, "pseudoinverse")]["final_speed"] == pytest.approx(1.0, abs=1e-5)
        # At E torque minimization slows the self-motion down in both directions...
        assert e[(d, "torque-min")]["final_speed"] < 1.0
        assert e[(d, "torque-min")]["peak_speed"] <= 1.0 + 1e-6
        # ... at F it speeds it up in both directions.
        assert f[(d, "torque-min")]["peak_speed"] > 1.5
        # The stabilized scheme never lets it grow.
        assert f[(d, "stabilized")]["peak_speed"] <= 1.0 + 1e-6
    final = {d: f[(d, "torque-min")]["final_speed"] for d in ("+", "-")}
    assert max(final.values()) > f[("+", "pseudoinverse")]["final_speed"]


@pytest.mark.slow
def test_the_diverging_run_stops_when_the_speed_law_says(report, output):
    f = report["simulations"]["unstable_point"]
    table = runs(report, "F")
    diverged = [o for o in table.values() if o["status"] == "diverged"]
    assert diverged, "torque minimization from F should diverge in one direction"
    for o in diverged:
        assert o["scheme"] == "torque-min"
        assert o["divergence_time"] == pytest.approx(f["predicted_divergence"][o["direction"]], rel=1e-3)
        assert o["final_speed"] == pytest.approx(SETTINGS.speed_cap, rel=1e-6)
    # The partial series is kept in the CSV, up to the stop.
    direction = f"{diverged[0]['direction']}u"
    rows = [r for r in read_csv(output / "fig7.csv") if r["scheme"] == "torque-min" and r["direction"] == direction]
    assert float(rows[-1]["t"]) == pytest.approx(diverged[0]["divergence_time"])


@pytest.mark.slow
def test_torque_min_speed_follows_the_speed_law(report):
    for o in report["simulations"]["runs"]:
        if o["scheme"] == "torque-min":
            assert o["final_speed"] == pytest.approx(o["speed_law_final_speed"], rel=1e-3)


@pytest.mark.slow
def test_simulation_csv_norms_match_their_columns(output):
    rows = read_csv(output / "fig6.csv")
    assert {(r["direction"], r["scheme"]) for r in rows} == {(d, s) for d in ("+u", "-u") for s in SCHEMES}
    torque = np.array([[float(r[f"tau{i}"]) for i in (1, 2, 3)] for r in rows])
    np.testing.assert_allclose(np.linalg.norm(torque, axis=1), [float(r["torque_norm"]) for r in rows], rtol=1e-9)
    q = np.array([[float(r[f"q{i}"]) for i in (1, 2, 3)] for r in rows])
    assert np.max(np.abs(tip(q) - tip(q[:1]))) < 1e-5  # the tip stays where it started


@pytest.mark.slow
def test_every_claim_has_a_verdict_and_evidence(report):
    figures = {c["figure"] for c in report["claims"]}
    assert {"Fig. 2", "Fig. 3", "Fig. 4", "Fig. 5", "Fig. 6", "Fig. 7"} <= figures
    for claim in report["claims"]:
        assert claim["verdict"] in {"supported", "partly supported", "contradicted"}
        assert claim["statement"] and claim["evidence"]


# -- helpers of the reproduction ------------------------------------------------------------


def test_rolled_curve_reorders_samples_without_changing_them():
    curve = trace(ARM, target=[2.5, 0.0])
    mark = curve.curvature_extrema[1]
    rolled = rolled_curve(curve, mark.arc_length)
    assert rolled.samples == curve.samples and rolled.length == curve.length
    assert abs(rolled.arc_length[0]) <= 0.5 * np.max(np.diff(curve.arc_length)) + 1e-12
    assert rolled.arc_length[-1] - rolled.arc_length[0] == pytest.approx(curve.length)
    assert np.all(np.diff(rolled.arc_length) > 0)
    labels = {m.label: m.arc_length for m in rolled.curvature_extrema}
    assert labels[mark.label] == pytest.approx(0.0, abs=1e-12)
    # Same configurations, and the kinetics fields still belong to their samples.
    for i in (0, 7, rolled.samples // 2, rolled.samples - 1):
        fresh = kinetics(ARM, rolled.q[i])
        np.testing.assert_allclose(rolled.kinetics.sustaining_torque[i], fresh.sustaining_torque, atol=1e-9)
        np.testing.assert_allclose(np.abs(rolled.kinetics.speed_decay_rate[i]), abs(fresh.speed_decay_rate), rtol=1e-9)
        assert np.min(np.linalg.norm(curve.q - rolled.q[i], axis=1)) < 1e-12
    # The speed-decay potential is re-based: its slope is still k.
    slope = np.gradient(rolled.speed_decay_potential, rolled.arc_length)
    assert np.max(np.abs(slope - rolled.kinetics.speed_decay_rate)[5:-5]) < 2e-2 * np.max(np.abs(slope))
    # Zero at the restart point, so at the first sample (within half a step of it) about k * offset.
    k_max = float(np.max(np.abs(rolled.kinetics.speed_decay_rate)))
    assert abs(rolled.speed_decay_potential[0]) <= 1.05 * k_max * abs(rolled.arc_length[0]) + 1e-9


def test_distinct_singular_points_deduplicate_modulo_two_pi():
    curves = trace_all(ARM, [1.0, 0.0])
    points = distinct_singular_points(curves, ARM.revolute)
    assert list(points) == ["S1", "S2", "S3"]
    again = distinct_singular_points(list(curves) * 2, ARM.revolute)
    assert all(np.allclose(points[k], again[k]) for k in points)


@pytest.mark.slow
def test_fig6_and_fig7_verdicts_hold_in_mujoco():
    """The torque-minimization runs re-run in MuJoCo (1 kHz, torque held): same verdicts (paper/mujoco_claims.py)."""
    from selfmotion.paper.mujoco_claims import claims_mujoco
    from selfmotion.paper.points import choose_stable_point, choose_unstable_point
    from selfmotion.simulation.run import initial_self_motion, simulate

    settings = PaperSettings(mujoco_control_rate=1000.0)
    curve = trace(ARM, target=[2.0, 0.0])
    curve = curve[0] if isinstance(curve, list) else curve
    stable = choose_stable_point(curve, 1.0, settings.stable_duration, settings.speed_cap)
    unstable = choose_unstable_point(curve, 1.0, settings)
    runs = {(role, d, "torque-min"): simulate(ARM, point.q, initial_self_motion(ARM, point.q, 1.0, d), "torque-min",
                                              point.duration, rtol=settings.rtol, atol=settings.rtol,
                                              speed_cap=settings.speed_cap, samples=11)
            for role, point in (("E", stable), ("F", unstable)) for d in ("+", "-")}
    claims = claims_mujoco(stable, unstable, runs, settings)
    assert [c.figure for c in claims] == ["Fig. 6", "Fig. 7"]
    assert all(c.verdict == "supported" for c in claims), claims
    assert "diverged at" in claims[1].evidence and "% in time" in claims[1].evidence


# -- outputs written whole ------------------------------------------------------------------


def test_out_must_be_a_folder_name_whose_parent_exists(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["paper", "--out", "", "--no-progress"]) == 2
    assert "--out is empty" in capsys.readouterr().err
    assert main(["paper", "--out", str(tmp_path / "missing" / "out"), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "does not exist (no parent folder is created)" in err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.slow
def test_an_interrupted_paper_leaves_the_folder_as_it_was(output, tmp_path, capsys, monkeypatch):
    import importlib
    import shutil

    module = importlib.import_module("selfmotion.paper.reproduction")  # the module, not the function it exports

    # A finished run's folder, with a file of the user's own.
    out = tmp_path / "paper"
    shutil.copytree(output, out)
    (out / "notes.txt").write_text("mine")
    before = {path.name: path.read_bytes() for path in out.iterdir()}

    def interrupted(*args, **kwargs):  # Ctrl-C after Figs. 2-4 were written
        raise KeyboardInterrupt

    monkeypatch.setattr(module, "figure_5", interrupted)
    assert main(["paper", "--out", str(out), "--no-progress"]) == 130
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"interrupted; {out} is unchanged" in err
    assert {path.name: path.read_bytes() for path in out.iterdir()} == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["paper"]  # no staging folder left
    # A new folder is not created at all.
    monkeypatch.setattr(module, "trace_family", interrupted)
    assert main(["paper", "--out", str(tmp_path / "new"), "--no-progress"]) == 130
    assert sorted(p.name for p in tmp_path.iterdir()) == ["paper"]


@pytest.mark.slow
def test_a_rerun_replaces_the_files_and_keeps_the_users_own(output, report, tmp_path):
    import shutil

    from selfmotion.paper import reproduce

    out = tmp_path / "paper"
    shutil.copytree(output, out)
    (out / "notes.txt").write_text("mine")
    (out / "fig2.csv").write_text("stale")
    result = reproduce(out, progress=False)
    assert (out / "notes.txt").read_text() == "mine"
    assert (out / "fig2.csv").read_bytes() == (output / "fig2.csv").read_bytes()
    assert all(path.parent == out and path.is_file() for path in result.files)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["paper"]
    # The figures are byte-reproducible: SVG and PNG as well as CSV.
    for name in ("fig2.svg", "fig2.png", "fig4.csv"):
        assert (out / name).read_bytes() == (output / name).read_bytes(), name
