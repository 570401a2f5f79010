"""Each target's shader inputs for our parameters: UsdPreviewSurface, OmniSurface, OmniPBR and OpenPBR
(the tables docs/parameters.md documents)."""

from __future__ import annotations

import math
from typing import Any

from pxr import Gf, Sdf, UsdShade

from ...core.params import KIND_THRESHOLD, MaterialParams


def _color(c: tuple[float, float, float]) -> Gf.Vec3f:
    return Gf.Vec3f(float(c[0]), float(c[1]), float(c[2]))


F, C3, B = Sdf.ValueTypeNames.Float, Sdf.ValueTypeNames.Color3f, Sdf.ValueTypeNames.Bool


#: UsdPreviewSurface's emissiveColor has no unit: emission_luminance / this gives it, so SDR reference white
#: (100 nits, ITU-R BT.2035) is 1.0.
PREVIEW_WHITE_NITS = 100.0


def _emitted(p: MaterialParams, per_nit: float) -> Gf.Vec3f:
    e = p.emission_luminance * per_nit
    return _color(tuple(c * e for c in p.emission_color))  # type: ignore[arg-type]


def preview_opacity(p: MaterialParams) -> float:
    """A rasteriser's opacity for a look: 1 - transmission, plus half of the light a tinted medium absorbs
    (``1 - T + T * (1 - mean(transmission_color)) / 2``; clear glass 1 - T, amber syrup about 0.25)."""
    t = p.transmission_weight
    absorbed = 1.0 - sum(p.resolved_transmission_color) / 3.0
    return 1.0 - t + t * 0.5 * absorbed


def preview_inputs(p: MaterialParams) -> dict[str, tuple[Any, Any]]:
    """UsdPreviewSurface approximations (docs/parameters.md): a transmissive look shows its tint as diffuseColor
    and keeps as opacity half of the light its tint absorbs (a rasteriser's stand-in for absorption); emission as
    emissiveColor in SDR-white units; no subsurface, fuzz, thin film or coat colour."""
    t = p.transmission_weight
    return {
        "diffuseColor": (C3, _color(p.resolved_transmission_color if t >= KIND_THRESHOLD else p.base_color)),
        "metallic": (F, p.base_metalness),
        "roughness": (F, p.specular_roughness),
        "clearcoat": (F, p.coat_weight),
        "clearcoatRoughness": (F, p.coat_roughness),
        "ior": (F, p.specular_ior),
        "opacity": (F, preview_opacity(p)),
        "emissiveColor": (C3, _emitted(p, 1.0 / PREVIEW_WHITE_NITS)),
    }


def omni_surface_inputs(p: MaterialParams, meters_per_unit: float = 1.0) -> dict[str, tuple[Any, Any]]:
    """OmniSurface (Autodesk Standard Surface names): subsurface colour as its transmission colour, the radius
    scale as its scattering colour, the radius as its scale; fuzz as retro-reflection (OmniSurface has no sheen);
    emission in its default lux mode (a Lambertian emitter of luminance L has exitance pi L)."""
    d: dict[str, tuple[Any, Any]] = {
        "diffuse_reflection_weight": (F, 1.0),
        "diffuse_reflection_color": (C3, _color(p.base_color)),
        "metalness": (F, p.base_metalness),
        "specular_reflection_weight": (F, p.specular_weight),
        "specular_reflection_roughness": (F, p.specular_roughness),
        "specular_reflection_ior": (F, p.specular_ior),
        "specular_reflection_anisotropy": (F, p.specular_roughness_anisotropy),
        "coat_weight": (F, p.coat_weight),
        "coat_roughness": (F, p.coat_roughness),
        "coat_color": (C3, _color(p.coat_color)),
        "coat_ior": (F, p.coat_ior),
        "specular_retro_reflection_weight": (F, p.fuzz_weight),
        "specular_retro_reflection_color": (C3, _color(p.resolved_fuzz_color)),
        "specular_retro_reflection_roughness": (F, p.fuzz_roughness),
        "enable_diffuse_transmission": (B, p.subsurface_weight > 0.0),
        "subsurface_weight": (F, p.subsurface_weight),
        "subsurface_transmission_color": (C3, _color(p.resolved_subsurface_color)),
        "subsurface_scattering_color": (C3, _color(p.subsurface_radius_scale)),
        "subsurface_scale": (F, p.subsurface_radius / meters_per_unit),
        "enable_specular_transmission": (B, p.transmission_weight > 0.0),
        "specular_transmission_weight": (F, p.transmission_weight),
        "specular_transmission_color": (C3, _color(p.resolved_transmission_color)),
        "specular_transmission_scattering_depth": (F, p.transmission_depth / meters_per_unit),
        "enable_thin_film": (B, p.thin_film_weight > 0.0),
        "thin_film_thickness": (F, p.thin_film_thickness * 1000.0),  # nanometres
        "thin_film_ior": (F, p.thin_film_ior),
        "emission_weight": (F, 1.0 if p.emission_luminance > 0 else 0.0),
        "emission_color": (C3, _color(p.emission_color)),
        "emission_intensity": (F, math.pi * p.emission_luminance),
        "thin_walled": (B, p.geometry_thin_walled),
    }
    return d


def omni_pbr_inputs(p: MaterialParams) -> dict[str, tuple[Any, Any]]:
    """OmniPBR has no IOR, coat, transmission, subsurface or thin film: base, roughness, opacity, emission."""
    d: dict[str, tuple[Any, Any]] = {
        "diffuse_color_constant": (C3, _color(p.base_color)),
        "metallic_constant": (F, p.base_metalness),
        "reflection_roughness_constant": (F, p.specular_roughness),
        "specular_level": (F, 0.5 * p.specular_weight),
    }
    if p.transmission_weight > 0.0:
        d["enable_opacity"] = (B, True)
        d["opacity_constant"] = (F, 1.0 - p.transmission_weight)
    if p.emission_luminance > 0.0:
        d["enable_emission"] = (B, True)
        d["emissive_color"] = (C3, _color(p.emission_color))
        d["emissive_intensity"] = (F, p.emission_luminance)
    return d


def openpbr_values(p: MaterialParams, meters_per_unit: float = 1.0) -> dict[str, Any]:
    """The OpenPBR inputs a look gets (input name -> value; lengths in scene units)."""
    return {
        "base_color": p.base_color,
        "base_metalness": p.base_metalness,
        "specular_weight": p.specular_weight,
        "specular_roughness": p.specular_roughness,
        "specular_roughness_anisotropy": p.specular_roughness_anisotropy,
        "specular_ior": p.specular_ior,
        "coat_weight": p.coat_weight,
        "coat_roughness": p.coat_roughness,
        "coat_color": p.coat_color,
        "coat_ior": p.coat_ior,
        "fuzz_weight": p.fuzz_weight,
        "fuzz_color": p.resolved_fuzz_color,
        "fuzz_roughness": p.fuzz_roughness,
        "subsurface_weight": p.subsurface_weight,
        "subsurface_color": p.resolved_subsurface_color,
        "subsurface_radius": p.subsurface_radius / meters_per_unit,
        "subsurface_radius_scale": p.subsurface_radius_scale,
        "transmission_weight": p.transmission_weight,
        "transmission_color": p.resolved_transmission_color,
        "transmission_depth": p.transmission_depth / meters_per_unit,
        "thin_film_weight": p.thin_film_weight,
        "thin_film_thickness": p.thin_film_thickness,
        "thin_film_ior": p.thin_film_ior,
        "emission_luminance": p.emission_luminance,
        "emission_color": p.emission_color,
        "geometry_thin_walled": p.geometry_thin_walled,
    }


def openpbr_inputs(p: MaterialParams, meters_per_unit: float = 1.0) -> dict[str, tuple[Any, Any]]:
    out: dict[str, tuple[Any, Any]] = {}
    for name, v in openpbr_values(p, meters_per_unit).items():
        if isinstance(v, bool):
            out[name] = (B, v)
        elif isinstance(v, tuple):
            out[name] = (C3, _color(v))
        else:
            out[name] = (F, v)
    return out


def set_inputs(shader: UsdShade.Shader, inputs: dict[str, tuple[Any, Any]]) -> None:
    for name, (typ, value) in inputs.items():
        shader.CreateInput(name, typ).Set(float(value) if typ == F else value)
