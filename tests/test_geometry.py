"""Fan triangulation of polygon meshes."""

from __future__ import annotations

import numpy as np

from usd_text2mat.usd.geometry import triangulate


def test_a_quad_and_a_triangle_fan_into_three_triangles() -> None:
    tris, face, corners = triangulate(np.array([4, 3]), np.array([0, 1, 2, 3, 4, 5, 6]))
    assert tris.tolist() == [[0, 1, 2], [0, 2, 3], [4, 5, 6]]
    assert face.tolist() == [0, 0, 1]
    assert corners.tolist() == [[0, 1, 2], [0, 2, 3], [4, 5, 6]]  # face-vertex slots, for face-varying primvars


def test_counts_that_do_not_match_the_indices_give_nothing() -> None:
    tris, face, _ = triangulate(np.array([4]), np.array([0, 1, 2]))
    assert tris.shape == (0, 3) and face.shape == (0,)
