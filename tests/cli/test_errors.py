"""The CLI's one-line error promise (docs/guarantees.md, "Errors and exit codes").

Every user mistake of issue 14 (item 5) and every computation refused up front
(item 6): exit status 2, exactly one line on stderr naming the problem, no
traceback, and no file or folder left behind (each case runs in an empty
folder that must stay empty).
"""

from __future__ import annotations

import csv
import os
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

from selfmotion.cli import main

Q3 = ["0.3", "-1.2", "1.5"]

NEGATIVE_MASS_URDF = """<robot name="r"><link name="base"/>
<link name="l1"><inertial><mass value="-1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>
<link name="l2"><inertial><mass value="-1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>
<joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
<limit lower="-3" upper="3" effort="10" velocity="1"/></joint>
<joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="1 0 0"/><axis xyz="0 0 1"/>
<limit lower="-3" upper="3" effort="10" velocity="1"/></joint></robot>"""


def _four_joint_urdf(effort: str = "10") -> str:
    """A spatial 4R chain (r = 1 for the 3D position task); ``effort="0"`` gives UrdfWarnings (no effort limits)."""
    axes = ["0 0 1", "0 1 0", "0 1 0", "1 0 0"]
    links = "".join(
        f'<link name="l{i}"><inertial><origin xyz="0.25 0 0"/><mass value="1"/>'
        f'<inertia ixx="0.01" iyy="0.02" izz="0.02" ixy="0" ixz="0" iyz="0"/></inertial></link>' for i in range(1, 5))
    joints = "".join(
        f'<joint name="j{i}" type="revolute"><parent link="{"base" if i == 1 else f"l{i - 1}"}"/><child link="l{i}"/>'
        f'<origin xyz="{0 if i == 1 else 0.5} 0 0"/><axis xyz="{axes[i - 1]}"/>'
        f'<limit lower="-3" upper="3" effort="{effort}" velocity="1"/></joint>' for i in range(1, 5))
    return f'<robot name="chain4"><link name="base"/>{links}{joints}</robot>'


def _cases() -> list[tuple[str, list[str], list[str], list[str]]]:
    """(id, argv, phrases the line must contain, phrases it must not contain); ``{tmp}`` is the run's folder."""
    return [
        # argparse: one line, the valid choices, no usage block
        ("q-not-a-number", ["kinetics", "--q", "abc"], ["--q", "invalid float value: 'abc'"], ["usage"]),
        ("scheme-unknown", ["simulate", "--q", *Q3, "--scheme", "foo"],
         ["invalid choice: 'foo'", "torque-min", "pseudoinverse"], ["usage"]),
        ("grid-not-a-number", ["atlas", "--grid", "abc", "--out", "{tmp}/out"], ["--grid", "invalid int value"], ["usage"]),
        ("command-unknown", ["kinetix"], ["invalid choice", "kinetics", "simulate"], ["usage"]),
        ("option-unknown", ["kinetics", "--q", *Q3, "--csv", "x.csv"], ["unrecognized arguments: --csv"], ["usage"]),
        ("required-missing", ["simulate", "--speed", "1"], ["required", "--q"], ["usage"]),
        # outputs checked before computing: nothing written
        ("plot-suffix", ["simulate", "--q", *Q3, "--duration", "0.1", "--csv", "{tmp}/x.csv", "--plot", "{tmp}/x.bmp"],
         ["--plot", ".bmp", ".pdf, .png, .svg"], []),
        ("trace-plot-suffix", ["trace", "--target", "2", "0", "--csv", "{tmp}/c.csv", "--plot", "{tmp}/f.jpg"],
         ["--plot", ".png"], []),
        ("csv-suffix", ["fastest", "--q", *Q3, "--loop", "--csv", "{tmp}/profile.png"], ["--csv", ".csv"], []),
        ("html-suffix", ["trace", "--target", "2", "0", "--html", "{tmp}/report.txt"], ["--html", ".html"], []),
        ("csv-empty", ["trace", "--target", "2", "0", "--csv", ""], ["--csv", "empty"], []),
        ("csv-is-a-folder", ["trace", "--target", "2", "0", "--csv", "{tmp}"], ["is a folder"], []),
        ("csv-under-a-file", ["trace", "--target", "2", "0", "--csv", "{tmp}/file/x.csv"], ["is a file, not a folder"], []),
        ("out-is-a-file", ["paper", "--out", "{tmp}/file"], ["--out", "a file of that name exists"], []),
        ("out-empty", ["atlas", "--grid", "3", "--out", ""], ["--out", "empty"], []),
        ("scheduler-not-an-address", ["atlas", "--grid", "3", "--out", "{tmp}/atlas", "--scheduler", "notanaddress"],
         ["--scheduler", "not a scheduler address", "tcp://"], []),
        # too large to start: estimated and refused up front
        ("grid-too-large", ["atlas", "--grid", "100000", "--out", "{tmp}/atlas"], ["--grid 100000", "memory"], []),
        ("planar-too-large", ["kinetics", "--robot", "planar100000", "--q", "0"], ["planar100000", "memory", "fewer links"],
         []),
        ("samples-too-many", ["simulate", "--q", *Q3, "--samples", "1000000", "--csv", "{tmp}/s.csv"],
         ["--samples 1000000", "--allow-long"], []),
        ("direction-search-too-long", ["kinetics", "--robot", "planar100", "--q", *(["0.3", "-0.2"] * 50)],
         ["r = 98", "--allow-long"], []),
        # issue 18, item 5: frames x image and mesh size, orientations x positions
        ("animation-too-large", ["trace", "--q", *Q3, "--animation", "{tmp}/a.gif", "--fps", "1e4",
                                 "--animation-duration", "1e4"], ["1e+08 frames", "memory", "lower --fps"], []),
        ("animation-too-long", ["trace", "--q", *Q3, "--animation", "{tmp}/a.gif", "--fps", "100",
                                "--animation-duration", "60"], ["6000 frames", "--allow-long"], []),
        ("simulate-animation-too-long", ["simulate", "--q", *Q3, "--animation", "{tmp}/a.gif", "--fps", "100",
                                         "--duration", "60"], ["6000 frames", "--allow-long"], []),
        ("atlas-orientations-too-many", ["atlas", "--robot", "panda", "--grid", "3", "--orientations",
                                         "sphere:1000000000", "--out", "{tmp}/atlas"],
         ["sphere:1000000000", "memory", "fewer"], []),
        ("atlas-orientations-planar", ["atlas", "--grid", "3", "--orientations", "sphere:8", "--out", "{tmp}/atlas"],
         ["--orientations", "pose tasks", "planar3"], []),
        # numerical trouble that used to be an internal error
        ("q-huge", ["kinetics", "--q", "1e308", "1e308", "1e308"], ["--q", "modulo 2 pi"], ["LinAlgError"]),
        ("simulate-q-huge", ["simulate", "--q", "1e308", "1e308", "1e308"], ["--q", "modulo 2 pi"], ["LinAlgError"]),
        ("speed-overflows", ["simulate", "--q", *Q3, "--speed", "1e160"], ["overflows", "start slower"],
         ["raise speed_cap"]),
        ("torque-overflows", ["simulate", "--q", *Q3, "--speed", "1e100", "--speed-cap", "1e300"],
         ["not finite", "start slower"], ["raise"]),
        ("arc-too-short", ["fastest", "--q", *Q3, "--to-arc", "1e-300", "--torque-limit", "30", "20", "10"],
         ["too short", "1e-9 rad"], ["internal"]),
        ("arc-too-long", ["fastest", "--q", *Q3, "--to-arc", "1e300", "--torque-limit", "30", "20", "10"],
         ["laps", "at most 1000"], ["internal"]),
        ("damping-overflows", ["simulate", "--q", *Q3, "--scheme", "null-space-damping", "--damping", "1e300"],
         ["not finite", "smaller gains"], ["internal"]),
        # messages that contradicted themselves
        ("robot-suggestions", ["kinetics", "--robot", "planar-3", "--q", *Q3], ["did you mean planar3,"], []),
        ("robot-is-a-folder", ["kinetics", "--robot", "{tmp}", "--q", *Q3], ["is a folder, not a urdf file"],
         ["not found"]),
        ("negative-mass", ["kinetics", "--robot", "{tmp}/negative.urdf", "--task", "position", "--q", "0.1", "0.2"],
         ["negative total mass"], ["lacks <inertial>"]),
        ("no-redundancy", ["kinetics", "--robot", "planar2", "--q", "0.3", "0.5"], ["redundancy r = 0", "no self-motion"],
         ["r > 1"]),
        ("rank-near-singular", ["kinetics", "--q", "0", "1e-12", "0"], ["rank 1 < 2", "singularity measure"],
         ["rank 2 < 2"]),
        # absurd magnitudes: a clear refusal, no overflow warning and no number thousands of digits long
        ("target-huge", ["trace", "--target", "1e300", "0"], ["beyond 1e+06 m", "no arm reaches it"],
         ["inf", "warning"]),
        ("max-step-tiny", ["trace", "--target", "2", "0", "--max-step", "1e-300"],
         ["1.4e+301 steps", "use a larger max_step"], ["raise max_steps", "warning"]),
    ]


CASES = _cases()


def _main(argv: list[str]) -> int:
    """``main``'s status, also where argparse exits (``SystemExit``) instead of returning."""
    try:
        return main(argv)
    except SystemExit as exit:
        return int(exit.code or 0)


@pytest.mark.parametrize("argv, present, absent", [case[1:] for case in CASES], ids=[case[0] for case in CASES])
def test_every_user_mistake_is_one_line_exit_2_and_writes_nothing(tmp_path, monkeypatch, capsys, argv, present,
                                                                  absent):
    (tmp_path / "file").write_text("not a folder")
    (tmp_path / "negative.urdf").write_text(NEGATIVE_MASS_URDF)
    before = sorted(os.listdir(tmp_path))
    monkeypatch.chdir(tmp_path)
    code = _main([arg.replace("{tmp}", str(tmp_path)) for arg in argv])
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert code == 2, captured.err
    assert len(lines) == 1, captured.err
    assert lines[0].startswith("selfmotion"), lines[0]
    assert "Traceback" not in captured.err and "internal error" not in captured.err
    for phrase in present:
        assert phrase.lower() in lines[0].lower(), lines[0]
    for phrase in absent:
        assert phrase.lower() not in lines[0].lower(), lines[0]
    assert sorted(os.listdir(tmp_path)) == before  # no output, no folder, no .part file
    assert captured.out == ""


def test_robot_suggestions_name_each_robot_once(capsys):
    assert main(["kinetics", "--robot", "planar-3", "--q", *Q3]) == 2
    line = capsys.readouterr().err
    suggestions = line.split("Did you mean ")[1].split("?")[0].split(", ")
    assert len(suggestions) == len(set(suggestions)) and suggestions[0] == "planar3"


@pytest.mark.slow
def test_a_full_disk_on_stdout_is_one_line_and_exit_2():
    if not Path("/dev/full").exists():
        pytest.skip("no /dev/full")
    with open("/dev/full", "w") as full:
        done = subprocess.run([sys.executable, "-m", "selfmotion", "kinetics", "--q", *Q3, "--json"], stdout=full,
                              stderr=subprocess.PIPE, text=True, env={**os.environ, "PYTHONPATH": _source()},
                              timeout=120)
    lines = done.stderr.strip().splitlines()
    assert done.returncode == 2, done.stderr
    assert len(lines) == 1 and "standard output" in lines[0] and "No space left" in lines[0], done.stderr


def _source() -> str:
    import selfmotion

    return str(Path(selfmotion.__file__).parents[1])


def test_warnings_are_one_line_each_with_the_command_name(tmp_path, capsys):
    urdf = tmp_path / "chain4.urdf"
    urdf.write_text(_four_joint_urdf(effort="0"))
    code = main(["kinetics", "--robot", str(urdf), "--task", "position", "--q", "0.1", "0.4", "-0.8", "0.3"])
    err = capsys.readouterr().err
    assert code == 0, err
    lines = err.strip().splitlines()
    assert lines and all(line.startswith("selfmotion kinetics: warning: ") for line in lines), err
    assert any("effort limit" in line for line in lines), err
    assert "UrdfWarning" not in err and "warnings.warn" not in err


def test_a_numpy_runtime_warning_is_one_line(monkeypatch, capsys):
    from selfmotion.cli import kinetics as command

    def noisy(args):
        np.array([1.0]) / np.array([0.0])  # RuntimeWarning: divide by zero
        np.array([1.0]) / np.array([0.0])  # the same warning again: printed once
        warnings.warn("a second, different warning")
        return 0

    monkeypatch.setattr(command, "run", noisy)
    assert main(["kinetics"]) == 0
    lines = capsys.readouterr().err.strip().splitlines()
    assert lines == ["selfmotion kinetics: warning: numerical problem: divide by zero encountered in divide",
                     "selfmotion kinetics: warning: a second, different warning"]


def test_an_inf_limit_is_shown_as_inf_not_none(capsys):
    assert main(["kinetics", "--q", *Q3, "--velocity-limit", "inf"]) == 0
    out = capsys.readouterr().out
    speeds = out.split("largest sustainable speed")[1]
    assert "inf (unbounded)" in speeds and "none" not in speeds


def test_a_bug_is_still_an_internal_error_exit_1(monkeypatch, capsys):
    from selfmotion.cli import kinetics as command

    def broken(args):
        raise ZeroDivisionError("a bug")

    monkeypatch.setattr(command, "run", broken)
    monkeypatch.delenv("SELFMOTION_DEBUG", raising=False)
    assert main(["kinetics"]) == 1
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "internal error: ZeroDivisionError" in err


def test_allow_long_lifts_the_direction_search_budget(monkeypatch, capsys):
    import selfmotion.cli.kinetics as command

    arm_q = ["--robot", "planar6", "--q", "0.3", "-0.7", "0.9", "0.4", "-0.5", "0.8"]
    monkeypatch.setattr(command, "SEARCH_BUDGET_S", 1e-9)  # every search is over this budget
    assert main(["kinetics", *arm_q, "--json"]) == 2
    assert "--allow-long" in capsys.readouterr().err
    assert main(["kinetics", *arm_q, "--json", "--allow-long", "--quiet"]) == 0


@pytest.mark.parametrize("raised, text", [(None, "error: the bar was still running"),
                                          (KeyboardInterrupt(), "interrupted")])
def test_an_error_after_a_progress_bar_is_a_line_of_its_own(monkeypatch, capsys, raised, text):
    """A bar left open by an exception redraws its line with \\r and no newline: the error line continued it."""
    import importlib

    from tqdm import tqdm

    from selfmotion.errors import InvalidInputError

    def failing(*args, **kwargs):
        bar = tqdm(total=10, desc="tracing", file=sys.stderr, disable=False)
        bar.update(3)
        raise raised or InvalidInputError("the bar was still running")

    parser_module = importlib.import_module("selfmotion.cli")
    parser = parser_module.build_parser()
    args = parser.parse_args(["kinetics", "--q", *Q3])
    args.func = failing
    monkeypatch.setattr(parser_module, "build_parser", lambda: _Fixed(args))
    main(["kinetics", "--q", *Q3])
    err = capsys.readouterr().err
    assert err.endswith("\n")
    last = err.splitlines()[-1]
    assert last.startswith("selfmotion kinetics: ") and text in last, repr(err)


class _Fixed:
    """A parser that returns the given arguments."""

    def __init__(self, args):
        self.args = args

    def parse_args(self, argv):
        return self.args


@pytest.mark.slow  # a CLI subprocess, 2.5 s
def test_sigterm_during_a_simulation_keeps_the_partial_csv_and_exits_143(tmp_path):
    """SIGTERM (a scheduler's stop, `kill`) is cleaned up as Ctrl-C: the series so far is written, status 143."""
    import signal
    import time

    table = tmp_path / "long.csv"
    process = subprocess.Popen([sys.executable, "-m", "selfmotion", "simulate", "--q", *Q3, "--scheme", "pseudoinverse",
                                "--duration", "100000", "--csv", str(table), "--progress"],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                               env={**os.environ, "PYTHONPATH": _source()})
    assert process.stderr is not None
    seen = ""
    while "simulating" not in seen:  # the progress bar appears once the integration runs
        character = process.stderr.read(1)
        assert character, "the simulation ended before it was terminated"
        seen += character
    time.sleep(1.0)
    process.send_signal(signal.SIGTERM)
    _, err = process.communicate(timeout=120)
    assert process.returncode == 143, err
    assert err.endswith("\n") and "Traceback" not in err
    rows = list(csv.reader(table.open()))
    assert len(rows) > 2 and float(rows[-1][0]) > 0.0
