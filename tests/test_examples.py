"""Every script in examples/ runs and does what its docstring promises: the files it writes are there and
readable, and the numbers it prints are in the ranges the docstring (or the paper) states."""

import re
import runpy
import sys
from pathlib import Path

import numpy as np
import pytest

EXAMPLES = sorted((Path(__file__).resolve().parent.parent / "examples").glob("*.py"))
PNG = b"\x89PNG\r\n\x1a\n"


def _run(name: str, folder: Path, capsys, monkeypatch) -> tuple[str, dict]:
    script = next(p for p in EXAMPLES if p.stem == name)
    monkeypatch.setattr(sys, "argv", [str(script), str(folder)])
    namespace = runpy.run_path(str(script), run_name="__main__")
    out = capsys.readouterr().out
    assert "nan" not in out.lower().split()
    return out, namespace


def _png(path: Path) -> None:
    assert path.read_bytes()[:8] == PNG, f"{path.name} is not a PNG"
    assert path.stat().st_size > 5000, f"{path.name} is nearly empty"


def _numbers(pattern: str, text: str) -> list[tuple[float, ...]]:
    found = [tuple(float(v) for v in match) if isinstance(match, tuple) else (float(match),)
             for match in re.findall(pattern, text)]
    assert found, f"no line matches {pattern!r} in:\n{text}"
    return found


def test_every_example_has_a_check_here():
    checked = {name[len("test_"):] for name in globals() if name.startswith("test_") and name != "test_every_example_has_a_check_here"}
    assert {p.stem for p in EXAMPLES} <= checked, "add a test_<example> that checks what the new example promises"


@pytest.mark.slow
def test_compare_schemes(tmp_path, capsys, monkeypatch):
    out, _ = _run("compare_schemes", tmp_path, capsys, monkeypatch)
    lines = {(direction, scheme): line for direction, block in re.findall(r"moving ([+-]) at 1 rad/s\n((?:  .*\n)+)", out)
             for line in block.splitlines() for scheme in [line.split()[0]]}
    def final_speed(direction: str, scheme: str) -> float:
        return float(re.search(r"speed +([-\d.]+) rad/s", lines[(direction, scheme)]).group(1))

    # from F torque minimization diverges one way (README, the paper's Fig. 7): faster than the start's 1 rad/s
    assert max(final_speed(d, "torque-min") for d in "+-") > 1.05
    for direction in "+-":
        assert final_speed(direction, "pseudoinverse") == pytest.approx(1.0, abs=2e-3)  # it keeps |qd| (12)
        assert final_speed(direction, "stabilized") <= 1.0  # the paper's fix never speeds it up
        assert final_speed(direction, "null-space-damping") < 0.1  # damped out in 4 s
        for scheme in ("pseudoinverse", "torque-min", "stabilized", "null-space-damping"):
            line = lines[(direction, scheme)]
            assert float(re.search(r"tip error ([-\d.e+]+)", line).group(1)) < 1e-6, line  # the tip held


@pytest.mark.slow
def test_elbow_drift(tmp_path, capsys, monkeypatch):
    pytest.importorskip("mujoco")
    out, _ = _run("elbow_drift", tmp_path, capsys, monkeypatch)
    rows = _numbers(r"MuJoCo ([\d.e+-]+) rad/s, speed law ([\d.e+-]+) rad/s", out)
    assert len(rows) == 3
    (none, law_none), (little, law_little), (enough, law_enough) = rows
    # no damping: it keeps going; a little: slower; enough: it stops (well below the start's 0.1 rad/s)
    assert none > little > enough and none > 0.05 and enough < 0.01
    for simulated, predicted in rows:  # the speed law predicts the MuJoCo speed
        assert predicted == pytest.approx(simulated, rel=0.1, abs=2e-3)
    _png(tmp_path / "elbow_drift.png")


@pytest.mark.slow
def test_fastest_self_motion(tmp_path, capsys, monkeypatch):
    out, namespace = _run("fastest_self_motion", tmp_path, capsys, monkeypatch)
    for ratio in _numbers(r"largest \|value\| / limit: torque ([\d.]+)", out):
        assert 0.99 <= ratio[0] <= 1.0 + 1e-3  # time-optimal: a limit is active, none is passed
    for motion in (namespace["swing"], namespace["half"]):
        assert motion.duration > 0 and motion.baselines.constant_speed_duration >= motion.duration  # nothing beats the optimum
        assert motion.max_task_error < 1e-6
    _png(tmp_path / "fastest_paper.png")
    _png(tmp_path / "fastest_panda.png")


@pytest.mark.slow
def test_panda_atlas(tmp_path, capsys, monkeypatch):
    out, namespace = _run("panda_atlas", tmp_path, capsys, monkeypatch)
    result, table = namespace["result"], namespace["table"]
    assert len(result) == 36 and sum(result.status_counts().values()) == 36
    ok = table["status"] == "ok"
    assert ok.sum() >= 10, result.status_counts()  # most of the slice is reachable tool-down
    assert np.all(table["max_speed"][ok] > 0) and np.all(table["max_speed"][ok] <= table["max_speed_median"][ok])
    assert f"map written to {tmp_path / 'panda_atlas.png'}" in out
    _png(tmp_path / "panda_atlas.png")


@pytest.mark.slow
def test_panda_self_motion(tmp_path, capsys, monkeypatch):
    out, namespace = _run("panda_self_motion", tmp_path, capsys, monkeypatch)
    k = namespace["k"]
    assert "n = 7, task m = 6, redundancy r = 1" in out
    assert f"slows travel along '{k.slowed_direction}'" in out and k.slowed_direction in "+-"
    speeds = k.max_speed
    assert 0 < speeds.overall == min(speeds.torque, speeds.velocity)  # "the smaller of the two"


@pytest.mark.slow
def test_planar4_redundancy_two(tmp_path, capsys, monkeypatch):
    out, namespace = _run("planar4_redundancy_two", tmp_path, capsys, monkeypatch)
    worst, rates, run = namespace["worst"], namespace["rates"], namespace["run"]
    assert "n = 4, m = 2, r = 2" in out
    # the dense check finds the optimizer's maximum, and the odd form its mirror: min = -max
    assert rates.max() == pytest.approx(worst.rate, rel=1e-4, abs=1e-6)
    assert rates.min() == pytest.approx(-worst.rate, rel=1e-4, abs=1e-6)
    # along a* torque minimization speeds the self-motion up at d|s|/dt = rate s^2 (s = 1 rad/s at the start)
    dt = run.t[1] - run.t[0]
    assert worst.rate > 0 and (run.speed[1] - run.speed[0]) / dt == pytest.approx(worst.rate, rel=2e-2)


@pytest.mark.slow
def test_reproduce_fig4(tmp_path, capsys, monkeypatch):
    out, namespace = _run("reproduce_fig4", tmp_path, capsys, monkeypatch)
    curve, torque, inertial = namespace["curve"], namespace["torque"], namespace["inertial"]
    assert "closed: True" in out and curve.max_task_error < 1e-9
    assert [mark.label for mark in curve.curvature_extrema[:4]] == ["A", "B", "C", "D"]  # the paper's A..D
    low, high = _numbers(r"torque at 1 rad/s: ([\d.]+) \.\. ([\d.]+) N m", out)[0]
    assert 0 < low < high and high < inertial.max()  # "Coriolis terms partly cancel it"
    assert high == pytest.approx(torque.max(), abs=1e-3)
    _png(tmp_path / "fig4.png")
