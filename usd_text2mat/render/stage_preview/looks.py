"""What a preview draws for a material: a bound material's canonical parameters, else its UsdPreviewSurface
constants and diffuse texture, else ``displayColor`` - as one ``Look`` per prim or GeomSubset."""

from __future__ import annotations

import functools
import os
from dataclasses import dataclass
from typing import Any

import numpy as np

from ...core.params import KIND_THRESHOLD


@dataclass
class Look:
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
def texture_image(path: str, mtime: float) -> np.ndarray | None:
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
    img = texture_image(path, os.path.getmtime(path))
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


def params_look(p: Any) -> Look:
    """A look's GL stand-in: a transmissive medium shows its tint with the UsdPreviewSurface opacity
    (:func:`usd_text2mat.usd.author.preview_opacity`, at least 0.15); emission in SDR-white units, capped at 1."""
    from ...usd.author import PREVIEW_WHITE_NITS, preview_opacity  # pxr and the matcher: not for swatch sheets

    glow = min(1.0, p.emission_luminance / PREVIEW_WHITE_NITS)
    color = p.resolved_transmission_color if p.transmission_weight >= KIND_THRESHOLD else p.base_color
    return Look(
        color,
        p.base_metalness,
        p.specular_roughness,
        max(0.15, preview_opacity(p)),  # a clear medium stays visible
        (p.emission_color[0] * glow, p.emission_color[1] * glow, p.emission_color[2] * glow),
    )


def _look_from_material(mat: Any) -> Look | None:
    from pxr import UsdShade

    from ...usd.author import material_params  # pxr and the matcher: not for swatch sheets

    p = material_params(mat)
    if p is not None:
        return params_look(p)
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
    return Look(
        (float(c[0]), float(c[1]), float(c[2])),
        float(val("metallic", 0.0)),
        float(val("roughness", 0.5)),
        float(val("opacity", 1.0)),
        (min(1.0, float(e[0])), min(1.0, float(e[1])), min(1.0, float(e[2]))),
        texture,
    )


def bound_look(prim: Any, purpose: str) -> Look | None:
    from pxr import UsdShade

    mat, _ = UsdShade.MaterialBindingAPI(prim).ComputeBoundMaterial(purpose)
    return _look_from_material(mat) if mat else None


def display_look(prim: Any) -> Look:
    from pxr import UsdGeom

    pv = UsdGeom.PrimvarsAPI(prim).GetPrimvar("displayColor")
    v = pv.ComputeFlattened() if pv else None
    if v is not None and len(v):
        c = v[0]
        return Look((float(c[0]), float(c[1]), float(c[2])), 0.0, 0.6, 1.0)
    return Look((0.5, 0.5, 0.5), 0.0, 0.6, 1.0)


#: Lowest roughness a metal is drawn with. Without an environment map a mirror-like metal only shows pinpoint
#: highlights of the directional rig and reads as flat tinted grey; broader highlights show its colour.
METAL_PREVIEW_ROUGHNESS = 0.3


def preview_roughness(look: Look) -> float:
    floor = 0.04 + (METAL_PREVIEW_ROUGHNESS - 0.04) * float(np.clip(look.metallic, 0.0, 1.0))
    return float(max(floor, look.roughness))


def prim_looks(prim: Any, purpose: str, base: Look | None = None) -> tuple[Look, list[tuple[np.ndarray, Look]]]:
    """A gprim's look and, for a mesh, the face ids and look of each of its bound materialBind subsets."""
    from pxr import UsdGeom, UsdShade

    look = base or bound_look(prim, purpose) or display_look(prim)
    parts: list[tuple[np.ndarray, Look]] = []
    if prim.IsA(UsdGeom.Mesh):
        for subset in UsdShade.MaterialBindingAPI(prim).GetMaterialBindSubsets():
            sub_look = bound_look(subset.GetPrim(), purpose)
            ids = subset.GetIndicesAttr().Get()
            if sub_look is not None and ids is not None:
                parts.append((np.asarray(ids), sub_look))
    return look, parts


def look_key(look: Look) -> tuple[Any, ...]:
    return (look.color, look.metallic, look.roughness, look.alpha, look.emissive, look.texture)
