"""Where the knowledge build writes, the parameter defaults every row starts from, and the value conversions
shared by its sources (sRGB and ACEScg to linear Rec.709, lobe fields, subsurface radii)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ...materials import knowledge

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
