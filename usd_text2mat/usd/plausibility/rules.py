"""The plausibility rules: what each checks, the range a real material falls in, and its source."""

from __future__ import annotations

import re
from dataclasses import dataclass
from functools import cache

from ...materials import knowledge
from ...materials.lexicon import lexicon
from ...materials.limits import HIGH_INDEX_IOR, MIN_METAL_F0


@dataclass(frozen=True)
class Rule:
    """A plausibility rule: what it judges, the range in words (``expected``) and in numbers (``low`` / ``high``,
    what the check compares with; ``tests/usd/test_plausibility.py`` keeps the two in agreement), and its source."""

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


def high_index(material: str) -> bool:
    """Whether a material prim's name (``/World/Looks/Cubic_Zirconia_Ring``) names a high-index medium."""
    leaf = re.sub(r"([a-z])([A-Z])", r"\1 \2", material.rsplit("/", 1)[-1])
    words = " " + " ".join(re.findall(r"[a-z0-9]+", leaf.lower())) + " "
    return any(f" {n} " in words for n in high_index_names())
