"""Triangulated solids: closed surfaces of the right size and volume."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from selfmotion.robot_view.shapes import box, capsule, capsule_between, cylinder, rotation_from_z, sphere


def volume(vertices, faces):
    a, b, c = (vertices[faces[:, k]] for k in range(3))
    return abs(np.einsum("ij,ij->i", a, np.cross(b, c)).sum()) / 6.0


def closed(faces):
    """Every edge is shared by exactly two triangles."""
    edges = np.sort(np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]), axis=1)
    _, counts = np.unique(edges, axis=0, return_counts=True)
    return bool(np.all(counts == 2))


def polygon_area(radius, segments=16):
    return segments / 2.0 * radius**2 * np.sin(2.0 * np.pi / segments)


def test_box():
    vertices, faces = box([0.1, 0.2, 0.3])
    assert closed(faces)
    assert volume(vertices, faces) == pytest.approx(0.2 * 0.4 * 0.6, rel=1e-12)
    np.testing.assert_allclose(np.ptp(vertices, axis=0), [0.2, 0.4, 0.6])


def test_cylinder_is_a_closed_prism():
    vertices, faces = cylinder(0.5, 2.0)
    assert closed(faces)
    assert volume(vertices, faces) == pytest.approx(polygon_area(0.5) * 4.0, rel=1e-12)


def test_sphere_and_capsule():
    vertices, faces = sphere(0.7)
    assert closed(faces)
    np.testing.assert_allclose(np.linalg.norm(vertices, axis=1), 0.7, atol=1e-12)
    assert volume(vertices, faces) == pytest.approx(4.0 / 3.0 * np.pi * 0.7**3, rel=0.08)
    vertices, faces = capsule(0.2, 1.0)
    assert closed(faces)
    np.testing.assert_allclose([vertices[:, 2].min(), vertices[:, 2].max()], [-1.2, 1.2])
    assert volume(vertices, faces) == pytest.approx(np.pi * 0.04 * 2.0 + 4.0 / 3.0 * np.pi * 0.008, rel=0.08)


unit = st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3).map(np.array).filter(lambda v: np.linalg.norm(v) > 1e-3)


@given(unit)
def test_rotation_from_z(direction):
    direction = direction / np.linalg.norm(direction)
    rotation = rotation_from_z(direction)
    np.testing.assert_allclose(rotation @ [0.0, 0.0, 1.0], direction, atol=1e-12)
    np.testing.assert_allclose(rotation.T @ rotation, np.eye(3), atol=1e-12)
    assert np.linalg.det(rotation) == pytest.approx(1.0)


@pytest.mark.parametrize("end", [[0.3, -0.2, 0.5], [0.0, 0.0, -1.0], [0.0, 0.0, 0.0]])
def test_capsule_between_two_points(end):
    start, end, radius = np.array([0.1, 0.2, 0.3]), np.array([0.1, 0.2, 0.3]) + end, 0.05
    vertices, faces = capsule_between(start, end, radius)
    assert closed(faces)
    axis = end - start
    t = np.clip((vertices - start) @ axis / max(axis @ axis, 1e-300), 0.0, 1.0)
    distance = np.linalg.norm(vertices - (start + t[:, None] * axis), axis=1)
    np.testing.assert_allclose(distance, radius, atol=1e-12)  # every vertex is on the capsule's surface
    if np.linalg.norm(axis) > 0:
        along = (vertices - start) @ axis / np.linalg.norm(axis)
        np.testing.assert_allclose([along.min(), along.max()], [-radius, np.linalg.norm(axis) + radius], atol=1e-12)
