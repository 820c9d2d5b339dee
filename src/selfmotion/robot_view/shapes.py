"""Triangle meshes of simple solids: URDF primitives (box, sphere, cylinder) and capsules between two points.

Solids of revolution are built about the z axis, centred at the origin, from a
profile of (radius, height) points; units are those of the arguments (m).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ..errors import InvalidInputError
from ..robots.base import Array
from .decimation import Faces, merge_vertices

#: Points on each ring of a solid of revolution.
SEGMENTS = 16


def revolved(radii: ArrayLike, heights: ArrayLike, segments: int = SEGMENTS) -> tuple[Array, Faces]:
    """The surface swept by the profile ``(radii[k], heights[k])`` turning about z; rings of radius 0 are poles."""
    radii, heights = np.asarray(radii, dtype=float), np.asarray(heights, dtype=float)
    if radii.shape != heights.shape or radii.ndim != 1 or radii.size < 2 or np.any(radii < 0):
        raise InvalidInputError("a profile is two or more (radius >= 0, height) points")
    angles = 2.0 * np.pi * np.arange(segments) / segments
    rings = len(radii)
    vertices = np.stack([
        (radii[:, None] * np.cos(angles)).ravel(),
        (radii[:, None] * np.sin(angles)).ravel(),
        np.repeat(heights, segments),
    ], axis=1)
    ring, step = np.meshgrid(np.arange(rings - 1), np.arange(segments), indexing="ij")
    a = ring * segments + step
    b = ring * segments + (step + 1) % segments
    c, d = a + segments, b + segments
    faces = np.concatenate([np.stack([a, b, d], axis=-1).reshape(-1, 3), np.stack([a, d, c], axis=-1).reshape(-1, 3)])
    return merge_vertices(vertices, faces)  # poles: one vertex, their degenerate triangles dropped


def box(half_sides: ArrayLike) -> tuple[Array, Faces]:
    """A box centred at the origin with half side lengths ``half_sides`` (3,)."""
    half = np.asarray(half_sides, dtype=float).reshape(3)
    corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], dtype=float) * half
    faces = np.array([
        [0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
        [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3],
    ], dtype=np.int64)
    return corners, faces


def sphere(radius: float, segments: int = SEGMENTS) -> tuple[Array, Faces]:
    """A sphere of radius ``radius`` centred at the origin."""
    polar = np.linspace(0.0, np.pi, segments // 2 + 1)
    return revolved(radius * np.sin(polar), -radius * np.cos(polar), segments)


def cylinder(radius: float, half_length: float, segments: int = SEGMENTS) -> tuple[Array, Faces]:
    """A closed cylinder along z, from ``-half_length`` to ``+half_length``."""
    return revolved([0.0, radius, radius, 0.0], [-half_length, -half_length, half_length, half_length], segments)


def capsule(radius: float, half_length: float, segments: int = SEGMENTS) -> tuple[Array, Faces]:
    """A cylinder along z of half length ``half_length`` capped by two hemispheres of radius ``radius``."""
    polar = np.linspace(0.0, np.pi / 2.0, segments // 4 + 1)
    bottom_r, bottom_z = radius * np.sin(polar), -half_length - radius * np.cos(polar)
    return revolved(np.concatenate([bottom_r, bottom_r[::-1]]),
                    np.concatenate([bottom_z, -bottom_z[::-1]]), segments)


def rotation_from_z(direction: Array) -> Array:
    """A rotation taking the z axis to the unit vector ``direction``."""
    z = np.array([0.0, 0.0, 1.0])
    axis = np.cross(z, direction)
    sin, cos = np.linalg.norm(axis), float(direction @ z)
    if sin < 1e-12:
        return np.eye(3) if cos > 0 else np.diag([1.0, -1.0, -1.0])
    k = axis / sin
    skew = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + sin * skew + (1.0 - cos) * skew @ skew


def capsule_between(start: ArrayLike, end: ArrayLike, radius: float, segments: int = SEGMENTS) -> tuple[Array, Faces]:
    """A capsule of radius ``radius`` whose axis runs from ``start`` to ``end`` (a sphere if they coincide)."""
    start, end = np.asarray(start, dtype=float), np.asarray(end, dtype=float)
    axis = end - start
    length = float(np.linalg.norm(axis))
    if length < 1e-9:
        vertices, faces = sphere(radius, segments)
        return vertices + start, faces
    vertices, faces = capsule(radius, length / 2.0, segments)
    return vertices @ rotation_from_z(axis / length).T + (start + end) / 2.0, faces
