"""Stage -> image and stage -> PNG: the public ``render_stage`` and ``render_to_png``."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ...core.errors import InputError
from ...core.files import atomic_write_bytes
from .gl import GL_LOCK, add_batch, add_lights, load_pyrender, offscreen_renderer, place_camera
from .scene import collect


@dataclass
class PreviewResult:
    color: np.ndarray  # (H, W, 3) uint8, sRGB
    triangles: int
    meshes: int
    #: the camera rendered from (a prim path), or None when the view was framed automatically
    camera: str | None = None


def render_stage(
    stage: Any, width: int = 1024, height: int = 768, purpose: str = "", camera: str | None = None
) -> PreviewResult:
    """Render a composed ``Usd.Stage``; returns the sRGB image and what was drawn.

    ``camera``: a camera prim path, ``"frame"`` to frame the whole stage from outside, or ``None`` for the
    stage's own camera (:func:`stage_camera`) when it has one, else framing.
    """
    from pxr import UsdGeom

    pr = load_pyrender()
    batches = collect(stage, purpose)
    if not batches:
        raise InputError("the stage has no renderable geometry (no visible Mesh or gprim)")
    zup = UsdGeom.GetStageUpAxis(stage) == UsdGeom.Tokens.z
    fix = np.array([[1, 0, 0], [0, 0, 1], [0, -1, 0]], np.float64) if zup else np.eye(3)  # Z-up -> Y-up
    # pyrender has no environment lighting; its ambient term adds base_color x ambient, which for a uniform grey
    # sky is what a metal reflects (F0 x L) and what a diffuse surface scatters (albedo x L): the baked
    # environment term. The directional rig below adds the highlights that show roughness.
    scene = pr.Scene(bg_color=[0.92, 0.92, 0.94, 1.0], ambient_light=[0.42, 0.42, 0.44])
    lo, hi = np.full(3, np.inf), np.full(3, -np.inf)
    tri_count = 0
    for b in batches:
        b_lo, b_hi, tris = add_batch(pr, scene, b, fix)
        lo, hi = np.minimum(lo, b_lo), np.maximum(hi, b_hi)
        tri_count += tris
    center, radius = (lo + hi) / 2, float(np.linalg.norm(hi - lo) / 2) or 1.0
    cam_pose, yfov, camera = place_camera(stage, camera, fix, center, radius)
    scene.add(
        pr.PerspectiveCamera(yfov=yfov, aspectRatio=width / height, znear=radius * 0.01, zfar=radius * 20),
        pose=cam_pose,
    )
    add_lights(pr, scene, center, radius)
    with GL_LOCK:
        r = offscreen_renderer(pr, width, height)
        try:
            color, _ = r.render(scene)
        finally:
            r.delete()
    return PreviewResult(np.ascontiguousarray(color[:, :, :3]), tri_count, len(batches), camera)


def render_to_png(
    stage_path: Path,
    png: Path,
    width: int = 1024,
    height: int = 768,
    before: Path | None = None,
    purpose: str = "",
    camera: str | None = None,
) -> PreviewResult:
    """Open, render and write ``png`` atomically; with ``before``, render it too and put both side by side."""
    from PIL import Image

    from ...usd.layers import open_stage  # pxr: not for swatch sheets

    res = render_stage(open_stage(stage_path).stage, width, height, purpose, camera)
    img = res.color
    if before is not None:
        left = render_stage(open_stage(before).stage, width, height, purpose, res.camera or "frame").color
        img = np.concatenate([left, np.full((height, 8, 3), 255, np.uint8), img], axis=1)
    import io

    buf = io.BytesIO()
    Image.fromarray(img).save(buf, format="PNG")
    atomic_write_bytes(png, buf.getvalue())
    return res
