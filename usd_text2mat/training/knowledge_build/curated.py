"""The project's curated rows and lobes (``curated_materials.tsv``, ``curated_lobes.tsv``; blackbody emitters)."""

from __future__ import annotations

import csv
import warnings
from typing import Any

from ...materials.colour import (
    colour_science,
)
from .values import CURATED, CURATED_LOBES, LOBE_COLORS, finish_params, floats, hex_to_linear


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
