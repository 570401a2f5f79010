"""physicallybased.info's materials as knowledge-base rows (names, aliases, measured values)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from ...core.params import KIND_THRESHOLD
from .values import PB_DEPTH_M, PB_RADIUS_M, finish_params, radius

#: Abbreviations that are other words too ("pet", "abs") or too short to name a plastic on their own.
AMBIGUOUS = frozenset({"pet", "pp", "pc", "pur", "abs", "pe", "ps"})


def pb_noun(name: str) -> tuple[str, list[str]]:
    """'Juice (Apple)' -> ('apple juice', ['juice']); 'Plastic (PVC)' -> ('pvc plastic', ['pvc'])."""
    if "(" in name:
        head, qual = name.split("(", 1)
        head, qual = head.strip().lower(), qual.rstrip(")").strip().lower()
        return f"{qual} {head}", [qual] if head in {"plastic"} and qual not in AMBIGUOUS else []
    return name.lower(), []


#: physicallybased.info tags that are names a person uses for that material (synonyms, spelling variants, trade
#: names). Every other tag is a category or a use ("audio", "acoustics", "sss", "coat", "gem", "grey") or another
#: material ("clay" on terracotta, "rubber" on tire, "ice" on snow), and never becomes an alias; ambiguous
#: abbreviations ("pet", "pp", "pc", "pur") neither.
NAME_TAGS = frozenset(
    {
        "plexi", "pmma", "polymethyl methacrylate", "aluminium", "corrugated fiberboard", "caesium", "chrome",
        "styrofoam", "tarmac", "bitumen", "petrol", "polycarbonate", "nacre", "polyethylene terephthalate",
        "crude oil", "vitreous china", "polypropylene", "polyurethane", "polyvinyl chloride", "pvc", "tyre",
        "epidermis", "bk7", "middle gray",
    }
)  # fmt: skip


def physicallybased(root: Path) -> list[dict[str, Any]]:
    rows = []
    for m in json.loads((root / "physicallybased/materials_v2.json").read_text())["data"]:
        color = next((c["color"] for c in m.get("color", []) if c["colorSpace"] == "srgb-linear"), None)
        p: dict[str, Any] = {
            "base_metalness": m.get("metalness", 0),
            "specular_roughness": m.get("roughness", 0.5),
            "transmission_weight": m.get("transmission", 0) or 0,
        }
        if color:
            p["base_color"] = color
        if m.get("ior"):
            p["specular_ior"] = m["ior"][0] if isinstance(m["ior"], list) else m["ior"]
        if m.get("subsurfaceRadius"):
            p["subsurface_weight"] = 0.8
            p.update(radius(m["subsurfaceRadius"], PB_RADIUS_M))
        if color and p["transmission_weight"] > KIND_THRESHOLD:
            p["transmission_color"] = color  # the colour a transmissive medium gives is its tint
            if m.get("transmissionDepth"):
                p["transmission_depth"] = float(m["transmissionDepth"]) * PB_DEPTH_M
        if m.get("thinFilmThickness"):
            nm = m["thinFilmThickness"]
            nm = nm[2] if len(nm) > 2 else sum(nm) / len(nm)  # [min, max, typical] or [min, max]
            p.update(thin_film_weight=1.0, thin_film_thickness=nm / 1000.0, thin_film_ior=m.get("thinFilmIor", 1.4))
            if "bubble" in m["name"].lower():
                p["geometry_thin_walled"] = True
        cats = [c.lower() for c in m.get("category", [])]
        if "car paint" in m["name"].lower():
            p["coat_weight"] = 1.0
            p["coat_roughness"] = 0.02
        if "anodized" in m["name"].lower() and p["base_metalness"] >= 0.9 and "thinFilmThickness" not in m:
            # a dyed anodic oxide is a transparent coloured layer over the bare metal: the metal keeps its F0
            # (physicallybased.info's specular colour), the dye tints the coat
            f82 = next(s for s in m["specularColor"] if "F82" in s["format"])["color"]
            bare = next(c["color"] for c in f82 if c["colorSpace"] == "srgb-linear")
            p.update(coat_weight=1.0, coat_roughness=0.05, coat_ior=1.65, coat_color=color)
            p["base_color"] = [min(1.0, c) for c in bare]
        noun, aliases = pb_noun(m["name"])
        aliases += [t.lower() for t in m.get("tags", []) if t.lower() in NAME_TAGS]
        rows.append(
            {
                "name": noun,
                "aliases": sorted(set(aliases) - {noun}),
                "category": cats[0] if cats else "",
                "params": finish_params(p),
                "source": f"physicallybased.info: {m['name']}",
                "license": "CC0-1.0",
                "priority": 0,
            }
        )
    return rows
