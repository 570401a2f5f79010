"""Prompt swatch sheets: one lit material ball per prediction, by our ball renderer (torch) or pyrender."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from ...core.errors import InputError
from ...core.files import atomic_write_bytes
from .gl import GL_LOCK, load_pyrender, look_at, offscreen_renderer
from .looks import params_look


def swatch_renderer(choice: str = "auto") -> str:
    """Which renderer draws swatches: ``ball`` (our differentiable renderer, needs torch) or ``gl`` (pyrender)."""
    import importlib.util

    if choice not in {"auto", "ball", "gl"}:
        raise InputError(f"swatch renderer {choice!r}; expected auto, ball or gl")
    if choice == "auto":
        return "ball" if importlib.util.find_spec("torch") is not None else "gl"
    if choice == "ball" and importlib.util.find_spec("torch") is None:
        raise InputError("swatch renderer 'ball' needs torch: pip install torch==2.13.0 (or use --renderer gl)")
    return choice


def _gl_tiles(predictions: list[Any], cell: int) -> list[np.ndarray]:
    import trimesh

    pr = load_pyrender()
    sphere = trimesh.creation.icosphere(subdivisions=4, radius=1.0)
    pos = np.asarray(sphere.vertices[sphere.faces].reshape(-1, 3), np.float32)
    nrm = np.asarray(sphere.vertex_normals[sphere.faces].reshape(-1, 3), np.float32)
    with GL_LOCK:
        r = offscreen_renderer(pr, cell, cell)
        tiles = []
        try:
            for p in predictions:
                q = params_look(p.params)
                alpha = q.alpha
                mat = pr.MetallicRoughnessMaterial(
                    baseColorFactor=[*q.color, alpha],
                    metallicFactor=q.metallic,
                    roughnessFactor=max(0.04, q.roughness),
                    alphaMode="BLEND" if alpha < 0.999 else "OPAQUE",
                    emissiveFactor=list(q.emissive),
                )
                scene = pr.Scene(bg_color=[0.35, 0.35, 0.37, 1.0], ambient_light=[0.2, 0.2, 0.2])
                scene.add(pr.Mesh([pr.Primitive(positions=pos, normals=nrm, mode=4, material=mat)]))
                scene.add(
                    pr.PerspectiveCamera(yfov=math.radians(30)),
                    pose=look_at(np.array([0, 0, 4.2]), np.zeros(3), np.array([0, 1.0, 0])),
                )
                for d, i in (((1, 1, 1), 3.0), ((-1, 0.3, 0.5), 1.0), ((0, 0.5, -1), 2.0)):
                    v = np.asarray(d, np.float64)
                    scene.add(
                        pr.DirectionalLight(color=np.ones(3), intensity=i),
                        pose=look_at(v * 3, np.zeros(3), np.array([0, 1.0, 0])),
                    )
                color, _ = r.render(scene)
                tiles.append(color[:, :, :3].copy())
        finally:
            r.delete()
    return tiles


def swatch_tiles(predictions: list[Any], cell: int, renderer: str = "auto") -> list[np.ndarray]:
    """One ``(cell, cell, 3)`` sRGB material ball per prediction (see :func:`render_swatches`)."""
    if swatch_renderer(renderer) == "ball":
        return _ball_tiles([p.params for p in predictions], cell)
    return _gl_tiles(predictions, cell)


def _ball_tiles(params: list[Any], cell: int) -> list[np.ndarray]:
    """Ball-renderer swatches with emission laid over the lit ball in its own hue (a bright neon reads red-orange
    instead of clipping to white through the renderer's tone curve, which the trained renders keep)."""
    import torch

    from ..ball import (  # torch (~2 s): ball swatches only
        LOBE_ORDER,
        lobes_tensor,
        params_tensor,
        render,
        sphere_geometry,
    )

    lobes = lobes_tensor(params)
    emission = [LOBE_ORDER.index(f"emission_{c}") for c in "rgb"]
    glow = lobes[:, emission].clone()
    lobes[:, emission] = 0.0
    with torch.no_grad():
        img = render(params_tensor(params), cell, lobes, studio=True)  # (B, 3, H, W), sRGB-encoded
    lin = img.reshape(len(params), 3, -1) ** 2.2
    idx = sphere_geometry(cell, cell)["idx"]
    peak = torch.clamp(glow.amax(-1, keepdim=True), min=1e-6)  # (B, 1)
    cover = (1.0 - torch.exp(-0.8 * peak))[:, :, None]  # (B, 1, 1)
    hue = (glow / peak)[:, :, None]  # (B, 3, 1)
    lin[:, :, idx] = lin[:, :, idx] * (1 - cover) + hue * cover
    out = torch.clamp(lin, 0.0, 1.0) ** (1 / 2.2)
    rgb = out.reshape(len(params), 3, cell, cell).permute(0, 2, 3, 1).numpy()
    return list((rgb * 255.0 + 0.5).astype(np.uint8))


def render_swatches(
    predictions: list[Any], png: Path, cell: int = 256, columns: int = 4, renderer: str = "auto"
) -> str:
    """A labelled grid of material balls, one per prediction, written to ``png``; returns the renderer used.

    ``renderer``: ``ball`` draws every learned value (coat, fuzz, anisotropy, subsurface, transmission) with
    :mod:`usd_text2mat.render.ball`; ``gl`` uses pyrender's metallic-roughness model; ``auto`` prefers ``ball``.
    """
    import io

    from PIL import Image, ImageDraw

    used = swatch_renderer(renderer)
    tiles = swatch_tiles(predictions, cell, used)
    rows = math.ceil(len(tiles) / columns)
    label_h = 34
    sheet = Image.new("RGB", (columns * cell, rows * (cell + label_h)), (30, 30, 32))
    draw = ImageDraw.Draw(sheet)
    for i, (tile, p) in enumerate(zip(tiles, predictions, strict=True)):
        x, y = (i % columns) * cell, (i // columns) * (cell + label_h)
        sheet.paste(Image.fromarray(tile), (x, y))
        text = p.prompt if len(p.prompt) <= 34 else p.prompt[:33] + "…"
        draw.text((x + 8, y + cell + 9), text, fill=(235, 235, 235))
    buf = io.BytesIO()
    sheet.save(buf, format="PNG")
    atomic_write_bytes(png, buf.getvalue())
    return used
