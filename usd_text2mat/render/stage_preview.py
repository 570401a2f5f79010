"""Stage -> PNG with pyrender (headless EGL; Mesa llvmpipe works on CPU), and prompt swatch sheets.

The composed stage is read with payloads loaded and instances expanded; meshes are fan-triangulated,
GeomSubsets with their own bindings become separate primitives, gprims (Cube, Sphere, Cylinder, Cone,
Capsule) are tessellated with trimesh, and world transforms come from ``UsdGeom.XformCache``. A bound
material gives a pyrender metallic-roughness material from our canonical parameters when present,
else from its UsdPreviewSurface constants; unbound geometry uses ``displayColor`` (else grey).
Transmission becomes alpha blending. Z-up stages are rotated to pyrender's Y-up; the camera frames the
scene's bounds unless ``camera`` names a UsdGeom.Camera. Lighting: key, fill and rim lights + ambient.
"""

from __future__ import annotations

import functools
import math
import os
import threading
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..core.errors import InputError, PreviewError
from ..core.files import atomic_write_bytes
from ..core.params import KIND_THRESHOLD
from ..usd.geometry import gprim_geometry

__all__ = ["GL_PACKAGES", "PreviewResult", "gl_available", "render_stage", "render_to_png", "render_swatches"]

GL_PACKAGES = "libegl1 libegl-mesa0 libgl1-mesa-dri"
#: One GL context at a time per process: PyOpenGL keeps the current context per thread, and the service
#: renders from worker threads.
_GL_LOCK = threading.Lock()


@dataclass
class PreviewResult:
    color: np.ndarray  # (H, W, 3) uint8, sRGB
    triangles: int
    meshes: int
    #: the camera rendered from (a prim path), or None when the view was framed automatically
    camera: str | None = None


@dataclass
class _Look:
    color: tuple[float, float, float]
    metallic: float
    roughness: float
    alpha: float
    emissive: tuple[float, float, float] = (0.0, 0.0, 0.0)
    #: a diffuse texture drawn through the mesh's UVs: (resolved file, primvar name, sRGB decode); ``color`` is its
    #: mean, used where the mesh has no such primvar
    texture: tuple[str, str, bool] | None = None


#: Longest side texture images are reduced to for a preview (memory and upload time, not fidelity).
TEXTURE_PIXELS = 512


@functools.lru_cache(maxsize=32)
def _texture_image(path: str, mtime: float) -> np.ndarray | None:
    """The image at ``path`` as (H, W, 4) float in 0..1, at most :data:`TEXTURE_PIXELS` a side; None when it
    cannot be read (``mtime`` keys the cache to the file's version)."""
    from PIL import Image

    try:
        with Image.open(path) as im:
            im.draft("RGB", (TEXTURE_PIXELS, TEXTURE_PIXELS))  # JPEG: decode at a reduced size
            rgba = im.convert("RGBA")
            rgba.thumbnail((TEXTURE_PIXELS, TEXTURE_PIXELS))
            return np.asarray(rgba, np.float32) / 255.0
    except (OSError, ValueError, Image.DecompressionBombError):
        return None


def _srgb_to_linear(c: np.ndarray) -> np.ndarray:
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


@dataclass(frozen=True)
class _TextureRead:
    """What a UsdUVTexture feeding an input gives a preview: the channel mean (scale and bias applied), and for
    a colour read through UVs, the file, primvar and colour space to draw it with."""

    mean: tuple[float, ...]
    texture: tuple[str, str, bool] | None


def _texture_read(inp: Any) -> _TextureRead | None:
    """The mean of the UsdUVTexture output connected to a UsdPreviewSurface input, or None when the input is not
    connected to a readable texture (the caller then uses the input's value or its fallback)."""
    from pxr import UsdShade

    sources = inp.GetConnectedSources()[0] if inp else []
    if not sources:
        return None
    info = sources[0]
    tex = UsdShade.Shader(info.source.GetPrim())
    if tex.GetShaderId() != "UsdUVTexture":
        return None
    file_in = tex.GetInput("file")
    asset = file_in.Get() if file_in else None
    path = getattr(asset, "resolvedPath", "") or ""
    if not path or not os.path.isfile(path):
        return None
    img = _texture_image(path, os.path.getmtime(path))
    if img is None:
        return None
    space_in = tex.GetInput("sourceColorSpace")
    space = str(space_in.Get() or "auto") if space_in else "auto"
    srgb = space == "sRGB" or (space == "auto" and str(info.sourceName) in ("rgb", "rgba"))
    channels = {"r": [0], "g": [1], "b": [2], "a": [3], "rgb": [0, 1, 2], "rgba": [0, 1, 2, 3]}
    pick = channels.get(str(info.sourceName), [0, 1, 2])
    data = img[:, :, pick]
    if srgb:
        data = np.concatenate([_srgb_to_linear(data[:, :, :3]), data[:, :, 3:]], 2) if len(pick) > 1 else data
    mean = data.reshape(-1, len(pick)).mean(0)

    def vec(name: str, default: float) -> np.ndarray:
        i = tex.GetInput(name)
        v = i.Get() if i else None
        return np.asarray(v, np.float64)[pick] if v is not None else np.full(len(pick), default)

    scale, bias = vec("scale", 1.0), vec("bias", 0.0)
    mean = np.clip(mean * scale + bias, 0.0, None)
    texture = None
    st = tex.GetInput("st")
    st_src = st.GetConnectedSources()[0] if st else []
    if st_src and len(pick) >= 3 and np.allclose(scale[:3], 1) and np.allclose(bias[:3], 0):
        reader = UsdShade.Shader(st_src[0].source.GetPrim())
        name_in = reader.GetInput("varname")
        name = str(name_in.Get() or "") if name_in else ""
        if name:
            texture = (path, name, srgb)
    return _TextureRead(tuple(float(x) for x in mean), texture)


def _params_look(p: Any) -> _Look:
    """A look's GL stand-in: a transmissive medium shows its tint with the UsdPreviewSurface opacity
    (:func:`usd_text2mat.usd.author.preview_opacity`, at least 0.15); emission in SDR-white units, capped at 1."""
    from ..usd.author import PREVIEW_WHITE_NITS, preview_opacity  # pxr and the matcher: not for swatch sheets

    glow = min(1.0, p.emission_luminance / PREVIEW_WHITE_NITS)
    color = p.resolved_transmission_color if p.transmission_weight >= KIND_THRESHOLD else p.base_color
    return _Look(
        color,
        p.base_metalness,
        p.specular_roughness,
        max(0.15, preview_opacity(p)),  # a clear medium stays visible
        (p.emission_color[0] * glow, p.emission_color[1] * glow, p.emission_color[2] * glow),
    )


def _pyrender() -> Any:
    # PyOpenGL picks its platform from $PYOPENGL_PLATFORM when first imported. The CLI sets "egl" (headless);
    # a library must not change the host's environment, so API users without a display set it themselves.
    try:
        import pyrender
    except Exception as e:  # noqa: BLE001 - missing libEGL surfaces as several exception types
        raise PreviewError(
            f"pyrender/OpenGL could not load ({e}); install the Debian packages {GL_PACKAGES}{_platform_hint()}"
        ) from e
    return pyrender


def _platform_hint() -> str:
    if os.environ.get("PYOPENGL_PLATFORM"):
        return ""
    return "; without a display, set PYOPENGL_PLATFORM=egl before the first preview"


def _offscreen(pr: Any, width: int, height: int) -> Any:
    """An EGL offscreen renderer, or a PreviewError naming the packages to install."""
    try:
        return pr.OffscreenRenderer(width, height)
    except Exception as e:  # noqa: BLE001 - EGL failures surface as several exception types
        raise PreviewError(
            f"no EGL/OpenGL context ({type(e).__name__}: {e}); install the Debian packages {GL_PACKAGES}"
            + _platform_hint()
        ) from e


def gl_available() -> tuple[bool, str]:
    """Whether an offscreen GL context can be made here, and why not."""
    try:
        pr = _pyrender()
        r = pr.OffscreenRenderer(8, 8)
        r.delete()
        return True, ""
    except Exception as e:  # noqa: BLE001
        return False, f"no EGL/OpenGL context ({type(e).__name__}: {e}); install {GL_PACKAGES}"


def _look_from_material(mat: Any) -> _Look | None:
    from pxr import UsdShade

    from ..usd.author import material_params  # pxr and the matcher: not for swatch sheets

    p = material_params(mat)
    if p is not None:
        return _params_look(p)
    src = mat.ComputeSurfaceSource("")[0]
    if not src:
        return None
    sh = UsdShade.Shader(src.GetPrim())

    texture = None

    def val(name: str, default: Any) -> Any:
        nonlocal texture
        i = sh.GetInput(name)
        read = _texture_read(i)
        if read is not None:  # the asset's own texture: its mean, and for the colour the image itself
            if name == "diffuseColor":
                texture = read.texture
            return read.mean if len(read.mean) > 1 else read.mean[0]
        v = i.Get() if i else None
        return default if v is None else v

    c = val("diffuseColor", (0.18, 0.18, 0.18))
    e = val("emissiveColor", (0.0, 0.0, 0.0))
    return _Look(
        (float(c[0]), float(c[1]), float(c[2])),
        float(val("metallic", 0.0)),
        float(val("roughness", 0.5)),
        float(val("opacity", 1.0)),
        (min(1.0, float(e[0])), min(1.0, float(e[1])), min(1.0, float(e[2]))),
        texture,
    )


def _bound_look(prim: Any, purpose: str) -> _Look | None:
    from pxr import UsdShade

    mat, _ = UsdShade.MaterialBindingAPI(prim).ComputeBoundMaterial(purpose)
    return _look_from_material(mat) if mat else None


def _display_look(prim: Any) -> _Look:
    from pxr import UsdGeom

    pv = UsdGeom.PrimvarsAPI(prim).GetPrimvar("displayColor")
    v = pv.ComputeFlattened() if pv else None
    if v is not None and len(v):
        c = v[0]
        return _Look((float(c[0]), float(c[1]), float(c[2])), 0.0, 0.6, 1.0)
    return _Look((0.5, 0.5, 0.5), 0.0, 0.6, 1.0)


#: Lowest roughness a metal is drawn with. Without an environment map a mirror-like metal only shows pinpoint
#: highlights of the directional rig and reads as flat tinted grey; broader highlights show its colour.
METAL_PREVIEW_ROUGHNESS = 0.3


def _preview_roughness(look: _Look) -> float:
    floor = 0.04 + (METAL_PREVIEW_ROUGHNESS - 0.04) * float(np.clip(look.metallic, 0.0, 1.0))
    return float(max(floor, look.roughness))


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
class _Batch:
    positions: np.ndarray  # (3T, 3) world-space triangle soup
    look: _Look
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
    batches: list[_Batch], prim: Any, geo: tuple[Any, ...], m: np.ndarray, purpose: str, base: _Look | None = None
) -> None:
    points, tris, face_of, normals, corners = geo
    world = points @ m[:3, :3] + m[3, :3]  # USD matrices are row-vector convention
    wn = None
    if normals is not None:
        inv_t = np.linalg.inv(m[:3, :3]).T
        wn = normals.reshape(-1, 3) @ inv_t.T
        wn /= np.maximum(np.linalg.norm(wn, axis=1, keepdims=True), 1e-12)
        wn = wn.reshape(-1, 3, 3)
    look, parts = _looks(prim, purpose, base)
    used = np.zeros(len(tris), bool)
    for ids, sub_look in parts:
        sel = np.isin(face_of, ids) & ~used
        if sel.any():
            batches.append(_batch(prim, world, tris, face_of, corners, wn, sel, sub_look))
            used |= sel
    if (~used).any():
        batches.append(_batch(prim, world, tris, face_of, corners, wn, ~used, look))


def _looks(prim: Any, purpose: str, base: _Look | None = None) -> tuple[_Look, list[tuple[np.ndarray, _Look]]]:
    """A gprim's look and, for a mesh, the face ids and look of each of its bound materialBind subsets."""
    from pxr import UsdGeom, UsdShade

    look = base or _bound_look(prim, purpose) or _display_look(prim)
    parts: list[tuple[np.ndarray, _Look]] = []
    if prim.IsA(UsdGeom.Mesh):
        for subset in UsdShade.MaterialBindingAPI(prim).GetMaterialBindSubsets():
            sub_look = _bound_look(subset.GetPrim(), purpose)
            ids = subset.GetIndicesAttr().Get()
            if sub_look is not None and ids is not None:
                parts.append((np.asarray(ids), sub_look))
    return look, parts


def _look_key(look: _Look) -> tuple[Any, ...]:
    return (look.color, look.metallic, look.roughness, look.alpha, look.emissive, look.texture)


def _batch(
    prim: Any,
    world: np.ndarray,
    tris: np.ndarray,
    face_of: np.ndarray,
    corners: np.ndarray,
    wn: np.ndarray | None,
    sel: np.ndarray,
    look: _Look,
) -> _Batch:
    uvs = None
    if look.texture is not None:
        got = _corner_uvs(prim, look.texture[1], tris[sel], face_of[sel], corners[sel])
        uvs = None if got is None else got.reshape(-1, 2)
    return _Batch(world[tris[sel]].reshape(-1, 3), look, None if wn is None else wn[sel].reshape(-1, 3), uvs)


def _drawable(prim: Any) -> bool:
    from pxr import UsdGeom

    img = UsdGeom.Imageable(prim)
    if img.ComputeVisibility() == UsdGeom.Tokens.invisible:
        return False
    return img.ComputePurpose() in (UsdGeom.Tokens.default_, UsdGeom.Tokens.render)


def _expand_instancer(batches: list[_Batch], inst: Any, xc: Any, purpose: str) -> None:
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
            look = _bound_look(prim, purpose) or _display_look(prim)
            once: list[_Batch] = []
            _emit(once, prim, geo, np.eye(4), purpose, look)  # the prototype once, drawn at every instance
            poses = local[None] @ mats[which] @ inst_world[None]
            batches += [_Batch(b.positions, b.look, b.normals, b.uvs, poses) for b in once]


def _collect(stage: Any, purpose: str) -> list[_Batch]:
    from pxr import Usd, UsdGeom

    xc = UsdGeom.XformCache(Usd.TimeCode.Default())
    batches: list[_Batch] = []
    # gprims inside instances: their prototype's geometry is read and triangulated once per distinct set of looks,
    # then drawn at every instance's matrix (a 494-teapot layout is one teapot drawn 494 times)
    shared: dict[tuple[Any, ...], tuple[list[_Batch], list[np.ndarray]]] = {}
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
            look, parts = _looks(prim, purpose)
            key: tuple[Any, ...] = (str(prim.GetPrimInPrototype().GetPath()), _look_key(look))
            key += tuple((len(ids), int(ids.sum()), _look_key(sub)) for ids, sub in parts)
            if key not in shared:
                geo = gprim_geometry(prim)
                if geo is None:
                    continue
                local: list[_Batch] = []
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
        out += [_Batch(b.positions, b.look, b.normals, b.uvs, poses) for b in local]
    return out


def _merge(batches: list[_Batch]) -> list[_Batch]:
    """One draw batch per distinct look (thousands of small meshes draw much faster merged)."""
    groups: dict[tuple[Any, ...], list[_Batch]] = {}
    for b in batches:
        tex = b.look.texture if b.uvs is not None else None
        key = (b.look.color, b.look.metallic, b.look.roughness, b.look.alpha, b.normals is None, tex)
        groups.setdefault(key, []).append(b)
    out = []
    for bs in groups.values():
        pos = np.concatenate([b.positions for b in bs])
        nrm = None if bs[0].normals is None else np.concatenate([b.normals for b in bs if b.normals is not None])
        uvs = None if bs[0].uvs is None else np.concatenate([b.uvs for b in bs if b.uvs is not None])
        out.append(_Batch(pos, bs[0].look, nrm, uvs))
    return out


def _flat_normals(pos: np.ndarray) -> np.ndarray:
    """Per-corner normals of a triangle soup (each triangle's face normal, three times)."""
    t = pos.reshape(-1, 3, 3).astype(np.float64)
    n = np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0])
    n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-12)
    return np.repeat(n, 3, axis=0).astype(np.float32)


def _gl_texture(pr: Any, b: _Batch) -> Any:
    """The batch's diffuse texture as a pyrender texture (8-bit sRGB, as glTF base colour), or None."""
    if b.look.texture is None or b.uvs is None:
        return None
    path = b.look.texture[0]
    img = _texture_image(path, os.path.getmtime(path)) if os.path.isfile(path) else None
    if img is None:
        return None
    rgb = img[:, :, :3] if b.look.texture[2] else _linear_to_srgb(img[:, :, :3])
    return pr.Texture(source=(rgb * 255 + 0.5).astype(np.uint8), source_channels="RGB")


def _linear_to_srgb(c: np.ndarray) -> np.ndarray:
    return np.where(c <= 0.0031308, c * 12.92, 1.055 * np.power(np.maximum(c, 0), 1 / 2.4) - 0.055)


def _look_at(eye: np.ndarray, target: np.ndarray, up: np.ndarray) -> np.ndarray:
    f = target - eye
    f /= np.linalg.norm(f)
    r = np.cross(f, up)
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    m = np.eye(4)
    m[:3, 0], m[:3, 1], m[:3, 2], m[:3, 3] = r, u, -f, eye
    return m


def _add_batch(pr: Any, scene: Any, b: Any, fix: np.ndarray) -> tuple[np.ndarray, np.ndarray, int]:
    """One batch as a pyrender mesh (GL instances for a prototype's instances); returns its bounds (Y-up) and the
    triangles it draws."""
    fix4 = np.eye(4)
    fix4[:3, :3] = fix
    poses = None
    if b.poses is None:
        pos = (b.positions @ fix.T).astype(np.float32)
        lo, hi = pos.min(0), pos.max(0)
    else:  # prototype-space geometry: bounds from its box at every instance
        pos = b.positions.astype(np.float32)
        poses = fix4[None] @ np.transpose(b.poses, (0, 2, 1))  # row-vector USD matrices -> GL column poses
        mn, mx = pos.min(0), pos.max(0)
        box = np.array([[x, y, z, 1.0] for x in (mn[0], mx[0]) for y in (mn[1], mx[1]) for z in (mn[2], mx[2])])
        corners = np.einsum("nij,kj->nki", poses, box)[..., :3].reshape(-1, 3)
        lo, hi = corners.min(0), corners.max(0)
    alpha = float(np.clip(b.look.alpha, 0.0, 1.0))
    image = _gl_texture(pr, b)
    mat = pr.MetallicRoughnessMaterial(
        baseColorFactor=[1.0, 1.0, 1.0, alpha] if image is not None else [*b.look.color, alpha],
        baseColorTexture=image,
        metallicFactor=float(b.look.metallic),
        roughnessFactor=_preview_roughness(b.look),
        alphaMode="BLEND" if alpha < 0.999 else "OPAQUE",
        emissiveFactor=list(b.look.emissive),
        doubleSided=True,
    )
    if b.normals is None:
        nrm = _flat_normals(pos)
    else:
        nrm = (b.normals if poses is not None else b.normals @ fix.T).astype(np.float32)
    uv = None if image is None or b.uvs is None else np.c_[b.uvs[:, 0], 1.0 - b.uvs[:, 1]].astype(np.float32)
    prim_gl = pr.Primitive(positions=pos, normals=nrm, texcoord_0=uv, mode=4, material=mat, poses=poses)
    scene.add(pr.Mesh([prim_gl]))
    return lo, hi, len(pos) // 3 * (1 if poses is None else len(poses))


def _camera(
    stage: Any, camera: str | None, fix: np.ndarray, center: np.ndarray, radius: float
) -> tuple[np.ndarray, float, str | None]:
    """(pose, vertical field of view, the camera prim used or None when framed): the stage's camera (or the one
    asked for), else a three-quarter view framing the bounds."""
    from pxr import UsdGeom

    yfov = math.radians(40)
    if camera is None:
        camera = stage_camera(stage)
    if camera == "frame":
        camera = None
    if camera:
        cam_prim = stage.GetPrimAtPath(camera)
        if not cam_prim or not cam_prim.IsA(UsdGeom.Camera):
            raise InputError(f"--camera {camera}: no UsdGeom.Camera at that path")
        gf = UsdGeom.Camera(cam_prim).GetCamera()
        m = np.asarray(gf.transform, np.float64).T
        cam_pose = np.eye(4)
        cam_pose[:3, :3], cam_pose[:3, 3] = fix @ m[:3, :3], fix @ m[:3, 3]
        return cam_pose, 2 * math.atan(gf.verticalAperture / (2 * gf.focalLength)), camera
    direction = np.array([0.55, 0.45, 0.75])
    direction /= np.linalg.norm(direction)
    dist = radius / math.sin(yfov / 2) * 0.9
    return _look_at(center + direction * dist, center, np.array([0.0, 1.0, 0.0])), yfov, None


def _add_lights(pr: Any, scene: Any, center: np.ndarray, radius: float) -> None:
    rig = (((0.5, 0.8, 0.6), 2.6), ((-0.7, 0.3, 0.4), 1.0), ((0.0, 0.4, -1.0), 1.3), ((0.2, 1.0, -0.1), 0.8))
    for d, intensity in rig:
        v = np.asarray(d, np.float64)
        scene.add(
            pr.DirectionalLight(color=np.ones(3), intensity=intensity),
            pose=_look_at(
                center + v * radius, center, np.array([0.0, 1.0, 0.0]) if abs(v[1]) < 0.99 else np.array([0, 0, 1.0])
            ),
        )


def render_stage(
    stage: Any, width: int = 1024, height: int = 768, purpose: str = "", camera: str | None = None
) -> PreviewResult:
    """Render a composed ``Usd.Stage``; returns the sRGB image and what was drawn.

    ``camera``: a camera prim path, ``"frame"`` to frame the whole stage from outside, or ``None`` for the
    stage's own camera (:func:`stage_camera`) when it has one, else framing.
    """
    from pxr import UsdGeom

    pr = _pyrender()
    batches = _collect(stage, purpose)
    if not batches:
        raise InputError("the stage has no renderable geometry (no visible Mesh or gprim)")
    zup = UsdGeom.GetStageUpAxis(stage) == UsdGeom.Tokens.z
    fix = np.array([[1, 0, 0], [0, 0, 1], [0, -1, 0]], np.float64) if zup else np.eye(3)  # Z-up -> Y-up
    # pyrender has no environment lighting; its ambient term adds base_color x ambient, which for a uniform grey
    # sky is what a metal reflects (F0 x L) and what a diffuse surface scatters (albedo x L): the baked
    # environment term. The directional rig below adds the highlights that show roughness.
    scene = pr.Scene(bg_color=[0.92, 0.92, 0.94, 1.0], ambient_light=[0.42, 0.42, 0.44])
    lo, hi = np.full(3, np.inf), np.full(3, -np.inf)
    tri_count = 0
    for b in batches:
        b_lo, b_hi, tris = _add_batch(pr, scene, b, fix)
        lo, hi = np.minimum(lo, b_lo), np.maximum(hi, b_hi)
        tri_count += tris
    center, radius = (lo + hi) / 2, float(np.linalg.norm(hi - lo) / 2) or 1.0
    cam_pose, yfov, camera = _camera(stage, camera, fix, center, radius)
    scene.add(
        pr.PerspectiveCamera(yfov=yfov, aspectRatio=width / height, znear=radius * 0.01, zfar=radius * 20),
        pose=cam_pose,
    )
    _add_lights(pr, scene, center, radius)
    with _GL_LOCK:
        r = _offscreen(pr, width, height)
        try:
            color, _ = r.render(scene)
        finally:
            r.delete()
    return PreviewResult(np.ascontiguousarray(color[:, :, :3]), tri_count, len(batches), camera)


def render_to_png(
    stage_path: Path,
    png: Path,
    width: int = 1024,
    height: int = 768,
    before: Path | None = None,
    purpose: str = "",
    camera: str | None = None,
) -> PreviewResult:
    """Open, render and write ``png`` atomically; with ``before``, render it too and put both side by side."""
    from PIL import Image

    from ..usd.layers import open_stage  # pxr: not for swatch sheets

    res = render_stage(open_stage(stage_path).stage, width, height, purpose, camera)
    img = res.color
    if before is not None:
        left = render_stage(open_stage(before).stage, width, height, purpose, res.camera or "frame").color
        img = np.concatenate([left, np.full((height, 8, 3), 255, np.uint8), img], axis=1)
    import io

    buf = io.BytesIO()
    Image.fromarray(img).save(buf, format="PNG")
    atomic_write_bytes(png, buf.getvalue())
    return res


def swatch_renderer(choice: str = "auto") -> str:
    """Which renderer draws swatches: ``ball`` (our differentiable renderer, needs torch) or ``gl`` (pyrender)."""
    import importlib.util

    if choice not in {"auto", "ball", "gl"}:
        raise InputError(f"swatch renderer {choice!r}; expected auto, ball or gl")
    if choice == "auto":
        return "ball" if importlib.util.find_spec("torch") is not None else "gl"
    if choice == "ball" and importlib.util.find_spec("torch") is None:
        raise InputError("swatch renderer 'ball' needs torch: pip install torch==2.13.0 (or use --renderer gl)")
    return choice


def _gl_tiles(predictions: list[Any], cell: int) -> list[np.ndarray]:
    import trimesh

    pr = _pyrender()
    sphere = trimesh.creation.icosphere(subdivisions=4, radius=1.0)
    pos = np.asarray(sphere.vertices[sphere.faces].reshape(-1, 3), np.float32)
    nrm = np.asarray(sphere.vertex_normals[sphere.faces].reshape(-1, 3), np.float32)
    with _GL_LOCK:
        r = _offscreen(pr, cell, cell)
        tiles = []
        try:
            for p in predictions:
                q = _params_look(p.params)
                alpha = q.alpha
                mat = pr.MetallicRoughnessMaterial(
                    baseColorFactor=[*q.color, alpha],
                    metallicFactor=q.metallic,
                    roughnessFactor=max(0.04, q.roughness),
                    alphaMode="BLEND" if alpha < 0.999 else "OPAQUE",
                    emissiveFactor=list(q.emissive),
                )
                scene = pr.Scene(bg_color=[0.35, 0.35, 0.37, 1.0], ambient_light=[0.2, 0.2, 0.2])
                scene.add(pr.Mesh([pr.Primitive(positions=pos, normals=nrm, mode=4, material=mat)]))
                scene.add(
                    pr.PerspectiveCamera(yfov=math.radians(30)),
                    pose=_look_at(np.array([0, 0, 4.2]), np.zeros(3), np.array([0, 1.0, 0])),
                )
                for d, i in (((1, 1, 1), 3.0), ((-1, 0.3, 0.5), 1.0), ((0, 0.5, -1), 2.0)):
                    v = np.asarray(d, np.float64)
                    scene.add(
                        pr.DirectionalLight(color=np.ones(3), intensity=i),
                        pose=_look_at(v * 3, np.zeros(3), np.array([0, 1.0, 0])),
                    )
                color, _ = r.render(scene)
                tiles.append(color[:, :, :3].copy())
        finally:
            r.delete()
    return tiles


def swatch_tiles(predictions: list[Any], cell: int, renderer: str = "auto") -> list[np.ndarray]:
    """One ``(cell, cell, 3)`` sRGB material ball per prediction (see :func:`render_swatches`)."""
    if swatch_renderer(renderer) == "ball":
        return _ball_tiles([p.params for p in predictions], cell)
    return _gl_tiles(predictions, cell)


def _ball_tiles(params: list[Any], cell: int) -> list[np.ndarray]:
    """Ball-renderer swatches with emission laid over the lit ball in its own hue (a bright neon reads red-orange
    instead of clipping to white through the renderer's tone curve, which the trained renders keep)."""
    import torch

    from .ball import (  # torch (~2 s): ball swatches only
        LOBE_ORDER,
        lobes_tensor,
        params_tensor,
        render,
        sphere_geometry,
    )

    lobes = lobes_tensor(params)
    emission = [LOBE_ORDER.index(f"emission_{c}") for c in "rgb"]
    glow = lobes[:, emission].clone()
    lobes[:, emission] = 0.0
    with torch.no_grad():
        img = render(params_tensor(params), cell, lobes, studio=True)  # (B, 3, H, W), sRGB-encoded
    lin = img.reshape(len(params), 3, -1) ** 2.2
    idx = sphere_geometry(cell, cell)["idx"]
    peak = torch.clamp(glow.amax(-1, keepdim=True), min=1e-6)  # (B, 1)
    cover = (1.0 - torch.exp(-0.8 * peak))[:, :, None]  # (B, 1, 1)
    hue = (glow / peak)[:, :, None]  # (B, 3, 1)
    lin[:, :, idx] = lin[:, :, idx] * (1 - cover) + hue * cover
    out = torch.clamp(lin, 0.0, 1.0) ** (1 / 2.2)
    rgb = out.reshape(len(params), 3, cell, cell).permute(0, 2, 3, 1).numpy()
    return list((rgb * 255.0 + 0.5).astype(np.uint8))


def render_swatches(
    predictions: list[Any], png: Path, cell: int = 256, columns: int = 4, renderer: str = "auto"
) -> str:
    """A labelled grid of material balls, one per prediction, written to ``png``; returns the renderer used.

    ``renderer``: ``ball`` draws every learned value (coat, fuzz, anisotropy, subsurface, transmission) with
    :mod:`usd_text2mat.render.ball`; ``gl`` uses pyrender's metallic-roughness model; ``auto`` prefers ``ball``.
    """
    import io

    from PIL import Image, ImageDraw

    used = swatch_renderer(renderer)
    tiles = swatch_tiles(predictions, cell, used)
    rows = math.ceil(len(tiles) / columns)
    label_h = 34
    sheet = Image.new("RGB", (columns * cell, rows * (cell + label_h)), (30, 30, 32))
    draw = ImageDraw.Draw(sheet)
    for i, (tile, p) in enumerate(zip(tiles, predictions, strict=True)):
        x, y = (i % columns) * cell, (i // columns) * (cell + label_h)
        sheet.paste(Image.fromarray(tile), (x, y))
        text = p.prompt if len(p.prompt) <= 34 else p.prompt[:33] + "…"
        draw.text((x + 8, y + cell + 9), text, fill=(235, 235, 235))
    buf = io.BytesIO()
    sheet.save(buf, format="PNG")
    atomic_write_bytes(png, buf.getvalue())
    return used
