"""The robot catalog: every arm is a usable r = 1 arm; names, options and missing data fail clearly."""

from __future__ import annotations

import importlib.metadata
import pickle
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from selfmotion.errors import InvalidInputError, MissingDependencyError, UnknownRobotError, UrdfError
from selfmotion.kinematics.linalg import oriented_null_vector, singularity_measure
from selfmotion.robots import catalog
from selfmotion.robots.base import Arm
from selfmotion.robots.planar import PlanarArm
from selfmotion.robots.planar_urdf import planar_urdf
from selfmotion.errors import UrdfWarning
from selfmotion.robots.urdf import UrdfArm

URDF_NAMES = sorted(catalog.URDF_ARMS)
CATALOG_NAMES = ["planar3", *URDF_NAMES]


@pytest.fixture(scope="module")
def arms() -> dict[str, Arm]:
    return {name: catalog.load(name) for name in CATALOG_NAMES}


def position_bounds(arm: Arm) -> tuple[np.ndarray, np.ndarray]:
    """The position limits, with +-pi where a joint has none."""
    lower = np.full(arm.n, -np.inf) if arm.limits.lower is None else arm.limits.lower
    upper = np.full(arm.n, np.inf) if arm.limits.upper is None else arm.limits.upper
    return np.where(np.isfinite(lower), lower, -np.pi), np.where(np.isfinite(upper), upper, np.pi)


def in_limits(arm: Arm, rng: np.random.Generator) -> np.ndarray:
    return rng.uniform(*position_bounds(arm))


def cofactor_null_vector(J: np.ndarray) -> np.ndarray:
    """Independent generalized cross product: ``w_i = (-1)^i det(J without column i)`` (i from 0)."""
    n = J.shape[1]
    return np.array([(-1) ** i * np.linalg.det(J[:, [k for k in range(n) if k != i]]) for i in range(n)])


@pytest.mark.parametrize("name", URDF_NAMES)
def test_catalog_urdfs_load_without_warnings(name: str) -> None:
    entry = catalog.URDF_ARMS[name]
    with warnings.catch_warnings():
        warnings.simplefilter("error", UrdfWarning)  # positive-definite inertias, effort limits present
        arm = UrdfArm(catalog.urdf_path(name), tip=entry.tip, locked_joints=dict(entry.locked_joints))
    assert arm.n == 7 and not set(entry.locked_joints) & set(arm.joint_names)


def test_listing() -> None:
    robots = catalog.available_robots()
    assert {"planar3", "planarN", "panda"} <= set(robots) and set(URDF_NAMES) <= set(robots)
    assert all(isinstance(text, str) and text and "\n" not in text for text in robots.values())


@pytest.mark.parametrize("name", CATALOG_NAMES)
def test_catalog_arm_shape(arms: dict[str, Arm], name: str) -> None:
    arm = arms[name]
    assert isinstance(arm, Arm)
    assert arm.n - arm.m == 1 and arm.name == name
    assert len(arm.joint_names) == arm.n and arm.revolute.shape == (arm.n,)
    if name in catalog.URDF_ARMS:
        assert (arm.n, arm.m) == (7, 6) and arm.tip_frame == catalog.URDF_ARMS[name].tip
        assert arm.limits.effort is not None and np.all(np.isfinite(arm.limits.effort))
        assert arm.limits.velocity is not None and np.all(arm.limits.velocity < 100)
        assert arm.limits.lower is not None and arm.limits.upper is not None


@pytest.mark.parametrize("name", CATALOG_NAMES)
@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_every_catalog_arm_has_spd_inertia_and_an_oriented_null_vector(
    arms: dict[str, Arm], name: str, seed: int
) -> None:
    arm = arms[name]
    q = in_limits(arm, np.random.default_rng(seed))
    H = arm.inertia(q)
    np.testing.assert_allclose(H, H.T, rtol=0, atol=1e-14 * np.abs(H).max())  # exact for URDF arms
    assert np.linalg.eigvalsh(H).min() > 0
    if isinstance(arm, UrdfArm):
        rng = np.random.default_rng(seed + 1)
        qd, qdd = rng.normal(size=arm.n), rng.normal(size=arm.n)
        scale = max(1.0, np.abs(arm.rnea(q, qd, qdd)).max())
        np.testing.assert_allclose(arm.rnea(q, qd, qdd), H @ qdd + arm.coriolis(q, qd) + arm.gravity(q),
                                   rtol=0, atol=1e-12 * scale)
    J = arm.jacobian(q)
    if singularity_measure(J) < 1e-6:  # measure-zero: random configurations are almost never singular
        return
    u = oriented_null_vector(J)
    assert abs(np.linalg.norm(u) - 1.0) < 1e-12
    np.testing.assert_allclose(J @ u, 0.0, atol=1e-12 * max(1.0, np.abs(J).max()))
    w = cofactor_null_vector(J)
    np.testing.assert_allclose(u, w / np.linalg.norm(w), atol=1e-9)
    # Orientation by the cofactor expansion along the first row: det([u^T; J]) = |w| = sqrt(det(J J^T)) > 0.
    assert np.linalg.det(np.vstack([u, J])) == pytest.approx(np.sqrt(np.linalg.det(J @ J.T)), rel=1e-8)


def test_planar_names_and_options() -> None:
    paper = catalog.load("planar3")
    assert isinstance(paper, PlanarArm) and np.all(paper.masses == 10.0) and paper.gravity_acceleration == 0.0
    five = catalog.load("planar5", gravity=9.81, task="position")
    assert five.n == 5 and five.gravity_acceleration == 9.81
    assert catalog.load("planar2").n == 2
    with pytest.raises(InvalidInputError, match="2D tip position"):
        catalog.load("planar3", task="pose")
    with pytest.raises(InvalidInputError, match="tip"):
        catalog.load("planar3", tip="link3")
    with pytest.raises(InvalidInputError, match="N >= 2"):
        catalog.load("planar1")
    with pytest.raises(InvalidInputError, match="unknown: speed"):
        catalog.load("planar3", speed=1.0)
    with pytest.raises(InvalidInputError, match="one number"):
        catalog.load("planar3", gravity=[0.0, -9.81])


def test_urdf_options_override_the_catalog_defaults() -> None:
    right = catalog.load("baxter", tip="right_gripper", task="position")
    assert right.joint_names[0] == "right_s0" and right.m == 3 and right.n == 7
    with_torso = catalog.load("pr2", locked_joints={})
    assert with_torso.n == 8 and with_torso.joint_names[0] == "torso_lift_joint" and not with_torso.revolute[0]
    with pytest.raises(InvalidInputError, match="unknown: colour"):
        catalog.load("panda", colour="red")


def test_unknown_robot_lists_the_known_names() -> None:
    with pytest.raises(UnknownRobotError) as caught:
        catalog.load("pandas")
    message = str(caught.value)
    assert "Did you mean panda" in message
    assert all(name in message for name in catalog.available_robots())


def test_urdf_paths_load_as_urdf_arms(tmp_path) -> None:
    path = tmp_path / "arm.urdf"
    path.write_text(planar_urdf(catalog.load("planar4")))
    arm = catalog.load(str(path), task="position")
    assert isinstance(arm, UrdfArm) and arm.n == 4 and arm.tip_frame == "tip"
    with pytest.raises(UrdfError, match="not found"):
        catalog.load(str(tmp_path / "nowhere.urdf"))


def test_missing_example_robot_data(monkeypatch: pytest.MonkeyPatch) -> None:
    def not_installed(name: str):
        raise importlib.metadata.PackageNotFoundError(name)

    catalog._robots_directory.cache_clear()
    monkeypatch.setattr(importlib.metadata, "distribution", not_installed)
    try:
        with pytest.raises(MissingDependencyError, match="pip install example-robot-data"):
            catalog.load("panda")
        assert isinstance(catalog.load("planar3"), PlanarArm)  # planar arms need no data
    finally:
        monkeypatch.undo()
        catalog._robots_directory.cache_clear()
    assert catalog.load("panda").n == 7


def test_catalog_arms_survive_pickling(arms: dict[str, Arm]) -> None:
    """Process pools send arms to workers."""
    for name in ("planar3", "pr2"):
        clone = pickle.loads(pickle.dumps(arms[name]))
        q = in_limits(clone, np.random.default_rng(0))
        np.testing.assert_array_equal(clone.inertia(q), arms[name].inertia(q))
