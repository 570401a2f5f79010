"""Authored looks checked by the tools users trust: MaterialX's own validation of the OpenPBR network, and
NVIDIA's Omniverse asset validator (``usd-validation-nvidia``) with only the documented usd-core gaps."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from collections import Counter
from pathlib import Path
from typing import Any

import pytest

from usd_text2mat.app.cli import main

from ..conftest import ROOT

PROMPTS = [
    "polished brass", "frosted glass", "red velvet", "worn oak", "brushed steel", "glossy car paint",
    "waxy candle", "black rubber", "gold leaf", "wet asphalt", "porcelain", "copper patina",
    # every lobe: tinted media, scatter radius, dyed coat, emission, thin film, thin walls
    "maple syrup", "skin", "red anodized aluminum", "neon sign", "soap bubble", "oil slick", "green leaf",
]  # fmt: skip


@pytest.fixture(scope="module")
def looks(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    from pxr import UsdShade

    from usd_text2mat import predict
    from usd_text2mat.usd.author import author_looks
    from usd_text2mat.usd.layers import new_stage

    out: dict[str, Any] = {}
    for mdl in ("OmniSurface", "OmniPBR"):
        stage, _ = new_stage()
        out[f"stage:{mdl}"] = stage  # kept alive with its materials
        for prompt, mat in author_looks(stage, predict(PROMPTS), mdl=mdl).items():
            out[f"{mdl}:{prompt}"] = UsdShade.Material(mat.GetPrim())
    return out


def test_every_look_is_a_valid_materialx_openpbr_document(looks: dict[str, Any]) -> None:
    pytest.importorskip("MaterialX")
    from usd_text2mat.usd.mtlx import material_document, validate_document

    for key, mat in looks.items():
        if key.startswith("stage:"):
            continue
        doc = material_document(mat)
        assert validate_document(doc) == [], key
        shader = doc.getNodes("open_pbr_surface")[0] if doc.getNodes("open_pbr_surface") else doc.getNodes()[0]
        assert {i.getName() for i in shader.getInputs()} >= {"base_color", "base_metalness", "specular_roughness"}


def test_materialx_validation_catches_a_wrong_input() -> None:
    """The check can fail: a misspelt input and a wrong type are rejected by MaterialX."""
    mx = pytest.importorskip("MaterialX")
    from usd_text2mat.usd.mtlx import validate_document

    for name, value, typ in (("base_colour", mx.Color3(0.5, 0.5, 0.5), "color3"), ("specular_ior", 1, "integer")):
        doc = mx.createDocument()
        node = doc.addNode("open_pbr_surface", "SR_bad", "surfaceshader")
        node.setInputValue("base_color", mx.Color3(0.5, 0.4, 0.3), "color3")
        node.setInputValue(name, value, typ)
        doc.addMaterialNode("Bad", node)
        problems = validate_document(doc)
        assert problems and any(name in p for p in problems), problems


def test_material_mtlx_writes_documents_materialx_loads(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    mx = pytest.importorskip("MaterialX")
    out = tmp_path / "mtlx"
    code = main(["material", "polished brass", "frosted glass", "-o", str(tmp_path / "l.usda"), "--mtlx", str(out)])
    assert code == 0, capsys.readouterr().err
    files = sorted(p.name for p in out.iterdir())
    assert files == ["Frosted_Glass.mtlx", "Polished_Brass.mtlx"]
    from usd_text2mat.usd.mtlx import validate_document

    for f in out.iterdir():
        doc = mx.createDocument()
        mx.readFromXmlFile(doc, str(f))
        assert validate_document(doc) == [] and doc.getMaterialNodes()
    capsys.readouterr()
    again = main(["material", "polished brass", "-o", str(tmp_path / "l2.usda"), "--mtlx", str(out)])
    assert again == 6 and "already holds Polished_Brass.mtlx" in capsys.readouterr().err


#: What NVIDIA's validator reports on usd-core for any look, and why (docs/parameters.md, "Verification"):
#: usd-core has no Sdr entries for MDL or MaterialX ids, and OmniSurface.mdl / OmniPBR.mdl resolve only on
#: Omniverse's MDL search path.
USD_CORE_GAPS = (
    ("UsdShadeShaderSdrCompliance", r"not found in sdrRegistry"),
    ("MaterialPathChecker", r"The path Omni(Surface|PBR)\.mdl does not exist"),
    ("MissingReferenceChecker", r"unresolvable external dependency 'Omni(Surface|PBR)\.mdl'"),
)


def nvidia_issues(asset: Path, tmp: Path) -> Counter[tuple[str, str]]:
    out = tmp / f"{asset.stem}.validator.json"
    r = subprocess.run(
        [sys.executable, "-m", "omni.asset_validator", str(asset), "--json-output", str(out)],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=tmp,
    )
    assert out.is_file(), r.stderr[-2000:]
    issues: Counter[tuple[str, str]] = Counter()
    for rule in json.loads(out.read_text())["rules"]:
        for issue in rule.get("issues", []):
            issues[(rule["rule"]["name"], issue["message"])] += 1
    return issues


def gaps_only(issues: Counter[tuple[str, str]]) -> list[tuple[str, str]]:
    return [k for k in issues if not any(k[0] == rule and re.search(pat, k[1]) for rule, pat in USD_CORE_GAPS)]


@pytest.mark.slow
def test_nvidia_validator_finds_only_usd_core_gaps_in_a_looks_layer(tmp_path: Path) -> None:
    pytest.importorskip("omni.asset_validator")
    for mdl in ("OmniSurface", "OmniPBR"):
        layer = tmp_path / f"looks_{mdl}.usda"
        assert main(["material", *PROMPTS, "--mdl", mdl, "-o", str(layer)]) == 0
        issues = nvidia_issues(layer, tmp_path)
        assert issues, "the validator ran and reported the known gaps"  # it did run on our layer
        assert gaps_only(issues) == [], gaps_only(issues)


@pytest.mark.slow
def test_nvidia_validator_adds_only_usd_core_gaps_to_a_scene(tmp_path: Path) -> None:
    """apply on the kitchen sample: what the validator says of the output beyond what it says of the input."""
    pytest.importorskip("omni.asset_validator")
    kitchen = ROOT / "samples" / "kitchen"
    out = tmp_path / "kitchen.looks.usda"
    args = ["apply", str(kitchen / "kitchen.usda"), "--text-file", str(kitchen / "description.txt"), "-o", str(out)]
    assert main(args) == 0
    before = nvidia_issues(kitchen / "kitchen.usda", tmp_path)
    after = nvidia_issues(out, tmp_path)
    new = after - before
    assert new and gaps_only(new) == [], gaps_only(new)
