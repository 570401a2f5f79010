from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from usd_text2mat.author import bind_material, define_look
from usd_text2mat.cli import main
from usd_text2mat.layers import new_stage
from usd_text2mat.params import MaterialParams, MaterialPrediction
from usd_text2mat.preview import gl_available, render_stage

from .conftest import ROOT
from .helpers import cube_mesh

OK, WHY = gl_available()
pytestmark = [pytest.mark.gl, pytest.mark.skipif(not OK, reason=WHY or "no GL")]
REFERENCE = ROOT / "tests" / "data" / "kitchen_preview_ref.png"


def _pred(name: str, **kw: object) -> MaterialPrediction:
    return MaterialPrediction(name, name, MaterialParams(**kw), "test")  # type: ignore[arg-type]


def test_red_region_renders_red_and_covers_frame() -> None:
    stage, _ = new_stage()
    cube_mesh(stage, "/World/Box", size=2.0)
    bind_material(
        stage, "/World/Box", define_look(stage, _pred("red", base_color=(0.9, 0.02, 0.02), specular_roughness=0.8))
    )
    img = render_stage(stage, 160, 120).color.astype(float)
    bg = np.array([0.92, 0.92, 0.94]) * 255
    fg = np.abs(img - bg).sum(-1) > 30
    assert 0.05 < fg.mean() < 0.95  # the object covers part of the frame
    r, g, b = img[fg].mean(0)
    assert r > 2 * g and r > 2 * b


def test_metal_and_matte_balls_differ() -> None:
    from usd_text2mat.preview import render_swatches

    preds = [
        _pred("metal", base_metalness=1.0, specular_roughness=0.05, base_color=(0.9, 0.9, 0.9)),
        _pred("matte", base_metalness=0.0, specular_roughness=1.0, base_color=(0.9, 0.9, 0.9)),
    ]
    out = ROOT / ".pytest_cache" / "swatch_test.png"
    out.parent.mkdir(exist_ok=True)
    render_swatches(preds, out, cell=128, columns=2)
    sheet = np.asarray(Image.open(out).convert("L"), float)
    metal, matte = sheet[:128, :128], sheet[:128, 128:256]
    assert abs(metal.std() - matte.std()) > 3.0  # a sharp highlight vs a smooth diffuse falloff
    assert np.abs(metal - matte).mean() > 5.0


def test_before_after_differ_and_match_reference(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    kitchen = ROOT / "samples" / "kitchen"
    png = tmp_path / "k.png"
    code = main(
        [
            "apply",
            str(kitchen / "kitchen.usda"),
            "--text-file",
            str(kitchen / "description.txt"),
            "-o",
            str(tmp_path / "k.usda"),
            "--preview",
            str(png),
            "--before-after",
            "--size",
            "320x240",
        ]
    )
    assert code == 0, capsys.readouterr().err
    img = np.asarray(Image.open(png).convert("RGB"), float)
    before, after = img[:, :320], img[:, 328:]
    assert np.abs(before - after).mean() > 2.0
    if os.environ.get("TEXT2MAT_REGENERATE"):
        REFERENCE.parent.mkdir(exist_ok=True)
        Image.open(png).save(REFERENCE)
    ref = np.asarray(Image.open(REFERENCE).convert("RGB"), float)
    assert ref.shape == img.shape
    assert np.abs(ref - img).mean() < 6.0  # tolerance for rasteriser differences; TEXT2MAT_REGENERATE=1 rewrites


def test_preview_command_and_errors(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    kitchen = ROOT / "samples" / "kitchen" / "kitchen_instanced.usda"
    png = tmp_path / "p.png"
    assert main(["preview", str(kitchen), "-o", str(png), "--size", "200x150"]) == 0
    assert Image.open(png).size == (200, 150)
    assert main(["preview", str(kitchen), "-o", str(tmp_path / "p.jpg")]) == 6
    assert main(["preview", str(kitchen), "-o", str(png), "--size", "big"]) == 4
    capsys.readouterr()
