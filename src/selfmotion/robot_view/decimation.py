"""Fewer triangles for the same shape: visual meshes light enough for a web page.

Decimation is quadric edge collapse (Garland and Heckbert 1997), as
implemented by the Fast-Quadric-Mesh-Simplification library through its
Python wrapper ``fast-simplification`` (MIT, a 0.3 MB wheel needing only
NumPy). Edge collapse needs a connected mesh, and mesh loaders (assimp) often
give each triangle its own three vertices, so coincident vertices are merged
first (:func:`merge_vertices`). Edge collapse keeps open borders and
non-manifold edges, which some robot meshes are full of (Baxter's forearm:
6k border edges, 2k edges shared by more than two triangles), so where it
stops short of the target (above ``CLUSTER_SLACK`` times it) the result is
then reduced by vertex clustering (:func:`cluster_vertices`: one vertex per
cell of a grid, its size found by bisection), which reduces anything but
keeps the shape less well.

Units are those of the vertices (m for URDF meshes).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import InvalidInputError, MissingDependencyError
from ..robots.base import Array

Faces = NDArray[np.int64]

#: Vertices closer than this (m) are one vertex.
MERGE_TOLERANCE = 1e-7
#: Edge collapse that leaves more than this many times the target is followed by vertex clustering.
CLUSTER_SLACK = 1.25


def as_mesh(vertices: ArrayLike, faces: ArrayLike) -> tuple[Array, Faces]:
    """Validated ``(vertices (V, 3) float, faces (F, 3) int)`` with every index in range."""
    points = np.asarray(vertices, dtype=float).reshape(-1, 3) if np.size(vertices) else np.zeros((0, 3))
    triangles = np.asarray(faces, dtype=np.int64).reshape(-1, 3) if np.size(faces) else np.zeros((0, 3), np.int64)
    if not np.all(np.isfinite(points)):
        raise InvalidInputError("mesh vertices contain NaN or infinite values")
    if triangles.size and (triangles.min() < 0 or triangles.max() >= len(points)):
        raise InvalidInputError(f"mesh faces index vertices outside 0..{len(points) - 1}")
    return points, triangles


def merge_vertices(vertices: ArrayLike, faces: ArrayLike, tolerance: float = MERGE_TOLERANCE) -> tuple[Array, Faces]:
    """One vertex for each group of vertices within ``tolerance``; triangles that collapse are dropped.

    Only vertices that some face uses are kept.
    """
    points, triangles = as_mesh(vertices, faces)
    if not len(triangles):
        return np.zeros((0, 3)), triangles
    keys = np.round(points / tolerance).astype(np.int64)
    _, first, inverse = np.unique(keys, axis=0, return_index=True, return_inverse=True)
    triangles = inverse.reshape(-1)[triangles]
    distinct = (triangles[:, 0] != triangles[:, 1]) & (triangles[:, 1] != triangles[:, 2]) & (triangles[:, 0] != triangles[:, 2])
    triangles = triangles[distinct]
    used, compact = np.unique(triangles, return_inverse=True)
    return points[first[used]], compact.reshape(-1, 3).astype(np.int64)


def cluster_vertices(vertices: ArrayLike, faces: ArrayLike, cell: float) -> tuple[Array, Faces]:
    """Vertex clustering: the vertices in each cube of side ``cell`` become their mean; collapsed and repeated
    triangles are dropped."""
    points, triangles = as_mesh(vertices, faces)
    if not cell > 0:
        raise InvalidInputError(f"the clustering cell must be positive, got {cell}")
    keys = np.floor((points - points.min(axis=0)) / cell).astype(np.int64)
    _, cluster = np.unique(keys, axis=0, return_inverse=True)
    cluster = cluster.reshape(-1)
    counts = np.bincount(cluster)
    centres = np.stack([np.bincount(cluster, weights=points[:, axis]) for axis in range(3)], axis=1) / counts[:, None]
    triangles = cluster[triangles]
    distinct = (triangles[:, 0] != triangles[:, 1]) & (triangles[:, 1] != triangles[:, 2]) & (triangles[:, 0] != triangles[:, 2])
    triangles = triangles[distinct]
    if len(triangles):
        _, unique_rows = np.unique(np.sort(triangles, axis=1), axis=0, return_index=True)
        triangles = triangles[np.sort(unique_rows)]
    used, compact = np.unique(triangles, return_inverse=True)
    return centres[used], compact.reshape(-1, 3).astype(np.int64)


def cluster_to(vertices: Array, faces: Faces, target_faces: int, iterations: int = 14) -> tuple[Array, Faces]:
    """Vertex clustering with the smallest cell (found by bisection) that leaves at most ``target_faces``."""
    extent = float(np.ptp(vertices, axis=0).max()) or 1.0
    small, large = extent * 1e-6, extent
    best = cluster_vertices(vertices, faces, large)
    for _ in range(iterations):
        middle = np.sqrt(small * large)
        candidate = cluster_vertices(vertices, faces, middle)
        if len(candidate[1]) <= target_faces:
            large, best = middle, candidate
        else:
            small = middle
    return best


def decimate(vertices: ArrayLike, faces: ArrayLike, target_faces: int) -> tuple[Array, Faces]:
    """The mesh with at most about ``target_faces`` triangles, by quadric edge collapse.

    A mesh already within the target is returned merged but otherwise unchanged.

    Raises:
        InvalidInputError: a malformed mesh or ``target_faces < 4``.
        MissingDependencyError: ``fast-simplification`` is not installed.
    """
    if int(target_faces) < 4:
        raise InvalidInputError(f"target_faces must be at least 4 (a tetrahedron), got {target_faces}")
    points, triangles = merge_vertices(vertices, faces)
    if len(triangles) <= target_faces:
        return points, triangles
    try:
        import fast_simplification  # type: ignore[import-untyped]  # no stubs
    except ImportError:
        raise MissingDependencyError(
            "decimating robot meshes needs fast-simplification: pip install fast-simplification"
        ) from None
    reduction = 1.0 - float(target_faces) / len(triangles)
    simplified, simplified_faces = fast_simplification.simplify(
        points.astype(np.float32), triangles.astype(np.int32), target_reduction=reduction,
    )
    points, triangles = np.asarray(simplified, dtype=float), np.asarray(simplified_faces, dtype=np.int64).reshape(-1, 3)
    if len(triangles) > CLUSTER_SLACK * target_faces:
        points, triangles = cluster_to(points, triangles, int(target_faces))
    return points, triangles
