"""Mesh geometry shared by the preview renderer, the lookdev page's scene, the visibility ID buffer and the
binding rules' part areas."""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
from pxr import Usd, UsdGeom

__all__ = [
    "GprimGeometry",
    "gprim_geometry",
    "gprims_geometry",
    "implicit_mesh",
    "mesh_normals",
    "smooth_normals",
    "triangle_area",
    "triangulate",
    "world_triangles",
]


class GprimGeometry(NamedTuple):
    """A gprim's local triangles: points ``(P, 3)``, triangles ``(T, 3)``, the face each came from, authored or
    smooth normals per corner ``(T, 3, 3)`` (None: faceted), and corners' face-vertex indices ``(T, 3)``."""

    points: np.ndarray
    tris: np.ndarray
    face_of: np.ndarray
    normals: np.ndarray | None
    corners: np.ndarray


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


def mesh_normals(mesh: UsdGeom.Mesh, tris: np.ndarray, face: np.ndarray, corners: np.ndarray) -> np.ndarray | None:
    """Authored normals per triangle corner ``(T, 3, 3)``, honouring their interpolation, or None."""
    pv = UsdGeom.PrimvarsAPI(mesh.GetPrim()).GetPrimvar("normals")
    if pv and pv.HasAuthoredValue():
        values, interp = pv.ComputeFlattened(), pv.GetInterpolation()
    else:
        attr = mesh.GetNormalsAttr()
        values, interp = (attr.Get(), mesh.GetNormalsInterpolation()) if attr.HasAuthoredValue() else (None, "")
    if values is None or not len(values):
        return None
    n = np.asarray(values, np.float64)
    pick = {
        UsdGeom.Tokens.faceVarying: corners,
        UsdGeom.Tokens.vertex: tris,
        UsdGeom.Tokens.varying: tris,
        UsdGeom.Tokens.uniform: np.repeat(face[:, None], 3, 1),
    }.get(interp)
    if pick is None or not len(pick) or pick.max() >= len(n):
        return None
    return n[pick]


def smooth_normals(points: np.ndarray, tris: np.ndarray) -> np.ndarray:
    """Area-weighted vertex normals, per triangle corner ``(T, 3, 3)``: how a subdivision surface's control
    cage is shaded smooth (the limit surface's normals, approximately; silhouettes keep the cage's polygons)."""
    p = points[tris]
    fn = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])  # length = 2 x area: the weighting
    vn = np.zeros_like(points)
    for k in range(3):
        np.add.at(vn, tris[:, k], fn)
    vn /= np.maximum(np.linalg.norm(vn, axis=1, keepdims=True), 1e-12)
    return vn[tris]


def implicit_mesh(prim: Usd.Prim) -> tuple[np.ndarray, np.ndarray] | None:
    import trimesh  # ~0.3 s: only for implicit gprims (Cube, Sphere...), which few stages have

    t = prim.GetTypeName()
    if t == "Cube":
        s = UsdGeom.Cube(prim).GetSizeAttr().Get() or 2.0
        m = trimesh.creation.box(extents=(s, s, s))
    elif t == "Sphere":
        m = trimesh.creation.icosphere(subdivisions=3, radius=UsdGeom.Sphere(prim).GetRadiusAttr().Get() or 1.0)
    elif t in ("Cylinder", "Cone", "Capsule"):
        g = {"Cylinder": UsdGeom.Cylinder, "Cone": UsdGeom.Cone, "Capsule": UsdGeom.Capsule}[t](prim)
        r, h = g.GetRadiusAttr().Get() or 1.0, g.GetHeightAttr().Get() or 2.0
        axis = g.GetAxisAttr().Get() or "Z"
        maker = {
            "Cylinder": trimesh.creation.cylinder,
            "Cone": trimesh.creation.cone,
            "Capsule": trimesh.creation.capsule,
        }[t]
        m = maker(radius=r, height=h)  # type: ignore[operator]
        if t == "Cone":
            m.apply_translation((0, 0, -h / 2))
        if axis == "X":
            m.apply_transform(np.array([[0, 0, 1, 0], [0, 1, 0, 0], [-1, 0, 0, 0], [0, 0, 0, 1]], float))  # +90 deg, y
        elif axis == "Y":
            m.apply_transform(np.array([[1, 0, 0, 0], [0, 0, 1, 0], [0, -1, 0, 0], [0, 0, 0, 1]], float))  # -90 deg, x
    else:
        return None
    return np.asarray(m.vertices, np.float64), np.asarray(m.faces, np.int64)


def gprim_geometry(prim: Usd.Prim) -> GprimGeometry | None:
    """Local points, triangles, face id per triangle, corner normals and corner face-vertex indices of a Mesh or
    implicit gprim."""

    if prim.IsA(UsdGeom.Mesh):
        mesh = UsdGeom.Mesh(prim)
        pts = mesh.GetPointsAttr().Get()
        counts = mesh.GetFaceVertexCountsAttr().Get()
        idx = mesh.GetFaceVertexIndicesAttr().Get()
        if not pts or not counts or not idx:
            return None
        tris, face_of, corners = triangulate(np.asarray(counts), np.asarray(idx))
        points = np.asarray(pts, np.float64)
        if not len(tris) or tris.max() >= len(points) or tris.min() < 0:
            return None
        normals = mesh_normals(mesh, tris, face_of, corners)
        if normals is None and mesh.GetSubdivisionSchemeAttr().Get() != UsdGeom.Tokens.none:
            normals = smooth_normals(points, tris)  # a subdivision surface (USD's default): smooth, not faceted
        return GprimGeometry(points, tris, face_of, normals, corners)
    g = implicit_mesh(prim)
    if g is None:
        return None
    points, tris = g
    return GprimGeometry(points, tris, np.arange(len(tris)), None, tris)


def gprims_geometry(prims: Sequence[Usd.Prim]) -> list[GprimGeometry | None]:
    """:func:`gprim_geometry` of many gprims, the same values, with the meshes' arrays read one by one but
    triangulated and smoothed in one pass over all of them (a stage of many small meshes spends its time in
    per-call overhead, not in the arithmetic)."""
    out: list[GprimGeometry | None] = [None] * len(prims)
    batch: list[tuple[int, UsdGeom.Mesh, np.ndarray, np.ndarray, np.ndarray]] = []
    for i, prim in enumerate(prims):
        if not prim.IsA(UsdGeom.Mesh):
            out[i] = gprim_geometry(prim)
            continue
        mesh = UsdGeom.Mesh(prim)
        pts, counts, idx = (a.Get() for a in (mesh.GetPointsAttr(), mesh.GetFaceVertexCountsAttr(),
                                                mesh.GetFaceVertexIndicesAttr()))  # fmt: skip
        if pts and counts and idx:
            batch.append(
                (i, mesh, np.asarray(pts, np.float64), np.asarray(counts, np.int64), np.asarray(idx, np.int64))
            )
    batch = [b for b in batch if _well_formed(b[2], b[3], b[4])]
    if not batch:
        return out
    return _triangulated(batch, out)


def _triangulated(
    batch: list[tuple[int, UsdGeom.Mesh, np.ndarray, np.ndarray, np.ndarray]], out: list[GprimGeometry | None]
) -> list[GprimGeometry | None]:
    """The batch's meshes triangulated and smoothed together into ``out`` (a mesh whose triangles reach past its
    points, or below them, is None, as :func:`gprim_geometry` has it)."""
    n_pts = np.array([len(b[2]) for b in batch])
    n_idx = np.array([len(b[4]) for b in batch])
    pt0, ix0 = np.cumsum(n_pts) - n_pts, np.cumsum(n_idx) - n_idx
    points = np.concatenate([b[2] for b in batch])
    counts = np.concatenate([b[3] for b in batch])
    indices = np.concatenate([b[4] for b in batch]) + np.repeat(pt0, n_idx)
    tris, face, corners = triangulate(counts, indices)
    n_faces = np.array([len(b[3]) for b in batch])
    f0 = np.cumsum(n_faces) - n_faces
    n_tris = np.add.reduceat(np.maximum(counts - 2, 0), f0)
    t0 = np.cumsum(n_tris) - n_tris
    has = n_tris > 0
    lo, hi = np.zeros(len(batch), np.int64), np.zeros(len(batch), np.int64)
    if len(tris):
        lo[has] = np.minimum.reduceat(tris.min(axis=1), t0[has]) - pt0[has]
        hi[has] = np.maximum.reduceat(tris.max(axis=1), t0[has]) - pt0[has]
    bad = has & ((lo < 0) | (hi >= n_pts))
    if bad.any():  # indices outside a mesh's own points: without those meshes (None), so none reads another's
        return _triangulated([b for b, drop in zip(batch, bad, strict=True) if not drop], out)
    smooth = smooth_normals(points, tris) if len(tris) else np.zeros((0, 3, 3))
    for k, (i, mesh, pts, _, _) in enumerate(batch):
        if not n_tris[k]:
            continue
        rows = slice(t0[k], t0[k] + n_tris[k])
        local, face_k, corners_k = tris[rows] - pt0[k], face[rows] - f0[k], corners[rows] - ix0[k]
        normals = mesh_normals(mesh, local, face_k, corners_k)
        if normals is None and mesh.GetSubdivisionSchemeAttr().Get() != UsdGeom.Tokens.none:
            normals = smooth[rows]  # each mesh's own points only: the smoothing never crosses meshes
        out[i] = GprimGeometry(pts, local, face_k, normals, corners_k)
    return out


def _well_formed(points: np.ndarray, counts: np.ndarray, indices: np.ndarray) -> bool:
    """Whether a mesh's face counts add up to its vertex indices (what triangulate needs)."""
    return int(counts.sum()) == len(indices)
