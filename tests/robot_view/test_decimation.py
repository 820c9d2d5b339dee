"""Decimation keeps the shape (a sphere stays a sphere) with the number of triangles asked for."""

from __future__ import annotations

import numpy as np
import pytest

from selfmotion.errors import InvalidInputError
from selfmotion.robot_view.decimation import cluster_to, cluster_vertices, decimate, merge_vertices
from selfmotion.robot_view.shapes import sphere


def volume(vertices, faces):
    """Enclosed volume by the divergence theorem (outward or inward orientation alike: absolute value)."""
    a, b, c = (vertices[faces[:, k]] for k in range(3))
    return abs(np.einsum("ij,ij->i", a, np.cross(b, c)).sum()) / 6.0


@pytest.fixture(scope="module")
def fine_sphere():
    return sphere(1.0, segments=96)


def test_the_fine_sphere_is_a_sphere(fine_sphere):
    vertices, faces = fine_sphere
    assert len(faces) > 4000
    np.testing.assert_allclose(np.linalg.norm(vertices, axis=1), 1.0, atol=1e-12)
    assert volume(vertices, faces) == pytest.approx(4.0 / 3.0 * np.pi, rel=2e-3)


def test_quadric_decimation_keeps_the_sphere(fine_sphere):
    vertices, faces = decimate(*fine_sphere, target_faces=400)
    assert 300 <= len(faces) <= 400 * 1.05
    assert faces.max() < len(vertices)
    np.testing.assert_allclose(np.linalg.norm(vertices, axis=1), 1.0, atol=0.02)
    assert volume(vertices, faces) == pytest.approx(4.0 / 3.0 * np.pi, rel=0.03)


def test_a_small_mesh_is_left_alone(fine_sphere):
    vertices, faces = sphere(1.0, segments=8)
    same_vertices, same_faces = decimate(vertices, faces, target_faces=10_000)
    np.testing.assert_array_equal(same_faces, faces)
    np.testing.assert_array_equal(same_vertices, vertices)


def test_merge_joins_the_vertices_a_mesh_loader_duplicates(fine_sphere):
    vertices, faces = fine_sphere
    soup = vertices[faces].reshape(-1, 3)  # every triangle with its own three vertices
    merged_vertices, merged_faces = merge_vertices(soup, np.arange(len(soup)).reshape(-1, 3))
    assert len(merged_vertices) == len(vertices) and len(merged_faces) == len(faces)
    np.testing.assert_allclose(merged_vertices[merged_faces], vertices[faces], atol=0)


def test_clustering_reaches_any_target_and_stays_near_the_surface(fine_sphere):
    vertices, faces = cluster_to(*fine_sphere, target_faces=300)
    assert 150 <= len(faces) <= 300
    np.testing.assert_allclose(np.linalg.norm(vertices, axis=1), 1.0, atol=0.1)
    assert len(np.unique(np.sort(faces, axis=1), axis=0)) == len(faces)  # no repeated triangle
    assert np.all((faces[:, 0] != faces[:, 1]) & (faces[:, 1] != faces[:, 2]) & (faces[:, 0] != faces[:, 2]))


def test_one_cell_per_vertex_changes_nothing():
    vertices, faces = sphere(1.0, segments=12)
    same_vertices, same_faces = cluster_vertices(vertices, faces, cell=1e-6)
    assert len(same_faces) == len(faces)
    np.testing.assert_allclose(same_vertices[same_faces], vertices[faces], atol=0)


def test_edge_collapse_that_stops_short_is_finished_by_clustering():
    """Disconnected triangles have only border edges: edge collapse cannot remove them, clustering can."""
    rng = np.random.default_rng(0)
    centres = rng.random((3000, 3))
    soup = (centres[:, None, :] + 1e-3 * rng.random((3000, 3, 3))).reshape(-1, 3)
    vertices, faces = decimate(soup, np.arange(len(soup)).reshape(-1, 3), target_faces=500)
    assert len(faces) <= 500


@pytest.mark.parametrize("faces, message", [([[0, 1, 5]], "outside"), ([[0, 1, 2]], "at least 4")])
def test_bad_meshes(faces, message):
    vertices = np.eye(3)
    with pytest.raises(InvalidInputError, match=message):
        decimate(vertices, faces, target_faces=4 if message == "outside" else 2)
