"""GIF/MP4 export: the number of frames and the duration asked for, frames spread over the motion."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image, ImageSequence

import selfmotion as sm
from selfmotion.errors import InvalidInputError, MissingDependencyError, WorkEstimateError
from selfmotion.robot_view import animation
from selfmotion.robot_view.animation import resample, save_animation, shading


@pytest.fixture(scope="module")
def curve(arm):
    found = sm.trace(arm, target=[2.0, 0.0])
    return found[0] if isinstance(found, list) else found


def read_gif(path):
    with Image.open(path) as image:
        durations = [frame.info["duration"] for frame in ImageSequence.Iterator(image)]
        frames = [np.asarray(frame.convert("RGB")) for frame in ImageSequence.Iterator(image)]
        return image.n_frames, durations, frames


@pytest.mark.slow
@pytest.mark.parametrize("fps, duration", [(20, 1.5), (25, 0.8)])
def test_planar_gif_has_the_frames_and_duration_asked_for(arm, curve, tmp_path, fps, duration):
    path = save_animation(tmp_path / "planar.gif", arm, curve.q, fps=fps, duration=duration)
    count, durations, frames = read_gif(path)
    assert count == round(fps * duration)
    assert sum(durations) == pytest.approx(1000 * duration, abs=1e-9)
    assert set(durations) == {1000 / fps}
    assert np.mean(np.any(frames[0] != frames[count // 2], axis=-1)) > 0.005  # the arm moved


def test_duration_defaults_to_the_span_of_the_times(arm, curve, tmp_path):
    times = np.linspace(0.0, 1.0, len(curve.q)) ** 2  # uneven in time
    count, durations, _ = read_gif(save_animation(tmp_path / "timed.gif", arm, curve.q, times=times, fps=10))
    assert count == 10 and sum(durations) == pytest.approx(1000.0)


@pytest.mark.slow
def test_urdf_gif(tmp_path):
    panda = sm.load("panda")
    Q = np.linspace([0.0, -0.4, 0.0, -2.0, 0.0, 1.6, 0.8], [0.8, 0.2, -0.5, -1.5, 0.6, 2.0, 0.0], 7)
    count, durations, frames = read_gif(save_animation(tmp_path / "panda.gif", panda, Q, fps=10, duration=0.3))
    assert count == 3 and durations == [100, 100, 100]
    assert np.mean(np.any(frames[0] != frames[-1], axis=-1)) > 0.005


def test_resample_is_even_in_time_and_takes_the_short_way_round(arm):
    Q = np.array([[0.0, 0.0, 3.0], [1.0, 0.5, -3.0], [3.0, 1.5, -2.0]])
    times = np.array([0.0, 1.0, 3.0])
    frames = resample(arm, Q, 7, times)  # t = 0, 0.5, 1, ..., 3
    np.testing.assert_allclose(frames[:, 0], [0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0], atol=1e-12)
    # joint 3 goes 3.0 -> -3.0 the short way, through +-pi (0.28 rad), not through 0 (6 rad)
    assert abs(np.cos(frames[1, 2]) - np.cos(3.0 + (2 * np.pi - 6.0) / 2)) < 1e-12 and abs(frames[1, 2]) > 3.0
    np.testing.assert_array_equal(resample(arm, Q, 3), Q)  # by index: the rows themselves


def test_mp4_needs_ffmpeg(arm, curve, tmp_path, monkeypatch):
    monkeypatch.setattr(animation.shutil, "which", lambda name: None)
    with pytest.raises(MissingDependencyError, match=r"clip\.mp4 needs ffmpeg, which is not on the PATH.*\.gif"):
        save_animation(tmp_path / "clip.mp4", arm, curve.q)
    assert not (tmp_path / "clip.mp4").exists()


@pytest.mark.parametrize("name, options, message", [
    ("clip.avi", {}, r"\.gif"),
    ("clip.gif", {"fps": 0.0}, "fps"),
    ("clip.gif", {"duration": -1.0}, "duration"),
    ("clip.gif", {"times": np.zeros(3)}, "times must be"),
])
def test_bad_requests(arm, curve, tmp_path, name, options, message):
    with pytest.raises(InvalidInputError, match=message):
        save_animation(tmp_path / name, arm, curve.q, **options)


def test_shading_is_brightest_facing_the_light():
    light = animation.LIGHT
    a = np.cross(light, [1.0, 0.0, 0.0])
    a /= np.linalg.norm(a)
    b = np.cross(light, a)
    facing = np.array([[np.zeros(3), a, b]])  # its normal is the light direction
    edge_on = np.array([[np.zeros(3), a, light]])
    np.testing.assert_allclose(shading(facing), [1.0])
    np.testing.assert_allclose(shading(edge_on), [animation.AMBIENT], atol=1e-12)


def colour_pixels(frame, colour: str, tolerance: int = 30):
    rgb = np.array([int(colour[i:i + 2], 16) for i in (1, 3, 5)])
    return np.max(np.abs(frame.astype(int) - rgb), axis=-1) < tolerance


@pytest.mark.slow
def test_planar_frames_are_redrawn_not_stacked(arm, curve, tmp_path):
    """Blitting: each frame shows the arm once (no ghosts of earlier frames), the tip on the same pixel."""
    from selfmotion.robot_view.figure import TIP_COLOR
    from selfmotion.robot_view.geometry import DEFAULT_COLOR

    _, _, frames = read_gif(save_animation(tmp_path / "blit.gif", arm, curve.q, fps=10, duration=2.0))
    links = np.array([colour_pixels(f, DEFAULT_COLOR).sum() for f in frames])
    assert links.min() > 0.6 * links.max(), f"link pixels vary too much between frames: {links.min()}..{links.max()}"
    tips = np.array([np.argwhere(colour_pixels(f, TIP_COLOR)).mean(axis=0) for f in frames])
    assert np.max(np.linalg.norm(tips - tips[0], axis=1)) < 1.5
    assert np.sum(np.any(frames[0] != frames[len(frames) // 2], axis=-1)) > 200  # the arm moved


def test_cli_trace_writes_the_gif_asked_for(tmp_path):
    from selfmotion.cli import main

    path = tmp_path / "trace.gif"
    assert main(["trace", "--target", "2", "0", "--animation", str(path), "--fps", "10",
                 "--animation-duration", "1.5"]) == 0
    count, durations, _ = read_gif(path)
    assert count == 15 and set(durations) == {100} and sum(durations) == 1500


@pytest.mark.slow
def test_cli_simulate_writes_one_gif_per_scheme_in_simulated_time(tmp_path):
    from selfmotion.cli import main

    path = tmp_path / "run.gif"
    assert main(["simulate", "--q", "-1.047", "2.094", "-1.047", "--duration", "0.8", "--samples", "41",
                 "--compare", "pseudoinverse", "torque-min", "--animation", str(path), "--fps", "20"]) == 0
    for scheme in ("pseudoinverse", "torque-min"):
        count, durations, _ = read_gif(tmp_path / f"run-{scheme}.gif")
        assert count == 16 and sum(durations) == 800  # the simulated 0.8 s at 20 frames per second
    assert not path.exists()


@pytest.mark.parametrize("command", [["trace", "--target", "2", "0"],
                                     ["simulate", "--q", "-1.047", "2.094", "-1.047"]])
@pytest.mark.parametrize("extra, message", [
    (["--animation", "clip.mp4"], r"^selfmotion \w+: error: --animation: writing clip\.mp4 needs ffmpeg, which is not on the PATH"),
    (["--animation", "clip.avi"], r"^selfmotion \w+: error: --animation: an animation is written as \.gif"),
    (["--animation", "clip.gif", "--fps", "0"], "fps must be a positive number"),
    (["--animation-duration", "2"], "--animation-duration needs --animation FILE"),
])
def test_cli_animation_errors_come_in_one_line_before_any_computation(command, extra, message, tmp_path,
                                                                      monkeypatch, capsys):
    import selfmotion.simulation.run
    import selfmotion.curves.tracing
    from selfmotion.cli import main

    def not_now(*args, **kwargs):
        raise AssertionError("computed before checking the animation options")

    monkeypatch.setattr(animation.shutil, "which", lambda name: None)
    for module, name in ((selfmotion.curves.tracing, "trace_all"), (selfmotion.curves.tracing, "trace"),
                         (selfmotion.simulation.run, "simulate")):
        monkeypatch.setattr(module, name, not_now)
    monkeypatch.chdir(tmp_path)
    assert main(command + extra) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and re_search(message, err)
    assert list(tmp_path.iterdir()) == []


def re_search(pattern: str, text: str) -> bool:
    import re

    return re.search(pattern, text) is not None


# -- work refused before a frame is drawn (issue 18, item 5) ---------------------------------------


def test_a_clip_that_cannot_fit_in_memory_is_refused_before_drawing(arm, curve, tmp_path, monkeypatch):
    def no_drawing(*args, **kwargs):
        raise AssertionError("drew frames of a clip that was to be refused")

    monkeypatch.setattr(animation, "motion_frames", no_drawing)
    with pytest.raises(InvalidInputError, match=r"1e\+08 frames would need about .* memory"):
        save_animation(tmp_path / "huge.gif", arm, curve.q, fps=1e4, duration=1e4)
    with pytest.raises(WorkEstimateError, match=r"6000 frames would take about 5 min.*allow_long=True"):
        save_animation(tmp_path / "long.gif", arm, curve.q, fps=100, duration=60)
    with pytest.raises(AssertionError, match="drew frames"):  # allowed: it starts drawing
        save_animation(tmp_path / "long.gif", arm, curve.q, fps=100, duration=60, allow_long=True)
    assert not list(tmp_path.iterdir())


def test_the_memory_estimate_counts_every_gif_image(monkeypatch):
    needed = []
    monkeypatch.setattr("selfmotion.robot_view.animation.check_memory", lambda bytes_, what, fix: needed.append(bytes_))
    animation.check_animation_work(100, True, 5, True, 600 * 500, False, "f", "fix", "allow")
    animation.check_animation_work(100, True, 5, False, 600 * 500, False, "f", "fix", "allow")
    # a GIF holds its 100 RGB images and their palette copies until it is encoded; an MP4 streams them
    assert needed[0] == pytest.approx(100 * (600 * 500 * 4 + 5 * animation.POSE_BYTES_PER_BODY))
    assert needed[1] == pytest.approx(100 * 5 * animation.POSE_BYTES_PER_BODY)
