"""Physical plausibility of UsdShade materials: ``usd-text2mat validate --physics`` and :func:`check_physics`.

Works on any stage, ours or not: every ``UsdPreviewSurface`` and OpenPBR (``ND_open_pbr_surface_surfaceshader``)
shader under a Material is read (authored constant inputs, else the schema's fallback; connected inputs are
textures or networks and are not judged). Each rule says what it checks, the range a real material falls in, and
where that range comes from (:data:`RULES`). Findings are ``implausible`` (no real material has it) or ``check``
(real materials can have it, but rarely; worth a look).
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable, Iterator
from dataclasses import asdict, dataclass, field
from functools import cache
from typing import Any

from ..core.params import KIND_THRESHOLD
from ..materials import knowledge
from ..materials.colour import (
    hull_distance,
    in_pointer_gamut,
    linear_to_lab,
    luminance,
    packaged_metal_hull,
    pointer_applies,
)
from ..materials.lexicon import lexicon
from ..materials.limits import HIGH_INDEX_IOR, MIN_METAL_F0
from .author import openpbr_values

__all__ = [
    "RULES",
    "PhysicsFinding",
    "SurfaceValues",
    "check_physics",
    "check_surface",
    "surface_values",
]


@dataclass(frozen=True)
class Rule:
    """A plausibility rule: what it judges, the range in words (``expected``) and in numbers (``low`` / ``high``,
    what the check compares with; ``tests/test_physics.py`` keeps the two in agreement), and its source."""

    name: str
    severity: str  # "implausible" | "check"
    what: str
    expected: str
    source: str
    low: float | None = None
    high: float | None = None


RULES: dict[str, Rule] = {
    r.name: r
    for r in (
        Rule(
            "value-range",
            "implausible",
            "a weight, colour channel or roughness outside [0, 1]",
            "0-1",
            "OpenPBR 1.1 / UsdPreviewSurface 2.5 input ranges",
            low=0.0,
            high=1.0,
        ),
        Rule(
            "albedo-range",
            "implausible",
            "the luminance of an opaque dielectric's base colour (base_weight x base_color)",
            "0.005-0.99",
            "physicallybased.info's extremes: Musou black 0.006 and Spectralon 0.99 (laboratory materials); a"
            + " display black (0, 0, 0) or white (1, 1, 1) is no surface",
            low=0.005,
            high=0.99,
        ),
        Rule(
            "albedo-everyday",
            "check",
            "the luminance of an opaque dielectric's base colour, against everyday materials",
            "0.015-0.95",
            "physicallybased.info: charcoal 0.02 and tyre rubber 0.023 to cream 0.90 and toothpaste 0.94",
            low=0.015,
            high=0.95,
        ),
        Rule(
            "surface-gamut",
            "check",
            "an opaque dielectric's base colour outside Pointer's gamut of real surface colours (for lightness L*"
            + " 15-90, the range Pointer's samples cover)",
            "inside Pointer's gamut",
            "Pointer (1980), 'The gamut of real surface colours', via colour-science",
        ),
        Rule(
            "metal-dark-f0",
            "implausible",
            "the luminance of a metal's base colour (its F0)",
            ">= 0.30",
            "physicallybased.info metals from measured optical constants: silicon 0.37, titanium 0.41, iron 0.52"
            + " ... silver 0.99. A black metal is an oxide, paint or coating: a dark dielectric or a coat over metal",
            low=MIN_METAL_F0,
        ),
        Rule(
            "metal-f0-colour",
            "implausible",
            "a metal's F0 colour (CIELAB a*, b*) away from every measured metal and their mixtures (alloys)",
            "within 8 units of the hull of measured metals' a*b*",
            "physicallybased.info metals from measured optical constants (copper a*b* 11.8/13.1, gold -0.9/41.1,"
            + " silicon 0.5/-6.3 ...); pinks, greens and blues are coatings or anodising, not bare metal",
            high=8.0,
        ),
        Rule(
            "dielectric-ior",
            "implausible",
            "the IOR of a dielectric (specular or coat)",
            "1.0-3.0",
            "Hecht, Optics (ior.tsv: vacuum 1.0 ... diamond 2.42); rutile ~2.9 is about the highest common solid",
            low=1.0,
            high=3.0,
        ),
        Rule(
            "dielectric-metal-ior",
            "implausible",
            "the specular IOR of a dielectric above 2.0 - a metal's IOR left on a paint, enamel or oxide - unless"
            + " the material's name is a high-index medium",
            "<= 2.0, or a high-index medium by name (diamond 2.42, rutile 2.61, moissanite 2.65, cubic zirconia 2.17)",
            "Hecht, Optics: glasses 1.45-1.9, polymers 1.3-1.7, water 1.33; above 2.0 only high-index crystals"
            + " (knowledge base and lexicon rows with their own IOR)",
            high=HIGH_INDEX_IOR,
        ),
        Rule(
            "smooth-dielectric",
            "check",
            "roughness below 0.01 on an opaque dielectric without a coat",
            ">= 0.01 unless glazed, lacquered, polished or wet",
            "physicallybased.info gives 0 only for glazed, polished or liquid surfaces (porcelain, marble, milk)",
            low=0.01,
        ),
        Rule(
            "transmissive-metal",
            "implausible",
            "transmission on a metal",
            "transmission_weight 0 where base_metalness >= 0.5",
            "metals absorb within nanometres (their extinction coefficient k ~ 3-7, physicallybased.info)",
        ),
        Rule(
            "black-transmission",
            "implausible",
            "a transmissive material whose transmission colour transmits nothing",
            "luminance of transmission_color >= 0.01",
            "OpenPBR 1.1: transmission_color is the tint at transmission_depth; black absorbs all light",
            low=0.01,
        ),
        Rule(
            "subsurface-radius",
            "check",
            "the subsurface mean free path in metres (subsurface_radius x metersPerUnit)",
            "0.0001-0.1 m",
            "Jensen et al. 2001 measured mean free paths: skin 1-4 mm, marble ~2-9 mm, whole milk ~2-5 mm",
            low=0.0001,
            high=0.1,
        ),
        Rule(
            "coat-ior",
            "implausible",
            "the IOR of a clear coat",
            "1.3-2.0",
            "lacquers, varnishes and clear coats: 1.4-1.6 (Hecht; polyurethane 1.5)",
            low=1.3,
            high=2.0,
        ),
        Rule(
            "negative-emission",
            "implausible",
            "negative emission (luminance or a colour channel)",
            ">= 0",
            "radiance is non-negative",
            low=0.0,
        ),
        Rule(
            "emission-luminance",
            "check",
            "the emitted luminance of a surface",
            "<= 1e5 nits",
            "OpenPBR examples: LCD 200 nits, light bulb 10,000 nits; a 1400 K blackbody (lava) ~2,400 nits;"
            + " filaments (~1e7) and the sun (1.6e9) are light sources, not materials",
            high=100000.0,
        ),
        Rule(
            "thin-film-thickness",
            "check",
            "the thickness of an interference (thin) film",
            "0.05-2 um",
            "physicallybased.info: Soap Bubble 10-1000 nm, Titanium (Anodized) 20-300 nm, Pearl 200-700 nm;"
            + " OpenPBR 1.1 gives thin_film_thickness in micrometres",
            low=0.05,
            high=2.0,
        ),
    )
}


@dataclass(frozen=True)
class SurfaceValues:
    """What the rules read, whichever shader it came from (OpenPBR names)."""

    base_color: tuple[float, float, float] = (0.8, 0.8, 0.8)
    base_weight: float = 1.0
    base_metalness: float = 0.0
    specular_roughness: float = 0.3
    specular_ior: float = 1.5
    transmission_weight: float = 0.0
    transmission_color: tuple[float, float, float] = (1.0, 1.0, 1.0)
    subsurface_weight: float = 0.0
    subsurface_radius: float = 1.0
    coat_weight: float = 0.0
    coat_ior: float = 1.6
    coat_color: tuple[float, float, float] = (1.0, 1.0, 1.0)
    subsurface_color: tuple[float, float, float] = (0.8, 0.8, 0.8)
    fuzz_color: tuple[float, float, float] = (1.0, 1.0, 1.0)
    thin_film_weight: float = 0.0
    thin_film_thickness: float = 0.5
    emission_luminance: float = 0.0
    emission_color: tuple[float, float, float] = (1.0, 1.0, 1.0)
    geometry_opacity: float = 1.0
    #: which inputs the shader authored (others are the schema's fallbacks)
    authored: frozenset[str] = frozenset()
    #: inputs driven by a connection (textures, networks): not judged
    connected: frozenset[str] = frozenset()


@dataclass(frozen=True)
class PhysicsFinding:
    """One rule a shader breaks: where, the value, what was expected, and the source of that range."""

    rule: str
    severity: str
    material: str
    shader: str
    input: str
    value: Any
    expected: str
    message: str
    source: str

    def to_json_dict(self) -> dict[str, Any]:
        return asdict(self)


@cache
def high_index_names() -> frozenset[str]:
    """Names of dielectrics whose IOR exceeds :data:`HIGH_INDEX_IOR`: knowledge-base rows and lexicon names
    (with their own IOR, or taking such a row's values)."""
    kb = {e.name for e in knowledge.index_entries() if e.params.specular_ior > HIGH_INDEX_IOR and not e.params.is_metal}
    names = set(kb) | {a for e in knowledge.index_entries() if e.name in kb for a in e.aliases}
    for name, entry in lexicon().entries.items():
        if (entry.ior is not None and entry.ior > HIGH_INDEX_IOR) or (entry.ior is None and entry.material in kb):
            names.add(name)
    return frozenset(names)


def _high_index(material: str) -> bool:
    """Whether a material prim's name (``/World/Looks/Cubic_Zirconia_Ring``) names a high-index medium."""
    leaf = re.sub(r"([a-z])([A-Z])", r"\1 \2", material.rsplit("/", 1)[-1])
    words = " " + " ".join(re.findall(r"[a-z0-9]+", leaf.lower())) + " "
    return any(f" {n} " in words for n in high_index_names())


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
    elif v.specular_ior > _bounds("dielectric-metal-ior")[1] and not _high_index(s.material):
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
