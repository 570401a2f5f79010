"""Mesh geometry shared by the preview renderer and the visibility ID buffer (NumPy only)."""

from __future__ import annotations

import numpy as np

__all__ = ["triangulate"]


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
