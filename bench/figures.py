"""Regenerate the documentation figures: latent interpolation strip, swatch sheet, the kitchen sample's
before/after preview and a screenshot of its HTML review report (headless Chromium).

.venv/bin/python bench/figures.py    # writes docs/img/{latent_interpolation,swatches,kitchen_before_after,report}.png
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from usd_text2mat.core.params import LEARNED_FIELDS, MaterialParams  # noqa: E402
from usd_text2mat.render.ball import render_params  # noqa: E402
from usd_text2mat.text.encode import default_encoder  # noqa: E402

PAIRS = [
    ("polished chrome", "matte black rubber"),
    ("glossy red lacquer", "red velvet"),
    ("frosted glass", "brushed copper"),
]
STEPS = 8


def interpolation(out: Path) -> None:
    """Shipped default model: its input is interpolated between two prompts; the looked-up values
    (colour, transmission, IOR) are interpolated linearly between the two predictions."""
    from usd_text2mat.predictors.learned import LearnedPredictor

    pred = LearnedPredictor("default", default_encoder())
    cell, label = 96, 18
    sheet = Image.new("RGB", (STEPS * cell, len(PAIRS) * (cell + label)), (30, 30, 32))
    draw = ImageDraw.Draw(sheet)
    for r, (a, b) in enumerate(PAIRS):
        xa, xb = pred.model_inputs([a, b])
        ends = pred.predict([a, b])
        ts = np.linspace(0, 1, STEPS)
        latent = pred.model.latent(np.stack([(1 - t) * xa + t * xb for t in ts]).astype(np.float32))
        params = []
        for t, row in zip(ts, latent, strict=True):
            pa, pb = ends[0].params, ends[1].params
            color = tuple((1 - t) * ca + t * cb for ca, cb in zip(pa.base_color, pb.base_color, strict=True))
            params.append(
                MaterialParams.clamped(
                    **dict(zip(LEARNED_FIELDS, row, strict=True)),
                    base_color=color,
                    transmission_weight=(1 - t) * pa.transmission_weight + t * pb.transmission_weight,
                    specular_ior=(1 - t) * pa.specular_ior + t * pb.specular_ior,
                )
            )
        for c, img in enumerate(render_params(params, cell)):
            sheet.paste(Image.fromarray(img), (c * cell, r * (cell + label)))
        draw.text((4, r * (cell + label) + cell + 3), f"{a}  ->  {b}", fill=(230, 230, 230))
    sheet.save(out)


def swatches(out: Path) -> None:
    from usd_text2mat.predictors.registry import predict
    from usd_text2mat.render.stage_preview import render_swatches

    prompts = ["polished brass", "dull plastic", "frosted glass", "worn oak", "lustrous copper", "red velvet",
               "brushed steel", "glossy white porcelain", "waxy candle", "green lacquered wood", "rusty iron",
               "sun-bleached driftwood",
               # under the studio light (issue 24): metals against dielectrics at a glance
               "chrome", "polished gold", "white plastic", "clear glass", "black rubber", "polished marble",
               # the OpenPBR lobes (issue 14): tinted media, scatter, coat, emission, thin film, patina
               "green bottle glass", "maple syrup", "skin", "red car paint", "neon sign", "glowing embers",
               "soap bubble", "oil slick", "iridescent plastic", "red anodized aluminum", "verdigris",
               "red wine"]  # fmt: skip
    render_swatches(predict(prompts), out, cell=192, columns=6, renderer="ball")


def kitchen(before_after: Path, report_png: Path) -> None:
    """``make demo``'s apply (before/after preview and HTML report), and a browser screenshot of the report."""
    import shutil
    import subprocess
    import tempfile

    from usd_text2mat.app.apply_file import ApplyOptions, apply_file

    sample = ROOT / "samples" / "kitchen"
    with tempfile.TemporaryDirectory() as tmp:
        t = Path(tmp)
        apply_file(
            ApplyOptions(
                stage=str(sample / "kitchen.usda"),
                output=str(t / "kitchen.looks.usda"),
                text=(sample / "description.txt").read_text(),
                preview=str(before_after),
                before_after=True,
                html=str(t / "report.html"),
            )
        )
        exe = shutil.which("chromium") or shutil.which("chromium-browser")
        if exe is None:
            print("no chromium: report screenshot not regenerated")
            return
        subprocess.run(
            [exe, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars", f"--screenshot={report_png}",
             "--window-size=1280,1500", (t / "report.html").as_uri()],
            check=True, capture_output=True,
        )  # fmt: skip


if __name__ == "__main__":
    import os

    os.environ.setdefault("PYOPENGL_PLATFORM", "egl")  # (a script: its process is its own)
    img = ROOT / "docs" / "img"
    interpolation(img / "latent_interpolation.png")
    swatches(img / "swatches.png")
    kitchen(img / "kitchen_before_after.png", img / "report.png")
    names = ("latent_interpolation.png", "swatches.png", "kitchen_before_after.png", "report.png")
    print("wrote " + ", ".join(str(img / n) for n in names))
