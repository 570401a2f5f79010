"""Every UsdPreviewSurface and OpenPBR shader of a stage read as ``SurfaceValues`` and checked: ``check_physics``."""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from typing import Any

from .checks import check_surface
from .records import PhysicsFinding, SurfaceValues

_OPENPBR = "ND_open_pbr_surface_surfaceshader"


_PREVIEW = "UsdPreviewSurface"


#: UsdPreviewSurface input -> OpenPBR field (the documented correspondence, docs/parameters.md)
_PREVIEW_NAMES = {
    "diffuseColor": "base_color",
    "metallic": "base_metalness",
    "roughness": "specular_roughness",
    "ior": "specular_ior",
    "opacity": "geometry_opacity",
    "clearcoat": "coat_weight",
    "emissiveColor": "emission_color",
}


_PREVIEW_FALLBACK = {"diffuseColor": (0.18, 0.18, 0.18), "metallic": 0.0, "roughness": 0.5, "ior": 1.5}


def _shader_values(shader: Any) -> SurfaceValues | None:
    """A shader's values (authored constants, else the schema's fallbacks), or None for other shader types."""
    sid = shader.GetIdAttr().Get() if shader.GetIdAttr() else None
    if sid not in (_OPENPBR, _PREVIEW):
        return None
    values: dict[str, Any] = {}
    authored, connected = set(), set()
    if sid == _PREVIEW:
        values.update({_PREVIEW_NAMES[k]: v for k, v in _PREVIEW_FALLBACK.items()})
        values["coat_ior"] = 1.5
    for inp in shader.GetInputs():
        name = inp.GetBaseName()
        field_name = _PREVIEW_NAMES.get(name) if sid == _PREVIEW else name
        if field_name is None or field_name not in SurfaceValues.__dataclass_fields__:
            continue
        if inp.HasConnectedSource():
            connected.add(field_name)
            continue
        value = inp.Get()
        if value is None:
            continue
        authored.add(field_name)
        if field_name in ("base_color", "transmission_color", "subsurface_color", "coat_color", "fuzz_color",
                          "emission_color"):  # fmt: skip
            values[field_name] = (float(value[0]), float(value[1]), float(value[2]))
        else:
            values[field_name] = float(value)
    return SurfaceValues(**values, authored=frozenset(authored), connected=frozenset(connected))


def _surface_shaders(material: Any) -> Iterator[Any]:
    from pxr import Usd, UsdShade

    for prim in Usd.PrimRange(material.GetPrim()):
        if prim.IsA(UsdShade.Shader):
            yield UsdShade.Shader(prim)


def check_physics(
    stage: Any, meters_per_unit: float | None = None, materials: Iterable[str] | None = None
) -> list[PhysicsFinding]:
    """Every finding of :data:`RULES` on every UsdPreviewSurface and OpenPBR shader of ``stage``'s Materials
    (instance proxies included), or of the Materials at ``materials`` only. ``meters_per_unit`` defaults to the
    stage's."""
    from pxr import Usd, UsdGeom, UsdShade

    mpu = meters_per_unit if meters_per_unit is not None else UsdGeom.GetStageMetersPerUnit(stage)
    if materials is None:
        prims = (p for p in stage.Traverse(Usd.TraverseInstanceProxies()) if p.IsA(UsdShade.Material))
    else:
        prims = (p for p in (stage.GetPrimAtPath(m) for m in materials) if p and p.IsA(UsdShade.Material))
    found: list[PhysicsFinding] = []
    seen: set[str] = set()
    for prim in prims:
        for shader in _surface_shaders(UsdShade.Material(prim)):
            path = str(shader.GetPath())
            if path in seen:
                continue
            seen.add(path)
            values = _shader_values(shader)
            if values is not None:
                found += check_surface(values, mpu, str(prim.GetPath()), path)
    return found
