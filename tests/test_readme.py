"""The README's two commands come first, and its Python snippets run and do what the README says they do."""

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
README = (ROOT / "README.md").read_text()
SNIPPETS = re.findall(r"```python\n(.*?)```", README, re.S)

# What each snippet promises (its comments and the text around it), run after it in the same process.
PROMISES = {
    "quickstart": '''
import numpy as np
from pathlib import Path
assert k.slowed_direction in ("+", "-") and k.sustaining_torque.shape == (3,)
assert curve.closed and curve.length > 0 and curve.max_task_error < 1e-9
assert E.kind == "stable" and F.kind == "unstable"
assert run.speed[-1] > 1.0 or run.status == "diverged"   # "the self-motion speeds up from F"
png = Path("fig4.png").read_bytes()
assert png[:8] == b"\\x89PNG\\r\\n\\x1a\\n" and len(png) > 10000  # "the paper's Fig. 4 panels"
''',
    "panda": '''
import numpy as np
assert 0 < k.max_speed.overall < np.inf
assert loop.closed and loop.max_task_error < 1e-9                  # "(error < 1e-9)"
plus, minus = sm.lap_speed_factors(loop)
assert abs(plus * minus - 1.0) < 1e-9                              # exp(-loop) exp(+loop)
assert len(loop.stable_points) == len(loop.unstable_points) >= 1   # E and F alternate on a closed loop
''',
    "controllers": '''
import numpy as np
assert np.allclose(sent, tau - panda.gravity(ready), atol=1e-9)    # "tau - g(q), the robot adds gravity itself"
assert run.engine == "mujoco" and run.status == "completed"
assert run.speed[-1] < 0.5 * run.speed[0]                          # "its posture spring (k_ns = 0.5) stops the elbow"
assert run.max_task_error < 1e-2
''',
}
NAMES = {"quickstart": "plot_curve_kinetics", "panda": "sm.lap_speed_factors(loop)", "controllers": "sm.controller("}


def _snippet(name: str) -> str:
    (code,) = [snippet for snippet in SNIPPETS if NAMES[name] in snippet]
    return code


def test_readme_starts_with_exactly_the_two_commands():
    first_block = re.search(r"```bash\n(.*?)```", README, re.S).group(1).strip().splitlines()
    assert first_block == [
        "pip install . && selfmotion paper --out paper-output",
        'pip install -e ".[test]" && python -m pytest -q',
    ]
    ci = (ROOT / ".ci" / "run").read_text()
    assert first_block[1] in ci


def test_every_snippet_has_its_promises_checked():
    assert len(SNIPPETS) == len(PROMISES), "a new README snippet needs its promises in PROMISES"
    assert sorted(_snippet(name) for name in PROMISES) == sorted(SNIPPETS)


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(PROMISES))
def test_readme_python_does_what_it_says(name, tmp_path):
    if name == "controllers":
        pytest.importorskip("mujoco")
    code = _snippet(name) + PROMISES[name]
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path, timeout=300)
    assert result.returncode == 0, result.stderr


@pytest.mark.slow
def test_the_readme_trace_command_writes_what_it_names(tmp_path, capsys):
    """``selfmotion trace ... --json --plot fig4.png --csv curve.csv --html curve.html``: each file, readable, and
    the JSON's length that of the curve the Python quickstart traces."""
    from selfmotion.cli import main

    (line,) = [line for line in README.splitlines() if line.startswith("selfmotion trace ")]
    argv = line.split()[1:]
    import os

    here = os.getcwd()
    os.chdir(tmp_path)
    try:
        assert main(argv) == 0
    finally:
        os.chdir(here)
    summary = json.loads(capsys.readouterr().out)
    assert (tmp_path / "fig4.png").read_bytes()[:4] == b"\x89PNG"
    header = (tmp_path / "curve.csv").read_text().splitlines()[0].split(",")
    assert header[:4] == ["arc_length", "q1", "q2", "q3"]
    assert "<html" in (tmp_path / "curve.html").read_text()[:2000].lower()
    import selfmotion as sm

    curve = sm.trace(sm.load("planar3"), target=[2.0, 0.0])
    assert summary["length"] == pytest.approx(curve.length, rel=1e-9)
