"""Pose targets for URDF arms: tool orientation sets, the reachable workspace, grids of poses.

An atlas of a 6D pose task (e.g. the Panda) covers a 3D grid of tip positions
times a set of tool orientations. Orientations are rotation matrices ``R``
(world from tool, the tool's z axis ``R[:, 2]`` is the tool axis) given as

* ``"down"``: the tool axis along ``-z`` of the world, ``R = Rx(pi)`` (roll pi, pitch 0, yaw 0);
* ``"sphere:N"``: ``N`` tool axes spread evenly on the unit sphere (a Fibonacci
  lattice, axis ``i``: ``z_i = 1 - (2 i + 1) / N``, azimuth ``i`` times the golden
  angle ``pi (3 - sqrt 5)``), each reached from ``"down"`` by the smallest
  rotation that turns ``-z`` into that axis (about ``x`` for the axis ``+z``);
* a file of ``roll pitch yaw`` rows, rad (xyz Euler as :func:`~selfmotion.atlases.poses_at`;
  whitespace or comma separated, ``#`` starts a comment).

Targets are ordered position-major: every orientation of the first position,
then every orientation of the second, and so on.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike

from ..errors import InvalidInputError
from ..robots.base import Arm
from ..kinematics.rotations import rpy_to_matrix
from ..typing import Array
from .targets import position_grid

#: Roll, pitch, yaw (rad, xyz Euler) of the "down" tool orientation: the tool axis along -z.
DOWN_RPY = (math.pi, 0.0, 0.0)
#: Random configurations whose tips estimate the reachable workspace (:func:`reachable_box`).
WORKSPACE_SAMPLES = 4000


def _down() -> Array:
    return np.diag([1.0, -1.0, -1.0])  # Rx(pi)


def fibonacci_axes(count: int) -> Array:
    """``count`` unit vectors spread evenly on the sphere (Fibonacci lattice), shape (count, 3)."""
    if not (isinstance(count, (int, np.integer)) and count >= 1):
        raise InvalidInputError(f"a sphere of tool axes needs a positive integer count, got {count!r}")
    i = np.arange(int(count), dtype=float)
    z = 1.0 - (2.0 * i + 1.0) / count
    radius = np.sqrt(np.clip(1.0 - z * z, 0.0, None))
    azimuth = i * math.pi * (3.0 - math.sqrt(5.0))
    return np.column_stack([radius * np.cos(azimuth), radius * np.sin(azimuth), z])


def _turn(source: Array, target: Array) -> Array:
    """The smallest rotation taking unit vector ``source`` to unit vector ``target`` (Rodrigues)."""
    axis = np.cross(source, target)
    sine, cosine = float(np.linalg.norm(axis)), float(source @ target)
    if sine < 1e-12:
        if cosine > 0:
            return np.eye(3)
        return np.diag([1.0, -1.0, -1.0])  # antipodal (source -z, target +z): half a turn about x
    k = axis / sine
    cross = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + sine * cross + (1.0 - cosine) * cross @ cross


def tool_axis_orientations(axes: ArrayLike) -> Array:
    """Orientations (K, 3, 3) whose tool axis (third column) is each of ``axes`` (K, 3), turned from "down"."""
    vectors = np.atleast_2d(np.asarray(axes, dtype=float))
    down = _down()
    rotations = [_turn(down[:, 2], v / np.linalg.norm(v)) @ down for v in vectors]
    return np.array(rotations)


def orientations_from_rpy(rpy: ArrayLike) -> Array:
    """Rotation matrices (K, 3, 3) from rows of roll, pitch, yaw (rad, xyz Euler)."""
    angles = np.atleast_2d(np.asarray(rpy, dtype=float))
    if angles.ndim != 2 or angles.shape[1] != 3 or angles.shape[0] == 0 or not np.all(np.isfinite(angles)):
        raise InvalidInputError(f"orientations are rows of 3 finite angles roll pitch yaw (rad), got shape {angles.shape}")
    return rpy_to_matrix(angles)


def orientation_count(spec: str) -> int | None:
    """How many orientations ``spec`` names, without making them: 1 for ``"down"``, N for ``"sphere:N"``,
    ``None`` for a file (or a bad spec: :func:`orientation_set` says what is wrong)."""
    text = spec.strip()
    if text == "down":
        return 1
    count = text.split(":", 1)[1] if text.startswith("sphere:") else ""
    return int(count) if count.isdigit() else None


def orientation_set(spec: str) -> Array:
    """Rotation matrices (K, 3, 3) for ``"down"``, ``"sphere:N"`` or a file of roll/pitch/yaw rows (see the module doc)."""
    text = spec.strip()
    if text == "down":
        return _down()[None]
    if text.startswith("sphere:"):
        count = text.split(":", 1)[1]
        if not count.isdigit() or int(count) < 1:
            raise InvalidInputError(f"sphere:N needs a positive integer N of tool axes, got {spec!r}")
        return tool_axis_orientations(fibonacci_axes(int(count)))
    path = Path(text)
    if not path.is_file():
        raise InvalidInputError(
            f"orientations {spec!r}: not 'down', 'sphere:N' or a file of roll pitch yaw rows (rad)"
        )
    rows = []
    for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
        content = line.split("#", 1)[0].replace(",", " ").split()
        if not content:
            continue
        try:
            values = [float(v) for v in content]
        except ValueError:
            raise InvalidInputError(f"{path}:{number}: expected three numbers roll pitch yaw (rad), got {line.strip()!r}") from None
        if len(values) != 3:
            raise InvalidInputError(f"{path}:{number}: expected three numbers roll pitch yaw (rad), got {len(values)}")
        rows.append(values)
    if not rows:
        raise InvalidInputError(f"{path} holds no roll pitch yaw rows")
    return orientations_from_rpy(rows)


def tip_positions(arm: Arm, q: ArrayLike) -> Array:
    """Tip positions (S, 3), m, of configurations ``q`` (S, n), for position or pose tasks."""
    points = []
    for configuration in np.atleast_2d(np.asarray(q, dtype=float)):
        value = np.asarray(arm.task(configuration), dtype=float)
        points.append(value[:3, 3] if value.shape == (4, 4) else value[:3])
    return np.array(points)


def workspace_samples(arm: Arm, count: int = WORKSPACE_SAMPLES, rng_seed: int = 0) -> Array:
    """Tip positions (count, 3), m, of random configurations inside the joint limits (reproducibly seeded).

    Joints without position limits are drawn from [-pi, pi].
    """
    if not (isinstance(count, (int, np.integer)) and count >= 2):
        raise InvalidInputError(f"the workspace estimate needs at least 2 samples, got {count!r}")
    lower = np.full(arm.n, -math.pi) if arm.limits.lower is None else np.maximum(arm.limits.lower, -math.pi)
    upper = np.full(arm.n, math.pi) if arm.limits.upper is None else np.minimum(arm.limits.upper, math.pi)
    rng = np.random.default_rng(rng_seed)
    return tip_positions(arm, lower + (upper - lower) * rng.random((int(count), arm.n)))


def reachable_box(arm: Arm, count: int = WORKSPACE_SAMPLES, rng_seed: int = 0) -> Array:
    """Bounds (3, 2) ``[[xmin, xmax], [ymin, ymax], [zmin, zmax]]``, m, of :func:`workspace_samples`."""
    points = workspace_samples(arm, count, rng_seed)
    return np.column_stack([points.min(axis=0), points.max(axis=0)])


def workspace_grid(arm: Arm, resolution: int, bounds: ArrayLike | None = None, *,
                   count: int = WORKSPACE_SAMPLES, rng_seed: int = 0) -> Array:
    """Tip positions (T, 3), m: a ``resolution``-per-side lattice over ``bounds`` (3, 2), x fastest.

    Without ``bounds`` the lattice spans :func:`reachable_box` and keeps only the
    points within one lattice spacing (or two median sample spacings, if larger) of a sampled tip
    position, so that it hugs the reachable workspace; with ``bounds`` every point is kept.
    """
    if not (isinstance(resolution, (int, np.integer)) and resolution >= 2):
        raise InvalidInputError(f"resolution must be an integer >= 2 (points per side), got {resolution!r}")
    if bounds is not None:
        box = np.asarray(bounds, dtype=float)
        if box.shape != (3, 2) or not np.all(np.isfinite(box)) or np.any(box[:, 0] > box[:, 1]):
            raise InvalidInputError("bounds must be [[xmin, xmax], [ymin, ymax], [zmin, zmax]] (m) with min <= max")
        return position_grid(*(np.linspace(low, high, int(resolution)) for low, high in box))
    from scipy.spatial import cKDTree

    samples = workspace_samples(arm, count, rng_seed)
    box = np.column_stack([samples.min(axis=0), samples.max(axis=0)])
    points = position_grid(*(np.linspace(low, high, int(resolution)) for low, high in box))
    tree = cKDTree(samples)
    neighbour = float(np.median(tree.query(samples, k=2)[0][:, 1]))
    spacing = float(np.max(box[:, 1] - box[:, 0])) / (int(resolution) - 1)
    distance = tree.query(points)[0]
    return points[distance <= max(spacing, 2.0 * neighbour)]


def pose_grid(positions: ArrayLike, orientations: ArrayLike) -> Array:
    """Pose targets (T K, 4, 4): every position (T, 3), m, with every orientation (K, 3, 3), position-major."""
    points = np.atleast_2d(np.asarray(positions, dtype=float))
    rotations = np.asarray(orientations, dtype=float)
    if rotations.shape == (3, 3):
        rotations = rotations[None]
    if points.ndim != 2 or points.shape[1] != 3:
        raise InvalidInputError(f"positions must have shape (T, 3) in m, got {points.shape}")
    if rotations.ndim != 3 or rotations.shape[1:] != (3, 3) or rotations.shape[0] == 0:
        raise InvalidInputError(f"orientations must have shape (K, 3, 3), got {rotations.shape}")
    poses = np.broadcast_to(np.eye(4), (points.shape[0], rotations.shape[0], 4, 4)).copy()
    poses[:, :, :3, :3] = rotations[None]
    poses[:, :, :3, 3] = points[:, None]
    return poses.reshape(-1, 4, 4)
