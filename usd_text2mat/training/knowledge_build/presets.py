"""The OpenPBR examples and MaterialX presets (OpenPBR, Standard Surface, glTF / UsdPreviewSurface) as rows."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from ...core.params import KIND_THRESHOLD
from .values import LOBE_COLORS, PB_DEPTH_M, PB_RADIUS_M, acescg_to_rec709, finish_params, floats, radius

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
