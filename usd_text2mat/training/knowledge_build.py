"""Rebuild the packaged knowledge base from the project's source data folder.

Developer tool, not used at run time. Run from the repository root::

    python -m usd_text2mat.training.knowledge_build PATH_TO_SHARED_DATA

``PATH_TO_SHARED_DATA`` is the folder holding ``physicallybased/``, ``materialx_presets/``,
``openpbr_examples/``, ``colors/``, ``ior/``, ``nltk_data/`` and ``norms/``. The outputs are written to
``usd_text2mat/materials/knowledge/data/`` with each source's licence beside them; ``SOURCES.md`` there lists them.
Every material row records the source it came from.
"""

from __future__ import annotations

import csv
import json
import re
import shutil
import sys
import warnings
from pathlib import Path
from typing import Any

from ..core.params import KIND_THRESHOLD
from ..materials import knowledge
from ..materials.colour import (
    colour_science,
    lab_to_linear,
    linear_to_lab,
    metal_hull,
    nearest_on_hull,
    within_pointer_gamut,
)

KNOWLEDGE = Path(knowledge.__file__).resolve().parent  # the data is written into the installed package
OUT = KNOWLEDGE / "data"
CURATED = KNOWLEDGE / "curated_materials.tsv"
CURATED_LOBES = KNOWLEDGE / "curated_lobes.tsv"

# ACEScg (AP1, D60) -> linear Rec.709 (D65, Bradford); the OpenPBR examples are authored in ACEScg.
AP1_TO_REC709 = (
    (1.70505, -0.62179, -0.08326),
    (-0.13026, 1.14080, -0.01055),
    (-0.02400, -0.12897, 1.15297),
)

DEFAULTS: dict[str, Any] = {
    "base_metalness": 0.0,
    "specular_roughness": 0.5,
    "specular_weight": 1.0,
    "specular_roughness_anisotropy": 0.0,
    "coat_weight": 0.0,
    "coat_roughness": 0.1,
    "fuzz_weight": 0.0,
    "subsurface_weight": 0.0,
    "base_color": [0.8, 0.8, 0.8],
    "transmission_weight": 0.0,
    "specular_ior": 1.5,
}


def clamp(x: float, lo: float = 0.0, hi: float = 1.0) -> float:
    return max(lo, min(hi, float(x)))


def srgb_to_linear(c: float) -> float:
    return c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4


def hex_to_linear(h: str) -> list[float]:
    h = h.strip().lstrip("#")
    rgb = [int(h[i : i + 2], 16) / 255.0 for i in (0, 2, 4)]
    return [round(srgb_to_linear(c), 5) for c in rgb]


def acescg_to_rec709(rgb: list[float]) -> list[float]:
    return [round(clamp(sum(m * c for m, c in zip(row, rgb, strict=True))), 5) for row in AP1_TO_REC709]


#: Lobe fields a source row may give (OpenPBR names; lengths in metres, film thickness in micrometres).
LOBE_COLORS = ("transmission_color", "subsurface_color", "subsurface_radius_scale", "coat_color", "fuzz_color",
               "emission_color")  # fmt: skip
LOBE_SCALARS = {
    "transmission_depth": (0.0, 100.0),
    "subsurface_radius": (0.0, 1.0),
    "coat_ior": (1.0, 3.0),
    "fuzz_roughness": (0.0, 1.0),
    "thin_film_weight": (0.0, 1.0),
    "thin_film_thickness": (0.0, 5.0),
    "thin_film_ior": (1.0, 3.0),
    "emission_luminance": (0.0, 1e9),
}


def finish_params(p: dict[str, Any]) -> dict[str, Any]:
    out = dict(DEFAULTS)
    out.update({k: v for k, v in p.items() if v is not None})
    for k in DEFAULTS:
        if k == "base_color":
            out[k] = [round(clamp(c), 5) for c in out[k]]
        elif k == "specular_ior":
            out[k] = round(clamp(out[k], 1.0, 3.0), 4)
        else:
            out[k] = round(clamp(out[k]), 4)
    for k in LOBE_COLORS:
        if out.get(k) is not None:
            out[k] = [round(clamp(c), 5) for c in out[k]]
    for k, (lo, hi) in LOBE_SCALARS.items():
        if k in out:
            out[k] = round(clamp(float(out[k]), lo, hi), 6)
    if "geometry_thin_walled" in out:
        out["geometry_thin_walled"] = bool(out["geometry_thin_walled"])
    return out


def radius(rgb: list[float], metres_per_value: float) -> dict[str, Any]:
    """A per-channel mean free path as OpenPBR's radius (the largest channel, metres) and scale."""
    top = max(rgb)
    return {"subsurface_radius": top * metres_per_value, "subsurface_radius_scale": [c / top for c in rgb]}


#: physicallybased.info gives no units. subsurfaceRadius reads as centimetres: its skin values (0.367, 0.137,
#: 0.068) are Christensen & Burley's (2015) 3.67/1.37/0.68 mm diffuse mean free paths. transmissionDepth reads as
#: millimetres: water's 100 then gives its measured red absorption (~0.35 /m: 0.97 left after 0.1 m) and red
#: wine's 1 a dark red at 1 mm, where centimetres would make both near black. thinFilmThickness is nanometres.
PB_RADIUS_M, PB_DEPTH_M = 0.01, 0.001


def floats(s: str) -> list[float]:
    return [float(x) for x in s.replace(",", " ").split()]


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


OPENPBR_KEYS = {
    "base_metalness": "base_metalness",
    "specular_roughness": "specular_roughness",
    "specular_weight": "specular_weight",
    "specular_roughness_anisotropy": "specular_roughness_anisotropy",
    "coat_weight": "coat_weight",
    "coat_roughness": "coat_roughness",
    "fuzz_weight": "fuzz_weight",
    "subsurface_weight": "subsurface_weight",
    "transmission_weight": "transmission_weight",
    "specular_ior": "specular_ior",
}
STDSURF_KEYS = {
    "metalness": "base_metalness",
    "specular_roughness": "specular_roughness",
    "specular": "specular_weight",
    "specular_anisotropy": "specular_roughness_anisotropy",
    "coat": "coat_weight",
    "coat_roughness": "coat_roughness",
    "sheen": "fuzz_weight",
    "subsurface": "subsurface_weight",
    "transmission": "transmission_weight",
    "specular_IOR": "specular_ior",
}
SIMPLE_KEYS = {  # glTF PBR, Disney principled, UsdPreviewSurface
    "metallic": "base_metalness",
    "roughness": "specular_roughness",
    "anisotropic": "specular_roughness_anisotropy",
    "clearcoat": "coat_weight",
    "clearcoat_roughness": "coat_roughness",
    "clearcoatRoughness": "coat_roughness",
    "sheen": "fuzz_weight",
    "subsurface": "subsurface_weight",
    "transmission": "transmission_weight",
    "specTrans": "transmission_weight",
    "ior": "specular_ior",
}


def preset_noun(stem: str) -> str:
    for pre in ("open_pbr_", "standard_surface_", "usd_preview_surface_", "gltf_pbr_", "disney_principled_"):
        stem = stem.removeprefix(pre)
    stem = stem.replace("carpaint", "car paint").replace("soapbubble", "soap bubble")
    stem = stem.replace("metal_brushed", "brushed metal").replace("glass_tinted", "tinted glass")
    stem = stem.replace("thin_film", "thin film").replace("lightbulb", "light bulb")
    return stem.replace("_", " ").lower()


def openpbr_examples(root: Path) -> list[dict[str, Any]]:
    rows = []
    for m in json.loads((root / "openpbr_examples/openpbr_example_materials.json").read_text()):
        prm = m["params"]
        p: dict[str, Any] = {dst: float(prm[src]) for src, dst in OPENPBR_KEYS.items() if src in prm}
        col = prm.get("transmission_color") if float(prm.get("transmission_weight", 0)) > KIND_THRESHOLD else None
        col = col or prm.get("base_color")
        if col:
            p["base_color"] = acescg_to_rec709(floats(col))
        name = m["material"].replace("_", " ").lower()
        if name == "default":
            continue
        for k in LOBE_COLORS:
            if k in prm and k != "subsurface_radius_scale":
                p[k] = acescg_to_rec709(floats(prm[k]))
        if "subsurface_radius_scale" in prm:  # physicallybased.info's radii, same units (see PB_RADIUS_M)
            p.update(radius(floats(prm["subsurface_radius_scale"]), PB_RADIUS_M))
        if "transmission_depth" in prm:
            p["transmission_depth"] = float(prm["transmission_depth"]) * PB_DEPTH_M
        for k in ("coat_ior", "fuzz_roughness", "thin_film_weight", "thin_film_thickness", "thin_film_ior",
                  "emission_luminance"):  # fmt: skip
            if k in prm:
                p[k] = float(prm[k])
        if prm.get("geometry_thin_walled") == "true":
            p["geometry_thin_walled"] = True
        rows.append(
            {
                "name": name,
                "aliases": [],
                "category": "",
                "params": finish_params(p),
                "source": f"OpenPBR examples: {m['file']}",
                "license": "Apache-2.0",
                "priority": 2,
            }
        )
    return rows


def materialx_presets(root: Path) -> list[dict[str, Any]]:
    rows = []
    for m in json.loads((root / "materialx_presets/materialx_example_presets.json").read_text()):
        if m["uses_graph_inputs"] or not m["params"]:
            continue
        stem = m["file"].removesuffix(".mtlx")
        noun = preset_noun(stem)
        if noun in {"default", "greysphere", "thin film"}:
            continue
        prm = m["params"]
        keys = {"open_pbr_surface": OPENPBR_KEYS, "standard_surface": STDSURF_KEYS}.get(m["shader"], SIMPLE_KEYS)
        p: dict[str, Any] = {dst: float(prm[src]) for src, dst in keys.items() if src in prm}
        if p.get("specular_ior") == 0:
            del p["specular_ior"]
        if m["shader"] == "gltf_pbr":
            p.setdefault("base_metalness", 1.0)  # glTF's metallicFactor defaults to 1
        if m["shader"] == "UsdPreviewSurface" and "opacity" in prm:  # glass as opacity
            p["transmission_weight"] = 1.0 - float(prm["opacity"])
        col = prm.get("base_color") or prm.get("baseColor") or prm.get("diffuseColor")
        if m["shader"] == "standard_surface" and float(prm.get("transmission", 0)) > KIND_THRESHOLD:
            col = prm.get("transmission_color", col)
        if col:
            p["base_color"] = floats(col)
        rows.append(
            {
                "name": noun,
                "aliases": [],
                "category": "",
                "params": finish_params(p),
                "source": f"MaterialX examples ({m['shader']}): {m['file']}",
                "license": "Apache-2.0",
                "priority": 3,
            }
        )
    return rows


def curated() -> list[dict[str, Any]]:
    rows = []
    lines = [ln for ln in CURATED.read_text().splitlines() if ln and not ln.startswith("#")]
    for rec in csv.DictReader(lines[0:], delimiter="\t"):
        p = {
            "base_color": hex_to_linear(rec["hex"]),
            "base_metalness": float(rec["metal"]),
            "specular_roughness": float(rec["rough"]),
            "specular_weight": float(rec["spec"]),
            "specular_roughness_anisotropy": float(rec["aniso"]),
            "coat_weight": float(rec["coat"]),
            "coat_roughness": float(rec["coat_rough"]),
            "fuzz_weight": float(rec["fuzz"]),
            "subsurface_weight": float(rec["sss"]),
            "transmission_weight": float(rec["trans"]),
            "specular_ior": float(rec["ior"]),
        }
        rows.append(
            {
                "name": rec["name"].lower(),
                "aliases": [a.strip().lower() for a in rec["aliases"].split("|") if a.strip()],
                "category": rec["category"].lower(),
                "params": finish_params(p),
                "source": "usd_text2mat curated estimate (curated_materials.tsv)",
                "license": "CC0-1.0",
                "priority": 1,
            }
        )
    return rows


def blackbody(kelvin: float) -> dict[str, Any]:
    """Emission of a blackbody at ``kelvin`` (Planck's law, CIE 1924 photopic V): luminance in nits and its
    linear Rec.709 colour (largest channel 1). Check: 2042 K gives 5.98e5 cd/m^2, the old candela's 60 cd/cm^2."""
    import numpy as np

    colour = colour_science()
    shape = colour.SpectralShape(360, 830, 1)
    sd = colour.sd_blackbody(kelvin, shape)  # W / (sr m^2 nm)
    v = colour.colorimetry.SDS_LEFS_PHOTOPIC["CIE 1924 Photopic Standard Observer"].copy().align(shape)
    nits = 683.0 * float(np.sum(sd.values * v.values))
    with warnings.catch_warnings():  # colour-science notes that it trims the spectrum to the CMFs' 360-780 nm
        warnings.simplefilter("ignore")
        xyz = colour.sd_to_XYZ(sd, method="Integration")
    rgb = np.clip(colour.XYZ_to_RGB(xyz, colour.RGB_COLOURSPACES["ITU-R BT.709"]), 0.0, None)
    rgb = rgb / rgb.max()
    return {"emission_luminance": round(nits, 3), "emission_color": [round(float(c), 5) for c in rgb]}


def curated_lobes(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Apply ``curated_lobes.tsv`` (name, field, value, source): lobe values for the rows of that name from any
    source, each with the published figure it comes from (recorded in the row's ``source``)."""
    lines = [ln for ln in CURATED_LOBES.read_text().splitlines() if ln and not ln.startswith("#")]
    by_name: dict[str, list[dict[str, str]]] = {}
    for rec in csv.DictReader(lines, delimiter="\t"):
        by_name.setdefault(rec["name"], []).append(rec)
    known = {r["name"] for r in rows}
    missing = sorted(set(by_name) - known)
    if missing:
        raise SystemExit(f"curated_lobes.tsv names no material row: {missing}")
    for r in rows:
        recs = by_name.get(r["name"], [])
        for rec in recs:
            field, value = rec["field"], rec["value"]
            if field == "emission_blackbody":
                r["params"].update(blackbody(float(value)))
            elif field in LOBE_COLORS:
                r["params"][field] = hex_to_linear(value) if value.startswith("#") else floats(value)
            elif field == "geometry_thin_walled":
                r["params"][field] = value == "true"
            else:
                r["params"][field] = float(value)
            if rec["source"] not in r["source"]:
                r["source"] += f"; {field}: {rec['source']}"
        if recs:
            r["params"] = finish_params(r["params"])
    return rows


COLOR_LISTS = [  # (file, source label, licence); earlier lists win on a name clash
    ("css4_colors.tsv", "CSS Color Module 4 named colours", "facts (W3C)"),
    ("xkcd_colors_cc0.tsv", "XKCD colour survey", "CC0-1.0"),
    ("nbsIscc_cc0.tsv", "NBS-ISCC colour names", "CC0-1.0"),
    ("werner_cc0.tsv", "Werner's Nomenclature of Colours", "CC0-1.0"),
    ("thesaurus_cc0.tsv", "Colour thesaurus", "CC0-1.0"),
    ("mlmc_english_cc0.tsv", "Many Lists Many Colours (English)", "CC0-1.0"),
]


#: Albedo luminance a colour name is mapped into (physicallybased.info: charcoal 0.02 ... toothpaste 0.94;
#: the linter's range is 0.015-0.95, so mapped colours keep a margin).
ALBEDO_RANGE = (0.03, 0.90)
#: F0 lightness (CIELAB L*) of measured metals (physicallybased.info: silicon 67 ... silver 99).
METAL_L_RANGE = (68.0, 97.0)
#: A colour word darker than this (L* of its reflectance) cannot tint a bare metal: it is an oxide, a paint or
#: a coating over it (limits.compose tints a coat over the metal, which stays a metal).
METAL_TINT_MIN_L = 50.0


def reflectance(colour: Any, lab: Any) -> Any:
    """A colour name's display colour (CIELAB) -> a plausible surface reflectance (linear Rec.709).

    Lightness: the display luminance is mapped linearly into :data:`ALBEDO_RANGE` (white paper and snow are
    ~0.85, charcoal 0.02; a display white of 1.0 is no surface). Chroma: reduced at constant hue and lightness
    until the colour lies in Pointer's gamut of real surface colours (for L* 15-90, the range Pointer's samples
    cover; above 90 the limit at 90 is used). Channels are then kept inside [0, 1].
    """
    import numpy as np

    lo, hi = ALBEDO_RANGE
    y = float(colour.Lab_to_XYZ(np.asarray(lab, float))[1])
    y2 = lo + (hi - lo) * min(max(y, 0.0), 1.0)
    light = 116.0 * (y2 ** (1.0 / 3.0) if y2 > 216 / 24389 else (24389 / 27 * y2 + 16) / 116) - 16.0
    a, b = float(lab[1]), float(lab[2])

    def fits(scale: float) -> bool:
        cand = np.array([light, a * scale, b * scale])
        rgb = lab_to_linear(cand)
        if (rgb < 0).any() or (rgb > 1).any():
            return False
        if light < 15.0:
            return True
        probe = cand if light <= 90.0 else np.array([90.0, a * scale, b * scale])
        return within_pointer_gamut(colour.Lab_to_XYZ(probe))

    lo_s, hi_s = 0.0, 1.0
    if not fits(1.0):
        for _ in range(30):
            mid = (lo_s + hi_s) / 2
            lo_s, hi_s = (mid, hi_s) if fits(mid) else (lo_s, mid)
        scale = 0.95 * lo_s  # a margin inside the boundary (the table keeps 5 decimals)
    else:
        scale = 1.0
    rgb = lab_to_linear(np.array([light, a * scale, b * scale]))
    return np.clip(rgb, 0.0, 1.0)


def metal_tint(lab: Any, hull: list[tuple[float, float]]) -> Any | None:
    """The F0 a colour word gives a bare metal: its hue and chroma projected onto the hull of measured metals'
    a*b* (alloys mix their components' colours), lightness in :data:`METAL_L_RANGE`. None for dark colours."""
    import numpy as np

    if float(lab[0]) < METAL_TINT_MIN_L:
        return None
    p, _ = nearest_on_hull((float(lab[1]), float(lab[2])), hull)
    light = min(max(float(lab[0]), METAL_L_RANGE[0]), METAL_L_RANGE[1])
    return np.clip(lab_to_linear(np.array([light, p[0], p[1]])), 0.0, 1.0)


def colors(root: Path, mats: list[dict[str, Any]]) -> list[list[str]]:
    """Every colour name once: the consensus of the lists that name it (the per-channel median in CIELAB, so
    one list's outlier does not decide; of two lists, their mean: XKCD's cyan "pale blue" #d0fefe and MLMC's
    #86bee2 meet between), mapped to a plausible surface reflectance and to a metal tint."""
    import numpy as np

    colour = colour_science()
    found: dict[str, list[tuple[str, Any]]] = {}
    for fname, label, _lic in COLOR_LISTS:
        with open(root / "colors" / fname, newline="") as fh:
            for rec in csv.DictReader(fh, delimiter="\t"):
                name = " ".join(rec["name"].lower().replace("'", "").split())
                if name:
                    found.setdefault(name, []).append((label, linear_to_lab(hex_to_linear(rec["hex"]))))
    hull = metal_hull(
        (m["name"], str(m.get("source", "")), float(m["params"]["base_metalness"]), m["params"]["base_color"])
        for m in mats
    )
    rows = []
    for name, votes in found.items():
        labs = np.stack([lab for _, lab in votes])
        lab = np.median(labs, axis=0)  # (of two lists: their mean)
        refl = reflectance(colour, lab)
        tint = metal_tint(lab, hull)
        shown = np.clip(lab_to_linear(lab), 0.0, 1.0)
        labels = sorted({label for label, _ in votes}, key=[c[1] for c in COLOR_LISTS].index)
        source = labels[0] if len(votes) == 1 else f"consensus of {len(votes)} lists: " + ", ".join(labels)
        rows.append(
            [name, *(f"{x:.5f}" for x in refl), *(f"{x:.5f}" for x in shown)]
            + ([f"{x:.5f}" for x in tint] if tint is not None else ["", "", ""])
            + [source]
        )
    return rows


#: Concreteness screen for mined prompts (Lancaster norms, 0-5): the noun must be strongly perceptual and the
#: adjective must describe something seen or touched. The paper screens Brysbaert concreteness >= 4.5 of 5.
MIN_NOUN_PERCEPTUAL = 3.5
MIN_ADJ_SENSORY = 3.0


def mine_prompts(root: Path, nouns: set[str]) -> list[list[str]]:
    """Adjective + material-noun phrases from the public-domain novels, screened for concreteness.

    NLTK sentence split, POS tagging and a chunk grammar (``JJ+ NN``); only phrases whose noun is a
    knowledge-base material and whose words pass the Lancaster perceptual screen are kept.
    """
    import nltk
    from nltk.tag.perceptron import PerceptronTagger
    from nltk.tokenize import PunktTokenizer

    nltk.data.path.insert(0, str(root / "nltk_data"))
    splitter, tagger = PunktTokenizer("english"), PerceptronTagger()
    chunker = nltk.RegexpParser("NP: {<JJ>+<NN|NNS>}")
    norms: dict[str, tuple[float, float, float]] = {}
    with open(root / "norms/lancaster_sensorimotor_norms_subset.csv", newline="") as fh:
        for rec in csv.DictReader(fh):
            norms[rec["Word"].lower()] = (float(rec["Visual"]), float(rec["Haptic"]), float(rec["Max_perceptual"]))
    word_re = re.compile(r"[A-Za-z]+(?:-[A-Za-z]+)*|[^\sA-Za-z]")
    plural = {n + "s": n for n in nouns} | {n + "es": n for n in nouns}
    counts: dict[str, int] = {}
    sources: dict[str, str] = {}
    for book in sorted((root / "gutenberg").glob("*.txt")):
        text = book.read_text(encoding="utf-8", errors="replace")
        for sent in splitter.tokenize(" ".join(text.split())):
            low = sent.lower()
            if not any(n in low for n in (" " + w for w in nouns)) and not any(low.startswith(w) for w in nouns):
                continue
            toks = word_re.findall(sent)
            if not (set(t.lower() for t in toks) & (nouns | set(plural))):
                continue
            for sub in chunker.parse(tagger.tag(toks)).subtrees(lambda t: t.label() == "NP"):
                words = [w.lower() for w, _ in sub.leaves()]
                noun = plural.get(words[-1], words[-1])
                if noun not in nouns or norms.get(noun, (0, 0, 0))[2] < MIN_NOUN_PERCEPTUAL:
                    continue
                adjs = [a for a in words[:-1] if max(norms.get(a, (0, 0, 0))[:2]) >= MIN_ADJ_SENSORY]
                if not adjs:
                    continue
                phrase = " ".join(adjs[-2:] + [noun])
                counts[phrase] = counts.get(phrase, 0) + 1
                sources.setdefault(phrase, book.name)
    return [[p, str(c), sources[p]] for p, c in sorted(counts.items())]


def pointer_gamut(out: Path) -> None:
    """Pointer's gamut (colour-science's copy of Pointer 1980: 576 LCh points under illuminant C) as the facets
    of its convex hull in CIE XYZ - the volume ``physics`` triangulated per process before - so the run-time
    check (``usd_text2mat.materials.colour.in_pointer_gamut``) needs neither colour-science nor scipy."""
    from scipy.spatial import ConvexHull

    colour = colour_science()
    lab = colour.LCHab_to_Lab(colour.models.DATA_POINTER_GAMUT_VOLUME)
    hull = ConvexHull(colour.Lab_to_XYZ(lab, colour.models.CCS_ILLUMINANT_POINTER_GAMUT))
    with open(out, "w", newline="") as fh:
        fh.write("# Pointer (1980) gamut: facets n.xyz + offset <= 0 of its convex hull in XYZ (colour-science data)\n")
        w = csv.writer(fh, delimiter="\t", lineterminator="\n")
        w.writerow(["nx", "ny", "nz", "offset"])
        w.writerows([f"{v:.12g}" for v in eq] for eq in hull.equations)


def main(argv: list[str]) -> int:
    if len(argv) != 1:
        print(__doc__, file=sys.stderr)
        return 2
    root = Path(argv[0])
    OUT.mkdir(parents=True, exist_ok=True)
    mats = curated_lobes(physicallybased(root) + openpbr_examples(root) + materialx_presets(root) + curated())
    (OUT / "materials.json").write_text(json.dumps(mats, indent=1, sort_keys=True) + "\n")
    with open(OUT / "colors.tsv", "w", newline="") as fh:
        w = csv.writer(fh, delimiter="\t", lineterminator="\n")
        # r g b: the surface reflectance; display_*: the named colour itself; metal_*: the F0 it gives a metal
        head = ["name", "r", "g", "b", "display_r", "display_g", "display_b", "metal_r", "metal_g", "metal_b"]
        w.writerow([*head, "source"])
        w.writerows(colors(root, mats))
    shutil.copy(root / "ior/mitsuba3_ior_table.tsv", OUT / "ior.tsv")
    pointer_gamut(OUT / "pointer_gamut.tsv")
    # NLTK tagger (zipped, as nltk.data expects) + sentence splitter, used by the paragraph parser.
    nl = OUT / "nltk_data"
    if nl.exists():
        shutil.rmtree(nl)
    (nl / "taggers").mkdir(parents=True)
    shutil.copy(root / "nltk_data/taggers/averaged_perceptron_tagger_eng.zip", nl / "taggers")
    shutil.copytree(root / "nltk_data/tokenizers/punkt_tab", nl / "tokenizers/punkt_tab")
    # Lancaster perceptual norms: keep the columns the concreteness screen uses.
    with (
        open(root / "norms/lancaster_sensorimotor_norms_subset.csv", newline="") as fh,
        open(OUT / "perceptual_norms.tsv", "w", newline="") as out,
    ):
        w = csv.writer(out, delimiter="\t", lineterminator="\n")
        w.writerow(["word", "visual", "haptic", "max_perceptual"])
        for rec in csv.DictReader(fh):
            w.writerow([rec["Word"].lower(), rec["Visual"], rec["Haptic"], rec["Max_perceptual"]])
    lic = OUT / "licenses"
    lic.mkdir(exist_ok=True)
    for src, dst in [
        ("physicallybased/LICENSE_CC0.txt", "physicallybased_CC0.txt"),
        ("physicallybased/SOURCE.txt", "physicallybased_SOURCE.txt"),
        ("materialx_presets/LICENSE_Apache-2.0.txt", "materialx_Apache-2.0.txt"),
        ("materialx_presets/SOURCE.txt", "materialx_SOURCE.txt"),
        ("openpbr_examples/LICENSE.txt", "openpbr_Apache-2.0.txt"),
        ("openpbr_examples/SOURCE.txt", "openpbr_SOURCE.txt"),
        ("colors/SOURCE_AND_LICENSE.txt", "colors_SOURCE_AND_LICENSE.txt"),
        ("ior/SOURCE.txt", "ior_SOURCE.txt"),
        ("norms/SOURCE_AND_LICENSE.txt", "norms_SOURCE_AND_LICENSE.txt"),
        ("nltk_data/DATASET-LICENSES.md", "nltk_data_DATASET-LICENSES.md"),
    ]:
        shutil.copy(root / src, lic / dst)
    mined = mine_prompts(root, {n for r in mats for n in [r["name"], *r["aliases"]] if " " not in n})
    with open(OUT / "mined_prompts.tsv", "w", newline="") as fh:
        w = csv.writer(fh, delimiter="\t", lineterminator="\n")
        w.writerow(["prompt", "count", "source"])
        w.writerows(mined)
    shutil.copy(root / "gutenberg/README", lic / "gutenberg_README.txt")
    nouns = {r["name"] for r in mats}
    print(f"mined prompts: {len(mined)} adjective+noun phrases from {root / 'gutenberg'}")
    print(f"materials: {len(mats)} rows, {len(nouns)} distinct nouns; colours written to {OUT}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
