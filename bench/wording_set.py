"""Generate the wording set: material names x modifier classes, with the identity and checks a shading
reference gives (issue 21). Writes ``usd_text2mat/materials/knowledge/data/wording_set.tsv``; run once and commit the
table *before* the work it scores (``.venv/bin/python bench/wording_set.py``; the output is deterministic).

Columns: ``prompt``, ``class`` (bare, neutral, colour_first, form, condition, finish), ``material`` (the
material the words name), ``identity`` (metal / dielectric / transparent: what a shading reference makes of
the surface), ``checks`` (``;``-separated, see ``usd_text2mat.training.wording``), ``part`` (validation / test by a
salted hash of the material, so every prompt of one material is on one side).

Sources of the expectations: metals are conductors (F0 >= 0.5 luminance, no diffuse: physicallybased.info,
Substance PBR guide); wood, stone, fabric, paint and plastics are opaque dielectrics with IOR 1.4-1.6;
glass, water, ice and gems transmit (Hecht, *Optics*: IOR 1.31-2.42). A colour word inside a material's own
name is no colour ("lime mortar" is grey, "silver fir" is wood); a pigment name before "paint" is its hue
("ivory black" is black). Rust is iron oxide (a dielectric); verdigris is copper's patina (a dielectric);
plating, leaf and foil show the plated metal.
"""

from __future__ import annotations

import csv
import hashlib
from pathlib import Path

OUT = Path(__file__).resolve().parent.parent / "usd_text2mat" / "materials" / "knowledge" / "data" / "wording_set.tsv"
SALT = "wording-v1"

METALS = (
    "gold", "silver", "copper", "brass", "bronze", "steel", "stainless steel", "aluminium", "iron", "cast iron",
    "titanium", "chrome", "nickel", "zinc", "tin", "platinum", "pewter", "wrought iron", "tungsten", "lead",
)  # fmt: skip
DIELECTRICS = (
    "oak", "walnut", "pine", "maple", "teak", "mahogany", "birch", "marble", "granite", "concrete", "brick",
    "leather", "cotton", "wool", "velvet", "denim", "silk", "rubber", "plastic", "porcelain", "ceramic", "paper",
    "cork", "terracotta", "slate", "plaster", "linen", "felt", "cardboard", "ebony",
)  # fmt: skip
TRANSPARENT = ("glass", "water", "ice", "diamond", "acrylic", "borosilicate glass", "quartz", "white wine")
HIGH_INDEX = {"diamond"}

#: Tokens that never change what a material is: grades, alloy numbers, brands, quantities, articles, containers.
NEUTRAL_GENERIC = (
    "a sheet of {m}", "a block of {m}", "the {m}", "IKEA {m}", "premium grade {m}", "some {m}", "a piece of {m}",
    "10 kg of {m}", "{m}, grade A", "two slabs of {m}", "commercial grade {m}", "a roll of {m}", "type 2 {m}",
    "a 3 mm {m} panel", "Home Depot {m}", "#1 {m}", "an {m} sample", "the old {m}",
)  # fmt: skip
NEUTRAL_SPECIFIC = {
    "gold": ("14k gold", "18k gold", "24 carat gold", "18ct gold"),
    "silver": ("925 silver", ".999 fine silver"),
    "stainless steel": ("304 stainless steel", "316L stainless steel", "18/8 stainless steel"),
    "aluminium": ("6061 aluminium", "6061-T6 aluminum", "7075 aluminium"),
    "titanium": ("grade 5 titanium", "Ti-6Al-4V titanium"),
    "steel": ("A36 steel", "1018 steel", "S275 steel"),
    "brass": ("C360 brass", "CZ121 brass"),
    "copper": ("C110 copper", "99.9% copper"),
    "plastic": ("ABS-grade plastic", "food-grade plastic"),
    "oak": ("2x4 oak", "FSC-certified oak"),
    "pine": ("2x4 pine", "#2 pine"),
    "glass": ("6 mm glass", "float glass 4mm"),
}

#: (prompt, material, identity, checks): colour or another material first in a material's own name.
COLOUR_FIRST = (
    ("pink gold", "gold", "metal", "red>=blue"),
    ("green gold", "gold", "metal", ""),
    ("white gold", "gold", "metal", "chroma<=12"),
    ("rose gold", "gold", "metal", "red>=blue"),
    ("red gold", "gold", "metal", "red>=blue"),
    ("yellow gold", "gold", "metal", "red>=blue"),
    ("lime mortar", "mortar", "dielectric", "chroma<=15"),
    ("lime plaster", "plaster", "dielectric", "chroma<=15"),
    ("silver fir", "wood", "dielectric", ""),
    ("silver birch", "birch", "dielectric", ""),
    ("silver maple", "maple", "dielectric", ""),
    ("copper beech", "wood", "dielectric", ""),
    ("ivory black paint", "paint", "dielectric", "lum<=0.05"),
    ("lamp black paint", "paint", "dielectric", "lum<=0.05"),
    ("titanium white paint", "paint", "dielectric", "lum>=0.5"),
    ("cadmium red paint", "paint", "dielectric", "hue=red"),
    ("cadmium yellow paint", "paint", "dielectric", "hue=yellow"),
    ("cobalt blue paint", "paint", "dielectric", "hue=blue"),
    ("chrome yellow paint", "paint", "dielectric", "hue=yellow"),
    ("ultramarine blue paint", "paint", "dielectric", "hue=blue"),
    ("prussian blue paint", "paint", "dielectric", "hue=blue"),
    ("zinc white paint", "paint", "dielectric", "lum>=0.5"),
    ("steel blue paint", "paint", "dielectric", "hue=blue"),
    ("gunmetal grey paint", "paint", "dielectric", "chroma<=15"),
    ("copper red glaze", "glaze", "dielectric", "hue=red"),
    ("olive wood", "wood", "dielectric", ""),
    ("cherry wood", "cherry wood", "dielectric", ""),
    ("rosewood", "wood", "dielectric", ""),
    ("black walnut", "walnut", "dielectric", "lum<=0.15"),
    ("red oak", "oak", "dielectric", ""),
    ("white oak", "oak", "dielectric", ""),
    ("yellow pine", "pine", "dielectric", ""),
    ("red cedar", "wood", "dielectric", ""),
    ("white marble", "marble", "dielectric", "lum>=0.5"),
    ("black granite", "granite", "dielectric", "lum<=0.1"),
    ("golden oak", "oak", "dielectric", ""),
    ("milk glass", "glass", "dielectric", "lum>=0.5"),
    ("amber glass", "glass", "transparent", ""),
    ("bronze glass", "glass", "transparent", ""),
    ("smoked glass", "glass", "transparent", ""),
    ("cobalt glass", "glass", "transparent", "hue=blue"),
    ("ruby glass", "glass", "transparent", ""),
    ("olive oil", "olive oil", "transparent", ""),
    ("red wine", "red wine", "transparent", ""),
    ("white wine", "white wine", "transparent", ""),
    ("golden syrup", "syrup", "transparent", ""),
    ("blue cheese", "cheese", "dielectric", ""),
    ("orange peel", "peel", "dielectric", "hue=orange"),
    ("silver sand", "sand", "dielectric", ""),
    ("gold paint", "paint", "dielectric", "red>=blue"),
    ("platinum blonde hair", "hair", "dielectric", ""),
    ("iron oxide red paint", "paint", "dielectric", "hue=red"),
    ("chrome green paint", "paint", "dielectric", "hue=green"),
    ("emerald green glass", "glass", "transparent", "hue=green"),
    ("copper sulphate blue paint", "paint", "dielectric", "hue=blue"),
)

#: (prompt, material, identity, checks): leaf, foil, plating, veneer, sheet - the visible material decides.
FORMS = (
    ("gold leaf", "gold", "metal", "red>=blue"),
    ("silver leaf", "silver", "metal", "chroma<=12"),
    ("copper leaf", "copper", "metal", "red>=blue"),
    ("aluminium foil", "aluminium", "metal", ""),
    ("aluminum foil", "aluminium", "metal", ""),
    ("tin foil", "tin", "metal", ""),
    ("gold foil", "gold", "metal", "red>=blue"),
    ("copper foil", "copper", "metal", ""),
    ("oak veneer", "oak", "dielectric", ""),
    ("walnut veneer", "walnut", "dielectric", ""),
    ("maple veneer", "maple", "dielectric", ""),
    ("teak veneer", "teak", "dielectric", ""),
    ("chrome-plated steel", "chrome", "metal", "rough<=0.2"),
    ("chrome plated brass", "chrome", "metal", "rough<=0.2"),
    ("gold-plated brass", "gold", "metal", "red>=blue"),
    ("gold plated silver", "gold", "metal", "red>=blue"),
    ("silver-plated copper", "silver", "metal", "chroma<=12"),
    ("nickel-plated brass", "nickel", "metal", ""),
    ("copper sheet", "copper", "metal", ""),
    ("steel plate", "steel", "metal", ""),
    ("brass wire", "brass", "metal", ""),
    ("copper wire", "copper", "metal", ""),
    ("stainless steel mesh", "stainless steel", "metal", ""),
    ("sheet glass", "glass", "transparent", ""),
    ("plate glass", "glass", "transparent", ""),
    ("glass sheet", "glass", "transparent", ""),
    ("marble slab", "marble", "dielectric", ""),
    ("granite slab", "granite", "dielectric", ""),
    ("oak plank", "oak", "dielectric", ""),
    ("pine board", "pine", "dielectric", ""),
    ("sheet steel", "steel", "metal", ""),
    ("brass tubing", "brass", "metal", ""),
    ("copper pipe", "copper", "metal", ""),
    ("aluminium extrusion", "aluminium", "metal", ""),
    ("birch plywood", "birch", "dielectric", ""),
    ("leather hide", "leather", "dielectric", ""),
    ("silk thread", "silk", "dielectric", ""),
    ("cotton yarn", "cotton", "dielectric", ""),
    ("ice cube", "ice", "transparent", ""),
    ("glass bead", "glass", "transparent", ""),
)

#: Condition words: (template, applies to, identity rule, checks). identity "same" keeps the material's.
CONDITIONS = (
    ("wet {m}", DIELECTRICS[:12] + METALS[:6], "same", "rough<=bare"),
    ("scratched {m}", METALS, "same", "rough>=bare"),
    ("tarnished {m}", ("silver", "brass", "copper", "bronze", "pewter", "nickel"), "same", "lum<=bare"),
    ("rusty {m}", ("iron", "steel", "cast iron", "wrought iron"), "dielectric", "rough>=0.4"),
    ("weathered {m}", ("oak", "pine", "teak", "walnut", "concrete", "brick", "leather"), "same", ""),
    ("worn {m}", ("leather", "oak", "brass", "steel", "denim", "velvet", "marble", "aluminium"), "same", ""),
    ("dusty {m}", ("glass", "marble", "steel", "plastic", "leather", "brass"), "same", "rough>=bare"),
)

#: Finish words: (template, applies to, checks); the identity stays the material's.
FINISHES = (
    ("polished {m}", METALS[:12] + ("marble", "granite", "oak", "concrete"), "rough<=0.25"),
    ("brushed {m}", ("steel", "stainless steel", "aluminium", "brass", "copper", "nickel", "titanium", "gold"),
     "rough>=0.1"),
    ("matte {m}", ("plastic", "ceramic", "porcelain", "paper", "steel", "aluminium", "oak", "leather"), "rough>=0.4"),
    ("glossy {m}", ("plastic", "ceramic", "porcelain", "leather", "oak", "paper", "marble", "rubber"), "glossy"),
    ("frosted {m}", ("glass", "acrylic", "borosilicate glass", "quartz"), "rough>=0.2"),
    ("satin {m}", ("steel", "nickel", "brass", "plastic", "oak"), ""),
)  # fmt: skip


def part_of(material: str) -> str:
    h = int(hashlib.sha256(f"{SALT}:{material}".encode()).hexdigest()[:8], 16)
    return "validation" if h % 2 == 0 else "test"


def identity_of(material: str) -> str:
    if material in METALS:
        return "metal"
    if material in TRANSPARENT:
        return "transparent"
    return "dielectric"


def base_checks(identity: str, material: str) -> list[str]:
    checks = [f"id={identity}"]
    if identity != "metal" and material not in HIGH_INDEX:
        checks.append("ior<=2.0")
    return checks


def rows() -> list[dict[str, str]]:
    out: list[dict[str, str]] = []
    seen: set[str] = set()

    def add(prompt: str, cls: str, material: str, identity: str, extra: str) -> None:
        if prompt.lower() in seen:
            return
        seen.add(prompt.lower())
        checks = base_checks(identity, material) + [c for c in extra.split(";") if c]
        out.append(
            {
                "prompt": prompt,
                "class": cls,
                "material": material,
                "identity": identity,
                "checks": ";".join(checks),
                "part": part_of(material),
            }
        )

    every = METALS + DIELECTRICS + TRANSPARENT
    for m in every:
        add(m, "bare", m, identity_of(m), "")
    for i, m in enumerate(every):
        specific = NEUTRAL_SPECIFIC.get(m, ())
        generic = [NEUTRAL_GENERIC[(3 * i + j) % len(NEUTRAL_GENERIC)].format(m=m) for j in range(3)]
        for p in (*specific, *generic):
            add(p, "neutral", m, identity_of(m), "same_as_bare")
    for p, m, ident, checks in COLOUR_FIRST:
        add(p, "colour_first", m, ident, checks)
    for p, m, ident, checks in FORMS:
        add(p, "form", m, ident, checks)
    for template, materials, rule, checks in CONDITIONS:
        for m in materials:
            ident = identity_of(m) if rule == "same" else rule
            add(template.format(m=m), "condition", m, ident, checks)
    for template, materials, checks in FINISHES:
        for m in materials:
            add(template.format(m=m), "finish", m, identity_of(m), checks)
    return out


def main() -> None:
    data = rows()
    with OUT.open("w", encoding="utf-8", newline="") as fh:
        fh.write("# Wording set (issue 21), generated by bench/wording_set.py - do not edit by hand.\n")
        w = csv.DictWriter(fh, ["prompt", "class", "material", "identity", "checks", "part"], delimiter="\t")
        w.writeheader()
        w.writerows(data)
    by: dict[str, int] = {}
    for r in data:
        by[f"{r['class']}/{r['part']}"] = by.get(f"{r['class']}/{r['part']}", 0) + 1
    print(f"{len(data)} prompts -> {OUT}")
    print(", ".join(f"{k} {v}" for k, v in sorted(by.items())))


if __name__ == "__main__":
    main()
