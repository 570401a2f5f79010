"""The composed stage as draw batches: meshes fan-triangulated, gprims tessellated, GeomSubsets with their
own looks split, point instancers expanded, world transforms from ``UsdGeom.XformCache``, batches of one look
merged."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ...usd.geometry import gprim_geometry
from .looks import Look, bound_look, display_look, look_key, prim_looks


def stage_camera(stage: Any) -> str | None:
    """The camera a stage asks to be seen through: its render settings' camera, else its first camera."""
    from pxr import Usd, UsdGeom, UsdRender

    settings = UsdRender.Settings.GetStageRenderSettings(stage)
    if settings:
        targets = settings.GetCameraRel().GetForwardedTargets()
        if targets and stage.GetPrimAtPath(targets[0]).IsA(UsdGeom.Camera):
            return str(targets[0])
    for prim in stage.Traverse(Usd.TraverseInstanceProxies()):
        if prim.IsA(UsdGeom.Camera):
            return str(prim.GetPath())
    return None


@dataclass
class Batch:
    positions: np.ndarray  # (3T, 3) world-space triangle soup
    look: Look
    normals: np.ndarray | None = None  # (3T, 3) world-space, or None for flat shading
    uvs: np.ndarray | None = None  # (3T, 2) texture coordinates when the look draws its texture
    #: (N, 4, 4) world matrices (USD row-vector convention) of the instances drawing this batch: ``positions`` and
    #: ``normals`` are then in the prototype's space and the GL draws them once per matrix (instancing kept)
    poses: np.ndarray | None = None


def _corner_uvs(prim: Any, name: str, tris: np.ndarray, face_of: np.ndarray, corners: np.ndarray) -> np.ndarray | None:
    """Per-corner values ``(T, 3, 2)`` of the float2 primvar ``name``, by its interpolation; None when absent."""
    from pxr import UsdGeom

    pv = UsdGeom.PrimvarsAPI(prim).GetPrimvar(name)
    vals = pv.ComputeFlattened() if pv and pv.HasValue() else None
    if vals is None or not len(vals):
        return None
    v = np.asarray(vals, np.float64).reshape(len(vals), -1)[:, :2]
    interp = pv.GetInterpolation()
    at = {
        UsdGeom.Tokens.faceVarying: corners,
        UsdGeom.Tokens.vertex: tris,
        UsdGeom.Tokens.varying: tris,
        UsdGeom.Tokens.uniform: np.repeat(face_of[:, None], 3, 1),
    }.get(interp, np.zeros_like(tris))
    if len(at) and at.max() >= len(v):
        return None
    return v[at]


#: Upper bound on PointInstancer instances drawn per instancer (a preview, not a final render).
MAX_INSTANCES = 100_000


def _emit(
    batches: list[Batch], prim: Any, geo: tuple[Any, ...], m: np.ndarray, purpose: str, base: Look | None = None
) -> None:
    points, tris, face_of, normals, corners = geo
    world = points @ m[:3, :3] + m[3, :3]  # USD matrices are row-vector convention
    wn = None
    if normals is not None:
        inv_t = np.linalg.inv(m[:3, :3]).T
        wn = normals.reshape(-1, 3) @ inv_t.T
        wn /= np.maximum(np.linalg.norm(wn, axis=1, keepdims=True), 1e-12)
        wn = wn.reshape(-1, 3, 3)
    look, parts = prim_looks(prim, purpose, base)
    used = np.zeros(len(tris), bool)
    for ids, sub_look in parts:
        sel = np.isin(face_of, ids) & ~used
        if sel.any():
            batches.append(_batch(prim, world, tris, face_of, corners, wn, sel, sub_look))
            used |= sel
    if (~used).any():
        batches.append(_batch(prim, world, tris, face_of, corners, wn, ~used, look))


def _batch(
    prim: Any,
    world: np.ndarray,
    tris: np.ndarray,
    face_of: np.ndarray,
    corners: np.ndarray,
    wn: np.ndarray | None,
    sel: np.ndarray,
    look: Look,
) -> Batch:
    uvs = None
    if look.texture is not None:
        got = _corner_uvs(prim, look.texture[1], tris[sel], face_of[sel], corners[sel])
        uvs = None if got is None else got.reshape(-1, 2)
    return Batch(world[tris[sel]].reshape(-1, 3), look, None if wn is None else wn[sel].reshape(-1, 3), uvs)


def _drawable(prim: Any) -> bool:
    from pxr import UsdGeom

    img = UsdGeom.Imageable(prim)
    if img.ComputeVisibility() == UsdGeom.Tokens.invisible:
        return False
    return img.ComputePurpose() in (UsdGeom.Tokens.default_, UsdGeom.Tokens.render)


def _expand_instancer(batches: list[Batch], inst: Any, xc: Any, purpose: str) -> None:
    """Draw every instance of a PointInstancer: prototype geometry x instance transform x instancer."""
    from pxr import Usd, UsdGeom

    pi = UsdGeom.PointInstancer(inst)
    xforms = pi.ComputeInstanceTransformsAtTime(Usd.TimeCode.Default(), Usd.TimeCode.Default())
    indices = pi.GetProtoIndicesAttr().Get()
    protos = pi.GetPrototypesRel().GetTargets()
    if xforms is None or indices is None or not protos:
        return
    inst_world = np.asarray(xc.GetLocalToWorldTransform(inst), np.float64)
    mats = np.asarray(xforms, np.float64)[:MAX_INSTANCES]
    stage = inst.GetStage()
    for p_i, proto_path in enumerate(protos):
        root = stage.GetPrimAtPath(proto_path)
        which = np.flatnonzero(np.asarray(indices)[: len(mats)] == p_i)
        if not root or not len(which):
            continue
        # The prototype root keeps its own transform; whatever is above it does not apply.
        parent_inv = np.linalg.inv(np.asarray(xc.GetLocalToWorldTransform(root.GetParent()), np.float64))
        for prim in Usd.PrimRange(root, Usd.TraverseInstanceProxies(Usd.PrimDefaultPredicate)):
            if not prim.IsA(UsdGeom.Gprim) or not _drawable(prim):
                continue
            geo = gprim_geometry(prim)
            if geo is None:
                continue
            local = np.asarray(xc.GetLocalToWorldTransform(prim), np.float64) @ parent_inv
            look = bound_look(prim, purpose) or display_look(prim)
            once: list[Batch] = []
            _emit(once, prim, geo, np.eye(4), purpose, look)  # the prototype once, drawn at every instance
            poses = local[None] @ mats[which] @ inst_world[None]
            batches += [Batch(b.positions, b.look, b.normals, b.uvs, poses) for b in once]


def collect(stage: Any, purpose: str) -> list[Batch]:
    from pxr import Usd, UsdGeom

    xc = UsdGeom.XformCache(Usd.TimeCode.Default())
    batches: list[Batch] = []
    # gprims inside instances: their prototype's geometry is read and triangulated once per distinct set of looks,
    # then drawn at every instance's matrix (a 494-teapot layout is one teapot drawn 494 times)
    shared: dict[tuple[Any, ...], tuple[list[Batch], list[np.ndarray]]] = {}
    it = iter(Usd.PrimRange(stage.GetPseudoRoot(), Usd.TraverseInstanceProxies(Usd.PrimDefaultPredicate)))
    for prim in it:
        if prim.IsA(UsdGeom.PointInstancer):
            it.PruneChildren()  # prototypes are drawn through the instancer only, as Hydra does
            if _drawable(prim):
                _expand_instancer(batches, prim, xc, purpose)
            continue
        if not prim.IsA(UsdGeom.Gprim) or not _drawable(prim):
            continue
        world = np.asarray(xc.GetLocalToWorldTransform(prim), np.float64)
        if prim.IsInstanceProxy():
            look, parts = prim_looks(prim, purpose)
            key: tuple[Any, ...] = (str(prim.GetPrimInPrototype().GetPath()), look_key(look))
            key += tuple((len(ids), int(ids.sum()), look_key(sub)) for ids, sub in parts)
            if key not in shared:
                geo = gprim_geometry(prim)
                if geo is None:
                    continue
                local: list[Batch] = []
                _emit(local, prim, geo, np.eye(4), purpose)
                shared[key] = (local, [])
            shared[key][1].append(world)
            continue
        geo = gprim_geometry(prim)
        if geo is None:
            continue
        _emit(batches, prim, geo, world, purpose)
    out = _merge([b for b in batches if b.poses is None]) + [b for b in batches if b.poses is not None]
    for local, mats in shared.values():
        poses = np.stack(mats)
        out += [Batch(b.positions, b.look, b.normals, b.uvs, poses) for b in local]
    return out


def _merge(batches: list[Batch]) -> list[Batch]:
    """One draw batch per distinct look (thousands of small meshes draw much faster merged)."""
    groups: dict[tuple[Any, ...], list[Batch]] = {}
    for b in batches:
        tex = b.look.texture if b.uvs is not None else None
        key = (b.look.color, b.look.metallic, b.look.roughness, b.look.alpha, b.normals is None, tex)
        groups.setdefault(key, []).append(b)
    out = []
    for bs in groups.values():
        pos = np.concatenate([b.positions for b in bs])
        nrm = None if bs[0].normals is None else np.concatenate([b.normals for b in bs if b.normals is not None])
        uvs = None if bs[0].uvs is None else np.concatenate([b.uvs for b in bs if b.uvs is not None])
        out.append(Batch(pos, bs[0].look, nrm, uvs))
    return out
