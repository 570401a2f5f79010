"""Mesh geometry shared by the preview renderer, the visibility ID buffer and the binding rules' part areas."""

from __future__ import annotations

import numpy as np
from pxr import Usd, UsdGeom

__all__ = ["triangle_area", "triangulate", "world_triangles"]


def triangulate(counts: np.ndarray, indices: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Fan-triangulate polygons (vectorised).

    Returns triangles ``(T, 3)`` of point indices, the face id of each triangle, and ``(T, 3)`` corner
    indices into ``faceVertexIndices`` (for face-varying primvars).
    """
    counts = np.asarray(counts, np.int64)
    indices = np.asarray(indices, np.int64)
    if counts.sum() != len(indices):
        return np.zeros((0, 3), np.int64), np.zeros(0, np.int64), np.zeros((0, 3), np.int64)
    starts = np.cumsum(counts) - counts
    per = np.maximum(counts - 2, 0)
    face = np.repeat(np.arange(len(counts)), per)
    if not len(face):
        return np.zeros((0, 3), np.int64), face, np.zeros((0, 3), np.int64)
    first = np.repeat(np.cumsum(per) - per, per)
    k = np.arange(len(face)) - first + 1
    s0 = starts[face]
    corners = np.stack([s0, s0 + k, s0 + k + 1], 1)
    return indices[corners], face, corners


def world_triangles(prim: Usd.Prim, cache: UsdGeom.XformCache) -> np.ndarray:
    """World-space triangles ``(T, 3, 3)`` of a gprim or a GeomSubset (implicit gprims: their extent box)."""
    subset = UsdGeom.Subset(prim) if prim.IsA(UsdGeom.Subset) else None
    gprim = prim.GetParent() if subset else prim
    xf = np.asarray(cache.GetLocalToWorldTransform(gprim), np.float64)
    if gprim.IsA(UsdGeom.Mesh):
        mesh = UsdGeom.Mesh(gprim)
        pts = np.asarray(mesh.GetPointsAttr().Get() or [], np.float64).reshape(-1, 3)
        counts = np.asarray(mesh.GetFaceVertexCountsAttr().Get() or [], np.int64)
        idx = np.asarray(mesh.GetFaceVertexIndicesAttr().Get() or [], np.int64)
        if not len(pts) or not len(counts):
            return np.zeros((0, 3, 3))
        tris, face, _ = triangulate(counts, idx)
        if len(tris) and tris.max() >= len(pts):
            return np.zeros((0, 3, 3))
        if subset is not None:
            tris = tris[np.isin(face, np.asarray(subset.GetIndicesAttr().Get() or [], np.int64))]
        local = pts[tris]
    elif gprim.IsA(UsdGeom.Boundable):
        ext = UsdGeom.Boundable(gprim).ComputeExtent(Usd.TimeCode.Default())
        if not ext or len(ext) != 2:
            return np.zeros((0, 3, 3))
        lo, hi = np.asarray(ext[0], np.float64), np.asarray(ext[1], np.float64)
        c = np.array([[(hi if (i >> k) & 1 else lo)[k] for k in range(3)] for i in range(8)])
        quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
        local = np.array([[c[q[0]], c[q[j]], c[q[j + 1]]] for q in quads for j in (1, 2)])
    else:
        return np.zeros((0, 3, 3))
    return local @ xf[:3, :3] + xf[3, :3]


def triangle_area(tris: np.ndarray) -> float:
    """Total area of triangles ``(T, 3, 3)``."""
    return float(0.5 * np.linalg.norm(np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0]), axis=1).sum())
