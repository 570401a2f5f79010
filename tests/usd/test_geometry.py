"""Fan triangulation of polygon meshes, and gprims' geometry read one by one or many together."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from pxr import Usd, UsdGeom

from usd_text2mat.usd.geometry import gprim_geometry, gprims_geometry, triangulate

from ..helpers import cube_mesh


def test_a_quad_and_a_triangle_fan_into_three_triangles() -> None:
    tris, face, corners = triangulate(np.array([4, 3]), np.array([0, 1, 2, 3, 4, 5, 6]))
    assert tris.tolist() == [[0, 1, 2], [0, 2, 3], [4, 5, 6]]
    assert face.tolist() == [0, 0, 1]
    assert corners.tolist() == [[0, 1, 2], [0, 2, 3], [4, 5, 6]]  # face-vertex slots, for face-varying primvars


def test_counts_that_do_not_match_the_indices_give_nothing() -> None:
    tris, face, _ = triangulate(np.array([4]), np.array([0, 1, 2]))
    assert tris.shape == (0, 3) and face.shape == (0,)


def test_many_gprims_read_together_give_each_its_own_geometry(tmp_path: Path) -> None:
    """gprims_geometry (one triangulation and smoothing pass for all) gives what gprim_geometry gives each: a
    smooth subdivision cube, a faceted one, a malformed mesh (None) and an implicit sphere."""
    stage = Usd.Stage.CreateNew(str(tmp_path / "many.usda"))
    cube_mesh(stage, "/Smooth")
    flat = cube_mesh(stage, "/Flat", offset=(3, 0, 0))
    flat.CreateSubdivisionSchemeAttr(UsdGeom.Tokens.none)
    broken = cube_mesh(stage, "/Broken")
    broken.CreateFaceVertexIndicesAttr([0, 1, 2, 99])
    broken.CreateFaceVertexCountsAttr([4])
    UsdGeom.Sphere.Define(stage, "/Ball")
    prims = [stage.GetPrimAtPath(p) for p in ("/Smooth", "/Flat", "/Broken", "/Ball")]
    together = gprims_geometry(prims)
    for prim, got in zip(prims, together, strict=True):
        alone = gprim_geometry(prim)
        if alone is None:
            assert got is None, prim.GetPath()
            continue
        assert got is not None
        for a, b in zip(alone, got, strict=True):
            assert (a is None and b is None) or np.array_equal(a, b), prim.GetPath()
    assert together[0] is not None and together[0].normals is not None and together[1].normals is None
    assert together[2] is None  # 4 corners claimed, 4 given, but an index past the points


def test_an_index_only_a_degenerate_face_uses_does_not_drop_the_mesh(tmp_path: Path) -> None:
    """Indices that make no triangle (a two-corner face) are not read, as gprim_geometry has it; an index below
    zero that a triangle uses drops the mesh in both."""
    stage = Usd.Stage.CreateNew(str(tmp_path / "odd.usda"))
    unused = cube_mesh(stage, "/Unused")
    unused.CreateFaceVertexCountsAttr([4] * 6 + [2])
    unused.CreateFaceVertexIndicesAttr([0, 1, 3, 2, 4, 6, 7, 5, 0, 4, 5, 1, 2, 3, 7, 6, 0, 2, 6, 4, 1, 5, 7, 3, 0, 99])
    neg = cube_mesh(stage, "/Negative")
    neg.CreateFaceVertexIndicesAttr([0, 1, 3, -2, 4, 6, 7, 5, 0, 4, 5, 1, 2, 3, 7, 6, 0, 2, 6, 4, 1, 5, 7, 3])
    prims = [stage.GetPrimAtPath("/Unused"), stage.GetPrimAtPath("/Negative"), stage.GetPrimAtPath("/Unused")]
    got = gprims_geometry(prims)
    assert gprim_geometry(prims[0]) is not None and got[0] is not None and len(got[0].tris) == 12
    assert gprim_geometry(prims[1]) is None and got[1] is None
    assert got[2] is not None and np.array_equal(got[2].tris, got[0].tris)  # the meshes after a dropped one
