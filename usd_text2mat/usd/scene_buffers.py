"""A stage's drawable geometry as the lookdev page draws it: one buffer per distinct gprim, drawn at every place
it stands, with the prim path of each place and each part (``docs/lookdev.md`` documents the format).

Every gprim the default predicate reaches (instance proxies included, guide purpose and invisible prims left
out) becomes triangles de-indexed per corner (positions, and normals where the mesh has them or is a
subdivision surface), grouped by part: the whole gprim, or its bound GeomSubsets and the rest. Gprims inside
native instances are read once per prototype gprim and listed with every instance's proxy path and matrix, so
the page draws one mesh many times (the intent-vfx layout's 1,000 teapots are one mesh); a PointInstancer's
prototype gprims are drawn at each of its points, with the prototype gprim's path. Each part carries the look it
resolves to now - UsdPreviewSurface's constants, else ``displayColor`` - as the page's starting material.
"""

from __future__ import annotations

import base64
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from pxr import Gf, Usd, UsdGeom, UsdShade

from .geometry import gprim_geometry

__all__ = ["FORMAT", "PartLook", "SceneBuffers", "SceneMesh", "ScenePart", "part_look", "scene_buffers"]

FORMAT = "usd_text2mat.scene/1"


@dataclass(frozen=True, slots=True)
class PartLook:
    """A part's look as the page starts it: base colour (linear), metalness, roughness, opacity."""

    color: tuple[float, float, float] = (0.5, 0.5, 0.5)
    metallic: float = 0.0
    roughness: float = 0.5
    opacity: float = 1.0


@dataclass(frozen=True, slots=True)
class ScenePart:
    """Triangles ``start .. start + count`` of a mesh: a GeomSubset (``name``) or the gprim itself (``""``)."""

    name: str
    start: int
    count: int
    look: PartLook


@dataclass
class SceneMesh:
    """One gprim's triangles, and every place it is drawn: (the prim path there, its 4x4 world matrix)."""

    positions: np.ndarray  # (T * 3, 3) float32
    normals: np.ndarray | None  # (T * 3, 3) float32, or None: faceted
    parts: list[ScenePart]
    instances: list[tuple[str, list[float]]] = field(default_factory=list)

    def to_json_dict(self) -> dict[str, Any]:
        def b64(a: np.ndarray) -> str:
            return base64.b64encode(np.ascontiguousarray(a, np.float32).tobytes()).decode("ascii")

        return {
            "positions": b64(self.positions),
            "normals": b64(self.normals) if self.normals is not None else None,
            "parts": [{"name": p.name, "start": p.start, "count": p.count, **_look_json(p.look)} for p in self.parts],
            "instances": [{"path": path, "matrix": m} for path, m in self.instances],
        }


@dataclass
class SceneBuffers:
    """Everything the page draws: the up axis, meshes, and the totals it reports."""

    up: str
    meshes: list[SceneMesh]

    @property
    def geometry_bytes(self) -> int:
        """The base64 bytes the meshes' positions and normals take in :meth:`to_json_dict`."""
        arrays = [a for m in self.meshes for a in (m.positions, m.normals) if a is not None]
        return sum(4 * ((a.size * 4 + 2) // 3) for a in arrays)

    @property
    def triangles(self) -> int:
        return sum(len(m.positions) // 3 * len(m.instances) for m in self.meshes)

    def to_json_dict(self) -> dict[str, Any]:
        return {
            "format": FORMAT,
            "up": self.up,
            "meshes": [m.to_json_dict() for m in self.meshes],
            "prims": sum(len(m.instances) for m in self.meshes),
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
    if mat:
        source = mat.ComputeSurfaceSource()[0]
        if source and source.GetIdAttr().Get() == "UsdPreviewSurface":
            c = _input(source, "diffuseColor", Gf.Vec3f(0.18, 0.18, 0.18))
            return PartLook(
                (float(c[0]), float(c[1]), float(c[2])),
                float(_input(source, "metallic", 0.0)),
                float(_input(source, "roughness", 0.5)),
                float(_input(source, "opacity", 1.0)),
            )
    gprim = prim.GetParent() if prim.IsA(UsdGeom.Subset) else prim
    colors = UsdGeom.Gprim(gprim).GetDisplayColorAttr().Get() if gprim.IsA(UsdGeom.Gprim) else None
    if colors is not None and len(colors):
        c = colors[0]
        return PartLook((float(c[0]), float(c[1]), float(c[2])))
    return PartLook()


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


def _mesh(prim: Usd.Prim) -> SceneMesh | None:
    geo = gprim_geometry(prim)
    if geo is None or not len(geo.tris):
        return None
    subsets = [s for s in UsdGeom.Subset.GetAllGeomSubsets(UsdGeom.Imageable(prim)) if _part(s)]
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
        parts.append(ScenePart("", start, len(rest), part_look(prim)))
    tri_order = np.concatenate(order)
    positions = geo.points[geo.tris[tri_order]].reshape(-1, 3).astype(np.float32)
    normals = geo.normals[tri_order].reshape(-1, 3).astype(np.float32) if geo.normals is not None else None
    return SceneMesh(positions, normals, parts)


def _part(subset: UsdGeom.Subset) -> bool:
    """A subset of faces (a part a look can be bound to, as the Teapot's Lid and Spout are): the page tells it
    apart; the first subset that claims a face keeps it."""
    return subset.GetElementTypeAttr().Get() in (None, UsdGeom.Tokens.face)


def scene_buffers(stage: Usd.Stage) -> SceneBuffers:
    """The drawable geometry of ``stage`` (see the module docstring)."""
    xc = UsdGeom.XformCache(Usd.TimeCode.Default())
    by_key: dict[str, SceneMesh | None] = {}
    for prim in _walk(stage.GetPseudoRoot()):
        if prim.IsA(UsdGeom.PointInstancer):
            _point_instances(UsdGeom.PointInstancer(prim), xc, by_key)
        elif prim.IsA(UsdGeom.Gprim):
            world = np.asarray(xc.GetLocalToWorldTransform(prim), np.float64)
            _place(prim, world, by_key)
    up = "Z" if UsdGeom.GetStageUpAxis(stage) == UsdGeom.Tokens.z else "Y"
    return SceneBuffers(up, [m for m in by_key.values() if m is not None])


def _place(prim: Usd.Prim, world: np.ndarray, by_key: dict[str, SceneMesh | None]) -> None:
    """Draw gprim ``prim`` at ``world`` (its 4x4 matrix), reading its mesh once per prototype gprim."""
    key = str(prim.GetPrimInPrototype().GetPath()) if prim.IsInstanceProxy() else str(prim.GetPath())
    if key not in by_key:
        by_key[key] = _mesh(prim)
    mesh = by_key[key]
    if mesh is not None:
        mesh.instances.append((str(prim.GetPath()), [float(v) for v in world.reshape(-1)]))


def _point_instances(pi: UsdGeom.PointInstancer, xc: UsdGeom.XformCache, by_key: dict[str, SceneMesh | None]) -> None:
    """Every gprim of every prototype of a PointInstancer, drawn at each of its points: the gprim's transform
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
        return
    mask = pi.ComputeMaskAtTime(now)
    shown = [not len(mask) or bool(mask[k]) for k in range(len(indices))]
    base = np.asarray(xc.GetLocalToWorldTransform(pi.GetPrim()), np.float64)
    stage = pi.GetPrim().GetStage()
    for j, target in enumerate(pi.GetPrototypesRel().GetForwardedTargets()):
        proto = stage.GetPrimAtPath(target)
        points = [np.asarray(xforms[k], np.float64) @ base for k in range(len(indices)) if indices[k] == j and shown[k]]
        if not proto or not points:
            continue
        for prim in _walk(proto):
            if prim.IsA(UsdGeom.Gprim):
                local = np.asarray(xc.ComputeRelativeTransform(prim, proto)[0], np.float64)
                for point in points:
                    _place(prim, local @ point, by_key)
