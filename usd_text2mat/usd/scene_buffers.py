"""A stage's drawable geometry as the lookdev page draws it: one buffer per distinct gprim, drawn at every place
it stands, with the prim path of each place and each part (``docs/lookdev.md`` documents the format).

Every gprim the default predicate reaches (instance proxies included, guide purpose and invisible prims left
out) becomes triangles de-indexed per corner (positions, and normals where the mesh has them or is a
subdivision surface), grouped by part: the whole gprim, or its bound GeomSubsets and the rest. Gprims inside
native instances are read once per prototype gprim and listed with every instance's proxy path and matrix, so
the page draws one mesh many times (the intent-vfx layout's 1,000 teapots are one mesh); a PointInstancer's
prototype gprims are drawn at each of its points, with the prototype gprim's path. Each part carries the look it
resolves to now - UsdPreviewSurface's constants, else ``displayColor`` - as the page's starting material.

Gprims drawn at one place each are baked into world space and merged, per starting look, into meshes of up to
:data:`MERGE_TRIANGLES` triangles whose parts carry their own prim paths (``merged``): a stage of 10,000 small
meshes is a handful of draw calls, and the page gives a part a material of its own when a look is tried on it.
"""

from __future__ import annotations

import base64
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from pxr import Gf, Usd, UsdGeom, UsdShade

from .geometry import GprimGeometry, gprims_geometry

__all__ = [
    "FORMAT",
    "MERGE_TRIANGLES",
    "PartLook",
    "SceneBuffers",
    "SceneMesh",
    "ScenePart",
    "merge_singles",
    "part_look",
    "part_looks",
    "scene_buffers",
]

FORMAT = "usd_text2mat.scene/2"
#: Triangles at most in one merged mesh (a click's ray tests every triangle of a merged mesh it reaches).
MERGE_TRIANGLES = 1 << 18


@dataclass(frozen=True, slots=True)
class PartLook:
    """A part's look as the page starts it: base colour (linear), metalness, roughness, opacity."""

    color: tuple[float, float, float] = (0.5, 0.5, 0.5)
    metallic: float = 0.0
    roughness: float = 0.5
    opacity: float = 1.0


@dataclass(frozen=True, slots=True)
class ScenePart:
    """Triangles ``start .. start + count`` of a mesh: a GeomSubset (``name``) or the gprim itself (``""``); in a
    merged mesh, the part's own prim ``path`` (else "": the place's path, and the subset's name below it)."""

    name: str
    start: int
    count: int
    look: PartLook
    path: str = ""


@dataclass
class SceneMesh:
    """One gprim's triangles, and every place it is drawn: (the prim path there, its 4x4 world matrix); or, when
    ``merged``, the world-space triangles of gprims drawn once each, every part with its own path."""

    positions: np.ndarray  # (T * 3, 3) float32
    normals: np.ndarray | None  # (T * 3, 3) float32, or None: faceted
    parts: list[ScenePart]
    instances: list[tuple[str, list[float]]] = field(default_factory=list)
    merged: bool = False
    _shared: tuple[np.ndarray, np.ndarray | None, np.ndarray] | None = field(default=None, repr=False, compare=False)

    def indexed(self) -> tuple[np.ndarray, np.ndarray | None, np.ndarray]:
        """The triangles as the page receives them: each distinct corner (position and normal) once, and three
        indices into them per triangle - a smooth mesh's corners share vertices, so the page shades each once
        (a software GL's frame of many instances is bound by vertex shading)."""
        if self._shared is None:
            rows = self.positions if self.normals is None else np.hstack([self.positions, self.normals])
            rows = np.ascontiguousarray(rows, np.float32)
            keys = rows.view(np.dtype((np.void, rows.dtype.itemsize * rows.shape[1]))).ravel()
            _, first, inverse = np.unique(keys, return_index=True, return_inverse=True)
            normals = None if self.normals is None else self.normals[first]
            self._shared = (self.positions[first], normals, inverse.astype(np.uint32).ravel())
        return self._shared

    def to_json_dict(self) -> dict[str, Any]:
        def b64(a: np.ndarray) -> str:
            return base64.b64encode(np.ascontiguousarray(a, np.float32).tobytes()).decode("ascii")

        def part(p: ScenePart) -> dict[str, Any]:
            return {"name": p.name, "start": p.start, "count": p.count, **({"path": p.path} if p.path else {}),
                    **_look_json(p.look)}  # fmt: skip

        positions, normals, indices = self.indexed()
        return {
            "positions": b64(positions),
            "normals": b64(normals) if normals is not None else None,
            "indices": base64.b64encode(np.ascontiguousarray(indices, "<u4").tobytes()).decode("ascii"),
            "parts": [part(p) for p in self.parts],
            "instances": [{"path": path, "matrix": m} for path, m in self.instances],
            **({"merged": True} if self.merged else {}),
        }


@dataclass
class SceneBuffers:
    """Everything the page draws: the up axis, meshes, and the totals it reports (``prims``: gprim places)."""

    up: str
    meshes: list[SceneMesh]
    prims: int

    @property
    def geometry_bytes(self) -> int:
        """The base64 bytes the meshes' positions, normals and indices take in :meth:`to_json_dict`."""
        arrays = [a for m in self.meshes for a in m.indexed() if a is not None]
        return sum(4 * ((a.size * 4 + 2) // 3) for a in arrays)

    @property
    def triangles(self) -> int:
        return sum(len(m.positions) // 3 * len(m.instances) for m in self.meshes)

    def to_json_dict(self) -> dict[str, Any]:
        return {
            "format": FORMAT,
            "up": self.up,
            "meshes": [m.to_json_dict() for m in self.meshes],
            "prims": self.prims,
            "triangles": self.triangles,
        }


def _look_json(look: PartLook) -> dict[str, Any]:
    return {"color": list(look.color), "metallic": look.metallic, "roughness": look.roughness, "opacity": look.opacity}


def _input(shader: UsdShade.Shader, name: str, default: Any) -> Any:
    inp = shader.GetInput(name)
    value = inp.Get() if inp else None
    return default if value is None else value


def part_look(prim: Usd.Prim) -> PartLook:
    """The look ``prim`` (a gprim or subset) resolves to: its material's UsdPreviewSurface constants, else the
    gprim's ``displayColor``, else grey."""
    mat, _ = UsdShade.MaterialBindingAPI(prim).ComputeBoundMaterial()
    return _look(prim, mat, {})


def part_looks(prims: list[Usd.Prim]) -> list[PartLook]:
    """:func:`part_look` of many prims: their bindings resolved in one call, each material's look read once."""
    if not prims:
        return []
    mats, _ = UsdShade.MaterialBindingAPI.ComputeBoundMaterials(prims)
    seen: dict[str, PartLook | None] = {}
    return [_look(prim, mat, seen) for prim, mat in zip(prims, mats, strict=True)]


def _look(prim: Usd.Prim, mat: UsdShade.Material, seen: dict[str, PartLook | None]) -> PartLook:
    """The look of ``prim`` bound to ``mat`` (``seen``: the looks of materials read before, by path)."""
    if mat:
        key = str(mat.GetPath())
        if key not in seen:
            seen[key] = _surface_look(mat)
        look = seen[key]
        if look is not None:
            return look
    gprim = prim.GetParent() if prim.IsA(UsdGeom.Subset) else prim
    colors = UsdGeom.Gprim(gprim).GetDisplayColorAttr().Get() if gprim.IsA(UsdGeom.Gprim) else None
    if colors is not None and len(colors):
        c = colors[0]
        return PartLook((float(c[0]), float(c[1]), float(c[2])))
    return PartLook()


def _surface_look(mat: UsdShade.Material) -> PartLook | None:
    """A material's UsdPreviewSurface constants, or None (no UsdPreviewSurface: the gprim's colour shows)."""
    source = mat.ComputeSurfaceSource()[0]
    if not source or source.GetIdAttr().Get() != "UsdPreviewSurface":
        return None
    c = _input(source, "diffuseColor", Gf.Vec3f(0.18, 0.18, 0.18))
    return PartLook(
        (float(c[0]), float(c[1]), float(c[2])),
        float(_input(source, "metallic", 0.0)),
        float(_input(source, "roughness", 0.5)),
        float(_input(source, "opacity", 1.0)),
    )


def _hidden_here(prim: Usd.Prim) -> bool:
    """Whether ``prim`` itself makes its subtree undrawn: its own visibility is invisible, or its own purpose guide
    or proxy. Invisibility is inherited, and the walk draws nothing below a guide or proxy prim (it prunes at
    the first such prim, with no ancestor lookups)."""
    img = UsdGeom.Imageable(prim)
    if img.GetVisibilityAttr().Get() == UsdGeom.Tokens.invisible:
        return True
    return img.GetPurposeAttr().Get() in (UsdGeom.Tokens.guide, UsdGeom.Tokens.proxy)


def _walk(root: Usd.Prim) -> Iterator[Usd.Prim]:
    """The imageable prims under ``root`` (itself included, instance proxies too) that are drawn."""
    it = iter(Usd.PrimRange(root, Usd.TraverseInstanceProxies(Usd.PrimDefaultPredicate)))
    for prim in it:
        if prim.IsA(UsdGeom.Imageable) and _hidden_here(prim):
            it.PruneChildren()
            continue
        yield prim
        if prim.IsA(UsdGeom.PointInstancer):
            it.PruneChildren()  # its prototypes are drawn where its points place them, not where they are defined


def _mesh(prim: Usd.Prim, geo: GprimGeometry | None, look: PartLook) -> SceneMesh | None:
    """A gprim's mesh from its geometry: its bound face subsets first, each a part, then the rest (``look``)."""
    if geo is None or not len(geo.tris):
        return None
    subsets = [s for s in UsdGeom.Subset.GetAllGeomSubsets(UsdGeom.Imageable(prim)) if _part(s)]
    if not subsets:  # most gprims: the whole gprim is one part
        positions = geo.points[geo.tris].reshape(-1, 3).astype(np.float32)
        normals = geo.normals.reshape(-1, 3).astype(np.float32) if geo.normals is not None else None
        return SceneMesh(positions, normals, [ScenePart("", 0, len(geo.tris), look)])
    order: list[np.ndarray] = []
    parts: list[ScenePart] = []
    taken = np.zeros(len(geo.tris), bool)
    start = 0
    for s in subsets:
        ids = np.asarray(s.GetIndicesAttr().Get() or [], np.int64)
        tri_ids = np.nonzero(np.isin(geo.face_of, ids) & ~taken)[0]
        if not len(tri_ids):
            continue
        taken[tri_ids] = True
        order.append(tri_ids)
        parts.append(ScenePart(s.GetPrim().GetName(), start, len(tri_ids), part_look(s.GetPrim())))
        start += len(tri_ids)
    rest = np.nonzero(~taken)[0]
    if len(rest):
        order.append(rest)
        parts.append(ScenePart("", start, len(rest), look))
    tri_order = np.concatenate(order)
    positions = geo.points[geo.tris[tri_order]].reshape(-1, 3).astype(np.float32)
    normals = geo.normals[tri_order].reshape(-1, 3).astype(np.float32) if geo.normals is not None else None
    return SceneMesh(positions, normals, parts)


def _part(subset: UsdGeom.Subset) -> bool:
    """A subset of faces (a part a look can be bound to, as the Teapot's Lid and Spout are): the page tells it
    apart; the first subset that claims a face keeps it."""
    return subset.GetElementTypeAttr().Get() in (None, UsdGeom.Tokens.face)


#: A place a gprim is drawn: the gprim, the key its mesh is read once under (its prototype gprim's path inside a
#: native instance), and its 4x4 world matrix (USD's row-vector form).
Place = tuple[Usd.Prim, str, np.ndarray]


def scene_buffers(stage: Usd.Stage) -> SceneBuffers:
    """The drawable geometry of ``stage`` (see the module docstring): every place a gprim is drawn, then each
    distinct gprim's mesh read once (all of them together: :func:`~usd_text2mat.usd.geometry.gprims_geometry`)."""
    xc = UsdGeom.XformCache(Usd.TimeCode.Default())
    places: list[Place] = []
    for prim in _walk(stage.GetPseudoRoot()):
        if prim.IsA(UsdGeom.PointInstancer):
            places += _point_instances(UsdGeom.PointInstancer(prim), xc)
        elif prim.IsA(UsdGeom.Gprim):
            places.append((prim, _key(prim), np.asarray(xc.GetLocalToWorldTransform(prim), np.float64)))
    first: dict[str, Usd.Prim] = {}
    for prim, key, _ in places:
        first.setdefault(key, prim)
    prims = list(first.values())
    by_key = {
        key: _mesh(prim, geo, look)
        for key, prim, geo, look in zip(first, prims, gprims_geometry(prims), part_looks(prims), strict=True)
    }
    for prim, key, world in places:
        mesh = by_key[key]
        if mesh is not None:
            mesh.instances.append((str(prim.GetPath()), world.reshape(-1).tolist()))
    up = "Z" if UsdGeom.GetStageUpAxis(stage) == UsdGeom.Tokens.z else "Y"
    meshes = [m for m in by_key.values() if m is not None]
    return SceneBuffers(up, merge_singles(meshes), sum(len(m.instances) for m in meshes))


IDENTITY = [float(v) for v in np.eye(4).reshape(-1)]


def merge_singles(meshes: list[SceneMesh]) -> list[SceneMesh]:
    """``meshes`` with those drawn at one place baked into world space (all together) and merged per starting look
    (module doc); the rest as they are."""
    out = [m for m in meshes if len(m.instances) != 1]
    singles = [m for m in meshes if len(m.instances) == 1]
    if not singles:
        return out
    corners = np.array([len(m.positions) for m in singles])
    which = np.repeat(np.arange(len(singles)), corners)  # the single each corner belongs to
    worlds = np.array([m.instances[0][1] for m in singles], np.float64).reshape(-1, 4, 4)
    local = np.concatenate([m.positions for m in singles]).astype(np.float64)
    faceted = np.concatenate([np.zeros((len(m.positions), 3)) if m.normals is None else m.normals for m in singles])
    mirrored = np.linalg.det(worlds[:, :3, :3]) < 0
    if mirrored.any():  # a mirror turns the triangles' winding: swap two corners so that they face out again
        swap = np.repeat(mirrored, corners).reshape(-1, 3)[:, 0]
        for a in (local, faceted):
            tri = a.reshape(-1, 3, 3)
            tri[swap] = tri[swap][:, [0, 2, 1]]
    positions = np.einsum("ni,nij->nj", local, worlds[which, :3, :3]) + worlds[which, 3, :3]
    # the inverse transpose (a pseudo-inverse: a gprim scaled flat on one axis still draws, as it did unmerged)
    normals = np.einsum("ni,nji->nj", faceted, np.linalg.pinv(worlds[:, :3, :3])[which])
    flat = np.repeat(np.array([m.normals is None for m in singles]), corners)
    normals[flat] = _face_normals(positions[flat])
    lengths = np.linalg.norm(normals, axis=1, keepdims=True)
    normals /= np.where(lengths > 0, lengths, 1.0)
    corner0 = np.cumsum(corners) - corners
    batches: dict[PartLook, list[tuple[int, int, str, str]]] = {}  # look -> (first corner, corners, path, name)
    for m, c0 in zip(singles, corner0, strict=True):
        path = m.instances[0][0]
        for p in m.parts:
            named = f"{path}/{p.name}" if p.name else path
            batches.setdefault(p.look, []).append((int(c0) + p.start * 3, p.count * 3, named, p.name))
    for look, items in batches.items():
        start = 0
        while start < len(items):
            end, tris = start, 0
            while end < len(items) and (end == start or tris + items[end][1] // 3 <= MERGE_TRIANGLES):
                tris += items[end][1] // 3
                end += 1
            out.append(_batch(look, items[start:end], positions, normals))
            start = end
    return out


def _batch(
    look: PartLook, items: list[tuple[int, int, str, str]], positions: np.ndarray, normals: np.ndarray
) -> SceneMesh:
    """One merged mesh of ``items`` (first corner, corners, path, name) of the baked ``positions``/``normals``."""
    rows = np.concatenate([np.arange(c0, c0 + n) for c0, n, _, _ in items])
    parts, at = [], 0
    for _, n, path, name in items:
        parts.append(ScenePart(name, at, n // 3, look, path))
        at += n // 3
    return SceneMesh(
        positions[rows].astype(np.float32), normals[rows].astype(np.float32), parts, [("", IDENTITY)], True
    )


def _face_normals(pos: np.ndarray) -> np.ndarray:
    """Each de-indexed triangle's normal at its three corners (a faceted mesh's)."""
    tri = pos.reshape(-1, 3, 3)
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    return np.repeat(n, 3, axis=0)


def _key(prim: Usd.Prim) -> str:
    """What a gprim's mesh is read once under: its prototype gprim's path inside a native instance, else its own."""
    return str(prim.GetPrimInPrototype().GetPath()) if prim.IsInstanceProxy() else str(prim.GetPath())


def _point_instances(pi: UsdGeom.PointInstancer, xc: UsdGeom.XformCache) -> list[Place]:
    """Every gprim of every prototype of a PointInstancer, placed at each of its points: the gprim's transform
    below its prototype root, then the point's (which holds the prototype root's own, USD's default
    ``IncludeProtoXform``), then the instancer's; points its mask hides (``invisibleIds``, ``inactiveIds``) are
    not drawn. The path of each place is the prototype gprim's - a point has no prim of its own, so a look bound
    there shows at every point (nested instancers are not drawn)."""
    now = Usd.TimeCode.Default()
    # every point's transform, the mask (invisibleIds, inactiveIds) applied below so that k indexes both
    xforms = pi.ComputeInstanceTransformsAtTime(
        now, now, UsdGeom.PointInstancer.IncludeProtoXform, UsdGeom.PointInstancer.IgnoreMask
    )
    indices = pi.GetProtoIndicesAttr().Get()
    if not xforms or indices is None or len(xforms) != len(indices):
        return []
    mask = pi.ComputeMaskAtTime(now)
    shown = [not len(mask) or bool(mask[k]) for k in range(len(indices))]
    base = np.asarray(xc.GetLocalToWorldTransform(pi.GetPrim()), np.float64)
    stage = pi.GetPrim().GetStage()
    out: list[Place] = []
    for j, target in enumerate(pi.GetPrototypesRel().GetForwardedTargets()):
        proto = stage.GetPrimAtPath(target)
        points = [np.asarray(xforms[k], np.float64) @ base for k in range(len(indices)) if indices[k] == j and shown[k]]
        if not proto or not points:
            continue
        for prim in _walk(proto):
            if prim.IsA(UsdGeom.Gprim):
                local = np.asarray(xc.ComputeRelativeTransform(prim, proto)[0], np.float64)
                out += [(prim, _key(prim), local @ point) for point in points]
    return out
