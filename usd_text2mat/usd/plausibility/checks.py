"""The rules applied to one surface's values (no USD): ``check_surface``, and ``surface_values`` for a look's
parameters as the OpenPBR shader gets them."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from ...core.params import KIND_THRESHOLD
from ...materials.colour import (
    hull_distance,
    in_pointer_gamut,
    linear_to_lab,
    luminance,
    packaged_metal_hull,
    pointer_applies,
)
from ..author import openpbr_values
from .records import PhysicsFinding, SurfaceValues
from .rules import RULES, high_index


@dataclass
class _Out:
    material: str
    shader: str
    found: list[PhysicsFinding] = field(default_factory=list)

    def add(self, rule: str, inp: str, value: Any, message: str) -> None:
        r = RULES[rule]
        v = [round(float(x), 4) for x in value] if isinstance(value, tuple | list) else value
        if isinstance(v, float):
            v = round(v, 4)
        found = PhysicsFinding(rule, r.severity, self.material, self.shader, inp, v, r.expected, message, r.source)
        self.found.append(found)


@dataclass(frozen=True)
class _Surface:
    """One surface as the rules read it: its values, what is not judged, and what kind of material it is."""

    v: SurfaceValues
    meters_per_unit: float
    material: str

    @property
    def skip(self) -> frozenset[str]:
        return self.v.connected

    @property
    def metal(self) -> bool:
        return self.v.base_metalness >= KIND_THRESHOLD

    @property
    def transmissive(self) -> bool:
        return self.v.transmission_weight >= KIND_THRESHOLD or self.v.geometry_opacity < 0.5

    @property
    def albedo(self) -> tuple[float, float, float]:
        c = self.v.base_color
        w = self.v.base_weight
        return (w * c[0], w * c[1], w * c[2])


def _bounds(rule: str) -> tuple[float, float]:
    r = RULES[rule]
    return (-math.inf if r.low is None else r.low), (math.inf if r.high is None else r.high)


def _value_ranges(s: _Surface, out: _Out) -> None:
    v = s.v
    lo, hi = _bounds("value-range")
    unit = {
        "base_weight": v.base_weight,
        "base_metalness": v.base_metalness,
        "specular_roughness": v.specular_roughness,
        "transmission_weight": v.transmission_weight,
        "subsurface_weight": v.subsurface_weight,
        "coat_weight": v.coat_weight,
        "thin_film_weight": v.thin_film_weight,
        "geometry_opacity": v.geometry_opacity,
    }
    for name, x in unit.items():
        if name not in s.skip and not lo <= x <= hi:
            out.add("value-range", name, x, f"{name} = {x:.4g} is outside [0, 1]")
    for name, c in (
        ("base_color", v.base_color),
        ("transmission_color", v.transmission_color),
        ("subsurface_color", v.subsurface_color),
        ("coat_color", v.coat_color),
        ("fuzz_color", v.fuzz_color),
    ):
        if name not in s.skip and any(not lo <= x <= hi for x in c):
            out.add("value-range", name, c, f"{name} {tuple(round(x, 3) for x in c)} has a channel outside [0, 1]")


def _metal_f0(s: _Surface, out: _Out) -> None:
    v = s.v
    if "base_color" in s.skip or not s.metal:
        return
    if luminance(v.base_color) < _bounds("metal-dark-f0")[0]:
        out.add(
            "metal-dark-f0",
            "base_color",
            v.base_color,
            f"a metal (base_metalness {v.base_metalness:.2f}) with F0 luminance {luminance(v.base_color):.3f}: it"
            + " reflects almost nothing; a dark metal look is an oxide, paint or coat (a dark dielectric)",
        )
        return
    lab = linear_to_lab(v.base_color)
    d = hull_distance((float(lab[1]), float(lab[2])), packaged_metal_hull())
    if d > _bounds("metal-f0-colour")[1]:
        out.add(
            "metal-f0-colour",
            "base_color",
            v.base_color,
            f"a metal whose F0 (a* {lab[1]:.1f}, b* {lab[2]:.1f}) is {d:.1f} units from every measured"
            + " metal and alloy mix",
        )


def _dielectric_albedo(s: _Surface, out: _Out) -> None:
    if "base_color" in s.skip or s.metal or s.transmissive or s.v.subsurface_weight >= 0.5:
        return
    albedo = s.albedo
    y = luminance(albedo)
    lo, hi = _bounds("albedo-range")
    everyday_lo, everyday_hi = _bounds("albedo-everyday")
    if not lo <= y <= hi:
        out.add(
            "albedo-range",
            "base_color",
            albedo,
            f"an opaque dielectric with albedo luminance {y:.3f}: "
            + ("darker than the blackest measured paint" if y < lo else "brighter than Spectralon"),
        )
    elif not everyday_lo <= y <= everyday_hi:
        out.add(
            "albedo-everyday",
            "base_color",
            albedo,
            f"an opaque dielectric with albedo luminance {y:.3f}: "
            + ("darker than charcoal" if y < everyday_lo else "brighter than fresh snow or toothpaste"),
        )
    elif pointer_applies(albedo) and not in_pointer_gamut(albedo):
        out.add(
            "surface-gamut",
            "base_color",
            albedo,
            "more saturated than any real surface colour of that lightness (a display colour, not an albedo)",
        )


def _dielectric_ior(s: _Surface, out: _Out) -> None:
    v = s.v
    if s.metal or "specular_ior" in s.skip:
        return
    lo, hi = _bounds("dielectric-ior")
    if not lo <= v.specular_ior <= hi:
        out.add("dielectric-ior", "specular_ior", v.specular_ior, f"specular_ior {v.specular_ior:.3g} for a dielectric")
    elif v.specular_ior > _bounds("dielectric-metal-ior")[1] and not high_index(s.material):
        out.add(
            "dielectric-metal-ior",
            "specular_ior",
            v.specular_ior,
            f"specular_ior {v.specular_ior:.3g} on a dielectric whose name is no high-index medium: a metal's IOR"
            + " left behind when the look became a paint, enamel or oxide?",
        )


def _coat_ior(s: _Surface, out: _Out) -> None:
    v = s.v
    lo, hi = _bounds("coat-ior")
    if v.coat_weight > 0.05 and "coat_ior" not in s.skip and not lo <= v.coat_ior <= hi:
        out.add("coat-ior", "coat_ior", v.coat_ior, f"coat_ior {v.coat_ior:.3g}")


def _smooth_dielectric(s: _Surface, out: _Out) -> None:
    v = s.v
    if s.metal or s.transmissive or v.coat_weight >= 0.5 or "specular_roughness" in s.skip:
        return
    if v.specular_roughness < _bounds("smooth-dielectric")[0]:
        out.add(
            "smooth-dielectric",
            "specular_roughness",
            v.specular_roughness,
            f"specular_roughness {v.specular_roughness:.3g}: a perfect mirror finish on an opaque dielectric",
        )


def _transmission(s: _Surface, out: _Out) -> None:
    v = s.v
    clear = v.transmission_weight >= KIND_THRESHOLD
    if s.metal and clear and "transmission_weight" not in s.skip:
        out.add("transmissive-metal", "transmission_weight", v.transmission_weight, "a metal that transmits light")
    if (
        clear
        and "transmission_color" not in s.skip
        and luminance(v.transmission_color) < _bounds("black-transmission")[0]
    ):
        out.add(
            "black-transmission",
            "transmission_color",
            v.transmission_color,
            "transmissive but its transmission colour absorbs everything",
        )


def _subsurface_radius(s: _Surface, out: _Out) -> None:
    v = s.v
    if v.subsurface_weight <= 0.05 or "subsurface_radius" in s.skip:
        return
    metres = v.subsurface_radius * s.meters_per_unit
    lo, hi = _bounds("subsurface-radius")
    if not lo <= metres <= hi:
        out.add(
            "subsurface-radius",
            "subsurface_radius",
            v.subsurface_radius,
            f"subsurface_radius {v.subsurface_radius:.4g} scene units = {metres:.4g} m at metersPerUnit"
            + f" {s.meters_per_unit:g}: set it in scene units (skin ~0.001-0.004 m)",
        )


def _emission(s: _Surface, out: _Out) -> None:
    v = s.v
    floor = _bounds("negative-emission")[0]
    if v.emission_luminance < floor and "emission_luminance" not in s.skip:
        out.add("negative-emission", "emission_luminance", v.emission_luminance, "negative emission")
    if "emission_color" not in s.skip and any(c < floor for c in v.emission_color):
        out.add("negative-emission", "emission_color", v.emission_color, "a negative emission colour channel")
    if v.emission_luminance > _bounds("emission-luminance")[1] and "emission_luminance" not in s.skip:
        out.add(
            "emission-luminance",
            "emission_luminance",
            v.emission_luminance,
            f"emission_luminance {v.emission_luminance:.4g} nits: brighter than a candle flame or a light bulb's"
            + " glass; a lamp filament or the sun",
        )


def _thin_film(s: _Surface, out: _Out) -> None:
    v = s.v
    lo, hi = _bounds("thin-film-thickness")
    if v.thin_film_weight > 0.05 and "thin_film_thickness" not in s.skip and not lo <= v.thin_film_thickness <= hi:
        out.add(
            "thin-film-thickness",
            "thin_film_thickness",
            v.thin_film_thickness,
            f"thin_film_thickness {v.thin_film_thickness:.4g} um: interference colours need films of ~0.05-2 um",
        )


#: The rule checks, in the order their findings are listed.
_CHECKS = (
    _value_ranges,
    _metal_f0,
    _dielectric_albedo,
    _dielectric_ior,
    _coat_ior,
    _smooth_dielectric,
    _transmission,
    _subsurface_radius,
    _emission,
    _thin_film,
)


def check_surface(
    v: SurfaceValues, meters_per_unit: float = 1.0, material: str = "", shader: str = ""
) -> list[PhysicsFinding]:
    """The rules of :data:`RULES` applied to one surface's values."""
    out = _Out(material, shader)
    surface = _Surface(v, meters_per_unit, material)
    for check in _CHECKS:
        check(surface, out)
    return out.found


def surface_values(params: Any, meters_per_unit: float = 1.0) -> SurfaceValues:
    """The values a look's OpenPBR shader gets from :class:`~usd_text2mat.core.params.MaterialParams`, exactly as
    :func:`usd_text2mat.usd.author.openpbr_values` authors them (lengths in scene units)."""
    fields = SurfaceValues.__dataclass_fields__
    values = {k: v for k, v in openpbr_values(params, meters_per_unit).items() if k in fields}
    return SurfaceValues(**values)
