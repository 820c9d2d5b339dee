"""Panda atlases: orientation sets, the workspace grid, every loop of a pose target, Dask = serial, resume, CLI."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import selfmotion
from selfmotion.atlases import (
    DOWN_RPY,
    analyze_target,
    atlas,
    fibonacci_axes,
    load_table,
    orientation_set,
    pose_grid,
    poses_at,
    reachable_box,
    tool_axis_orientations,
    workspace_grid,
    workspace_samples,
)
from selfmotion.atlases.analysis import arc_weights, weighted_median
from selfmotion.atlases.results import AtlasOptions
from selfmotion.errors import InvalidInputError
from selfmotion.curves.ik import solve
from selfmotion.robots.base import wrap_angles
from selfmotion.curves.tracing import trace, trace_all, within_limits

READY = np.array([0.0, -math.pi / 4, 0.0, -3 * math.pi / 4, 0.0, math.pi / 2, math.pi / 4])
#: Coarse tracing, few seeds: a Panda target in well under a second.
FAST = dict(seeds=6, max_step=0.08, max_turn=0.08)


@pytest.fixture(scope="module")
def panda():
    return selfmotion.load("panda")


@pytest.fixture(scope="module")
def ready_loops(panda):
    return trace_all(panda, panda.task(READY), seeds=12)


# -- orientations -------------------------------------------------------------------------------

def test_down_is_roll_pi_and_points_the_tool_axis_down():
    down = orientation_set("down")[0]
    np.testing.assert_allclose(down, Rotation.from_euler("xyz", DOWN_RPY).as_matrix(), atol=1e-15)
    np.testing.assert_array_equal(down[:, 2], [0.0, 0.0, -1.0])


@pytest.mark.parametrize("count", [1, 2, 7, 40])
def test_sphere_orientations_are_rotations_with_the_fibonacci_tool_axes(count):
    rotations = orientation_set(f"sphere:{count}")
    axes = fibonacci_axes(count)
    assert rotations.shape == (count, 3, 3)
    np.testing.assert_allclose(np.einsum("kji,kjl->kil", rotations, rotations), np.broadcast_to(np.eye(3), rotations.shape),
                               atol=1e-12)
    np.testing.assert_allclose(np.linalg.det(rotations), 1.0, atol=1e-12)
    np.testing.assert_allclose(rotations[:, :, 2], axes, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(axes, axis=1), 1.0, atol=1e-12)
    # the smallest turn from "down": its angle is the angle between -z and the axis
    turns = Rotation.from_matrix(rotations @ orientation_set("down")[0].T).magnitude()
    np.testing.assert_allclose(turns, np.arccos(np.clip(-axes[:, 2], -1, 1)), atol=1e-9)


def test_fibonacci_axes_are_spread_evenly():
    axes = fibonacci_axes(400)
    assert np.linalg.norm(axes.mean(axis=0)) < 0.01  # no preferred direction
    # equal-area bands: as many axes above z = 0.5 as the cap's share of the sphere (1/4)
    assert abs(np.mean(axes[:, 2] > 0.5) - 0.25) < 0.01


def test_antipodal_tool_axis_is_half_a_turn_from_down():
    up = tool_axis_orientations([[0.0, 0.0, 1.0]])[0]
    np.testing.assert_allclose(up[:, 2], [0.0, 0.0, 1.0], atol=1e-15)
    assert np.linalg.det(up) == pytest.approx(1.0)


def test_orientation_file(tmp_path):
    path = tmp_path / "tools.txt"
    path.write_text("# roll pitch yaw\n3.14159 0 0\n\n0.1, 0.2, 0.3  # a comment\n")
    rotations = orientation_set(str(path))
    np.testing.assert_allclose(rotations[1], Rotation.from_euler("xyz", [0.1, 0.2, 0.3]).as_matrix(), atol=1e-15)
    assert rotations.shape == (2, 3, 3)
    path.write_text("0 0\n")
    with pytest.raises(InvalidInputError, match=":1: expected three numbers"):
        orientation_set(str(path))
    path.write_text("0 0 x\n")
    with pytest.raises(InvalidInputError, match="roll pitch yaw"):
        orientation_set(str(path))
    for bad in ("sphere:0", "sphere:x", "nowhere.txt"):
        with pytest.raises(InvalidInputError):
            orientation_set(bad)


def test_pose_grid_is_position_major():
    positions = np.array([[0.3, 0.0, 0.5], [0.4, 0.1, 0.6]])
    rotations = orientation_set("sphere:3")
    poses = pose_grid(positions, rotations)
    assert poses.shape == (6, 4, 4)
    for t in range(2):
        for k in range(3):
            np.testing.assert_array_equal(poses[3 * t + k][:3, 3], positions[t])
            np.testing.assert_array_equal(poses[3 * t + k][:3, :3], rotations[k])
    np.testing.assert_array_equal(poses[:, 3], np.broadcast_to([0.0, 0.0, 0.0, 1.0], (6, 4)))


# -- the workspace ------------------------------------------------------------------------------

def test_workspace_samples_are_reproducible_tips_of_configurations_inside_the_limits(panda):
    first, second = workspace_samples(panda, 50), workspace_samples(panda, 50)
    np.testing.assert_array_equal(first, second)
    assert not np.array_equal(first, workspace_samples(panda, 50, rng_seed=1))
    box = reachable_box(panda, 2000)
    tip = panda.task(READY)[:3, 3]
    assert np.all(box[:, 0] <= tip) and np.all(tip <= box[:, 1])
    # the Panda reaches about 0.855 m from its shoulder (0.333 m above the base), plus the hand
    assert 0.8 < box[0, 1] < 1.2 and -1.2 < box[0, 0] < -0.8 and box[2, 1] < 1.5


def test_workspace_grid_hugs_the_samples_and_bounds_keep_every_point(panda):
    from scipy.spatial import cKDTree

    points = workspace_grid(panda, 7, count=1000)
    samples = workspace_samples(panda, 1000)
    box = reachable_box(panda, 1000)
    spacing = np.max(box[:, 1] - box[:, 0]) / 6
    assert 0 < len(points) < 7 ** 3
    neighbour = np.median(cKDTree(samples).query(samples, k=2)[0][:, 1])
    assert np.all(cKDTree(samples).query(points)[0] <= max(spacing, 2 * neighbour) + 1e-12)
    boxed = workspace_grid(panda, 3, [[0.2, 0.6], [-0.2, 0.2], [0.3, 0.7]])
    assert boxed.shape == (27, 3)
    np.testing.assert_allclose(boxed[:3, 0], [0.2, 0.4, 0.6])  # x fastest
    with pytest.raises(InvalidInputError):
        workspace_grid(panda, 3, [[0.6, 0.2], [0, 1], [0, 1]])
    with pytest.raises(InvalidInputError):
        workspace_grid(panda, 1)


# -- every loop of a pose target ----------------------------------------------------------------

def test_loops_of_the_ready_pose_are_distinct_and_cover_every_ik_solution(panda, ready_loops):
    assert len(ready_loops) >= 2 and all(loop.closed for loop in ready_loops)
    spacing = 4 * selfmotion.TraceOptions().max_step
    for i, first in enumerate(ready_loops):
        for second in ready_loops[i + 1:]:
            gaps = np.linalg.norm(wrap_angles(first.q[:, None] - second.q[None], panda.revolute), axis=2)
            assert gaps.min() > spacing
    solutions = solve(panda, panda.task(READY), count=12)
    for solution in solutions:
        nearest = min(np.linalg.norm(wrap_angles(loop.q - solution.q, panda.revolute), axis=1).min()
                      for loop in ready_loops)
        assert nearest <= spacing
    # the loop through the ready pose is one of them
    assert min(np.linalg.norm(wrap_angles(loop.q - READY, panda.revolute), axis=1).min()
               for loop in ready_loops) < selfmotion.TraceOptions().max_step


def test_a_target_given_as_position_and_rpy_is_its_pose(panda):
    pose = panda.task(READY)
    rpy = Rotation.from_matrix(pose[:3, :3]).as_euler("xyz")
    by_matrix = trace_all(panda, pose, seeds=3, max_step=0.08, max_turn=0.08)
    by_angles = trace_all(panda, np.concatenate([pose[:3, 3], rpy]), seeds=3, max_step=0.08, max_turn=0.08)
    assert len(by_matrix) == len(by_angles)
    for a, b in zip(by_matrix, by_angles):
        np.testing.assert_allclose(a.q, b.q, atol=1e-9)


def test_within_limits_is_modulo_two_pi_for_revolute_joints(panda):
    lower, upper = panda.limits.lower, panda.limits.upper
    shifted = READY + 2 * np.pi * np.array([1, 0, -1, 0, 2, 0, 1])
    outside = READY.copy()
    outside[3] = -0.01  # joint 4 above its upper limit -0.0698, and no 2 pi shift brings it back
    rng = np.random.default_rng(3)
    random = rng.uniform(-9, 9, (500, 7))
    # brute force: some shift by k 2 pi, |k| <= 2, is inside the limits in every joint
    shifts = 2 * np.pi * np.arange(-2, 3)
    brute = np.all(np.any((random[:, :, None] + shifts >= lower[:, None])
                          & (random[:, :, None] + shifts <= upper[:, None]), axis=2), axis=1)
    np.testing.assert_array_equal(within_limits(panda, np.vstack([shifted, outside])), [True, False])
    np.testing.assert_array_equal(within_limits(panda, random), brute)
    assert brute.any() and not brute.all()


def test_aggregate_columns_agree_with_the_loops(panda, ready_loops):
    row = analyze_target(panda, panda.task(READY), AtlasOptions(seeds=12))
    loops = ready_loops
    assert row.status == "ok" and row.curves == len(loops)
    lengths = [loop.length for loop in loops]
    assert (row.length_min, row.length_max) == (min(lengths), max(lengths))
    assert row.length == pytest.approx(sum(lengths), rel=1e-12)
    assert row.within_limits_fraction_min == min(loop.within_limits_fraction for loop in loops)
    integrals = [loop.loop_integral for loop in loops]
    assert (row.loop_integral_min, row.loop_integral_max) == (min(integrals), max(integrals))
    # the lap factors are exp(-/+ the loop integral): the largest gain along +u is exp(-smallest integral)
    assert row.lap_factor_plus == pytest.approx(math.exp(-row.loop_integral_min), rel=1e-12)
    assert row.lap_factor_minus == pytest.approx(math.exp(row.loop_integral_max), rel=1e-12)
    speeds = np.concatenate([loop.kinetics.max_speed.overall for loop in loops])
    assert row.max_speed == pytest.approx(np.min(speeds), rel=1e-12)
    assert np.min(speeds) < row.max_speed_median < np.max(speeds)
    assert row.stable_points == sum(len(loop.stable_points) for loop in loops)
    assert row.unstable_points == sum(len(loop.unstable_points) for loop in loops)


def test_weighted_median_and_arc_weights():
    arcs = np.array([0.0, 1.0, 3.0, 6.0])
    np.testing.assert_allclose(arc_weights(arcs), [0.5, 1.5, 2.5, 1.5])
    assert arc_weights(arcs).sum() == 6.0
    assert weighted_median(np.array([5.0, 1.0, 3.0]), np.ones(3)) == 3.0
    assert weighted_median(np.array([5.0, 1.0, 3.0]), np.array([10.0, 1.0, 1.0])) == 5.0
    rng = np.random.default_rng(0)
    values = rng.normal(size=1001)
    assert weighted_median(values, np.ones(1001)) == np.median(values)


# -- the atlas: Dask = serial, resumable; the CLI -----------------------------------------------

def _pose_targets(panda):
    reachable = pose_grid([panda.task(READY)[:3, 3]], orientation_set("down"))
    return np.concatenate([reachable, poses_at([[0.4, 0.2, 0.4], [2.0, 0.0, 0.5]], DOWN_RPY), [panda.task(READY)]])


@pytest.mark.slow
def test_panda_atlas_on_dask_is_the_serial_table_and_resumes(panda, tmp_path):
    from .support import assert_same_table

    distributed = pytest.importorskip("distributed")
    targets = _pose_targets(panda)
    serial = atlas(panda, targets, executor="serial", progress=False, chunk_size=1, out_dir=tmp_path, **FAST)
    statuses = [row.status for row in serial.results]
    assert statuses[0] == statuses[1] == statuses[3] == "ok" and statuses[2] == "unreachable"
    assert all(row.curves >= 1 and row.length_min > 0 for row in serial.results if row.status == "ok")
    (tmp_path / "chunks" / "chunk-00001.npz").unlink()
    with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1,
                                  dashboard_address=None) as cluster:
        resumed = atlas(panda, targets, scheduler=cluster.scheduler_address, progress=False, chunk_size=1,
                        out_dir=tmp_path, **FAST)
        fresh = atlas(panda, targets, scheduler=cluster.scheduler_address, progress=False, chunk_size=2, **FAST)
    assert resumed.resumed == len(targets) - 1
    assert_same_table(serial, resumed)
    assert_same_table(serial, fresh)


@pytest.mark.slow
def test_cli_panda_atlas_with_an_orientation_file(panda, tmp_path, capsys):
    from selfmotion.cli import main

    tools = tmp_path / "tools.txt"
    tools.write_text(f"{math.pi} 0 0\n{math.pi} 0.4 0\n")
    tip = panda.task(READY)[:3, 3]
    bounds = [f"{v:.4f}" for v in (tip[0], tip[0] + 0.1, tip[1], tip[1] + 0.1)]
    out = tmp_path / "out"
    assert main(["atlas", "--robot", "panda", "--grid", "2", "--bounds", *bounds, "--z", f"{tip[2]:.4f}",
                 "--orientations", str(tools),
                 "--out", str(out), "--serial", "--no-progress", "--no-plot", "--seeds", "3", "--max-step", "0.08",
                 "--max-turn", "0.08", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["targets"] == 2 * 2 * 2  # x, y points in the plane, times orientations
    table = load_table(out / "atlas.csv")
    np.testing.assert_allclose(table["pitch"], [0.0, 0.4] * 4, atol=1e-12)
    np.testing.assert_allclose(np.abs(table["roll"]), math.pi, atol=1e-12)
    assert {"length_min", "max_speed_median", "loop_integral_max", "within_limits_fraction_min"} <= set(table)
    assert "ok" in set(table["status"])
    for bad, message in ((["--bounds", "0", "1", "0", "1", "0"], "4 values"),
                         (["--orientations", "sphere:0"], "sphere:N")):
        assert main(["atlas", "--robot", "panda", "--grid", "2", *bad, "--out", str(out), "--no-progress"]) == 2
        assert message in capsys.readouterr().err
