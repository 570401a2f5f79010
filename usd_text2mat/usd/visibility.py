"""How much of an object's *visible* surface each group of its parts covers (no GL: a point-splat ID buffer).

"The sedan is metallic blue" restyles the part a viewer sees most of, not the largest one (a car's grey underside
is large and hidden). Each part's triangles are sampled uniformly by area (a fixed seed: the same stage gives the
same answer everywhere), every sample carries its group's id, and orthographic views from around and above the
object keep, per pixel, the nearest sample - an ID buffer. A group's share is the pixels it wins over all views.
The bottom is not a view: what sits on the ground is seen from the sides and the top.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np
from pxr import Usd, UsdGeom

from .geometry import world_triangles

__all__ = ["PER_PIXEL", "SAMPLES", "visible_shares"]

#: Surface samples per object, and samples per pixel on a surface facing the view (the sparsest case): pixels are
#: sized so that a gap letting a hidden surface show through is rare (e^-10 per pixel).
SAMPLES = 80_000
PER_PIXEL = 10
#: View directions: eight around the object at 30 degrees elevation, and straight down.
_AZIMUTHS = 8
_ELEVATION = math.radians(30)


def _views(up: np.ndarray) -> list[np.ndarray]:
    """Unit view directions (towards the object): around it at 30 degrees elevation, and from above."""
    a = np.array([1.0, 0.0, 0.0]) if abs(up[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    e1 = a - up * (a @ up)
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(up, e1)
    out = [-up]
    for i in range(_AZIMUTHS):
        t = 2 * math.pi * i / _AZIMUTHS
        horizontal = math.cos(t) * e1 + math.sin(t) * e2
        out.append(-(math.cos(_ELEVATION) * horizontal + math.sin(_ELEVATION) * up))
    return out


def visible_shares(stage: Usd.Stage, groups: Mapping[str, Sequence[Usd.Prim]]) -> dict[str, float]:
    """Share (0..1, summing to 1 when anything is seen) of the visible surface each group of parts covers."""
    cache = UsdGeom.XformCache()
    keys = list(groups)
    tris_by = [np.concatenate([world_triangles(p, cache) for p in groups[k]] or [np.zeros((0, 3, 3))]) for k in keys]
    ids = np.concatenate([np.full(len(t), i) for i, t in enumerate(tris_by)]) if keys else np.zeros(0, np.int64)
    tris = np.concatenate(tris_by) if keys else np.zeros((0, 3, 3))
    area = 0.5 * np.linalg.norm(np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0]), axis=1)
    if not len(tris) or area.sum() <= 0:
        return {k: 0.0 for k in keys}
    rng = np.random.default_rng(0)
    pick = rng.choice(len(tris), SAMPLES, p=area / area.sum())
    r1, r2 = np.sqrt(rng.random(SAMPLES)), rng.random(SAMPLES)
    t = tris[pick]
    points = (1 - r1)[:, None] * t[:, 0] + (r1 * (1 - r2))[:, None] * t[:, 1] + (r1 * r2)[:, None] * t[:, 2]
    owner = ids[pick]
    up = np.array([0.0, 0.0, 1.0]) if UsdGeom.GetStageUpAxis(stage) == UsdGeom.Tokens.z else np.array([0.0, 1.0, 0])
    won = np.zeros(len(keys))
    size = math.sqrt(PER_PIXEL * float(area.sum()) / SAMPLES)  # pixel side: PER_PIXEL samples on a facing surface
    for d in _views(up):
        a = np.array([1.0, 0.0, 0.0]) if abs(d[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
        u = np.cross(d, a)
        u /= np.linalg.norm(u)
        v = np.cross(d, u)
        uv = np.stack([points @ u, points @ v], 1)
        cell = ((uv - uv.min(0)) / size).astype(np.int64)
        pixel = cell[:, 1] * (int(cell[:, 0].max()) + 1) + cell[:, 0]
        depth = points @ d  # d points away from the viewer: smaller is nearer
        depth = (depth - depth.min()) / max(float(np.ptp(depth)), 1e-12) * 0.999
        order = np.argsort(pixel + depth)  # by pixel, nearest first within one
        first = order[np.r_[True, pixel[order][1:] != pixel[order][:-1]]]
        won += np.bincount(owner[first], minlength=len(keys))
    total = won.sum()
    return {k: float(won[i] / total) if total else 0.0 for i, k in enumerate(keys)}
