"""Colour maths: linear Rec.709 -> CIE XYZ -> CIELAB (D65), Pointer's gamut of real surface colours, and the hull
of measured metals' colours in a*b*. The one place the package does colour arithmetic.

The same conversions colour-science makes (its sRGB colourspace matrix, IEC 61966-2-1, and CIE 1976 L*a*b*),
without importing it (about 0.5 s) on the paths that lint a stage or score a prediction. Pointer's gamut is
packaged as the half-spaces of its convex hull in XYZ (``knowledge/data/pointer_gamut.tsv``, written by the
knowledge build from colour-science's copy of Pointer's 1980 data); ``tests/usd/test_plausibility.py`` checks the
answers against ``colour.is_within_pointer_gamut``. The few functions that need colour-science itself (the knowledge
build's inverse conversions and its exact gamut test) say so and import it on call.
"""

from __future__ import annotations

import csv
import math
import warnings
from collections.abc import Iterable, Sequence
from functools import cache
from typing import Any

import numpy as np

from . import knowledge

__all__ = [
    "SRGB_TO_XYZ",
    "colour_science",
    "convex_hull",
    "hull_distance",
    "in_pointer_gamut",
    "lab_to_linear",
    "linear_to_lab",
    "luminance",
    "metal_hull",
    "nearest_on_hull",
    "packaged_metal_hull",
    "pointer_applies",
    "within_pointer_gamut",
    "xyz_to_lab",
]

#: Linear Rec.709 / sRGB primaries -> CIE XYZ (D65), IEC 61966-2-1 (the matrix colour-science's sRGB space uses).
SRGB_TO_XYZ = np.array([[0.4124, 0.3576, 0.1805], [0.2126, 0.7152, 0.0722], [0.0193, 0.1192, 0.9505]])
#: CIE 1931 2-degree D65 chromaticity.
D65_XY = (0.3127, 0.3290)
_EPSILON = 216 / 24389
_KAPPA = 24389 / 27


def _white(xy: Sequence[float]) -> np.ndarray:
    x, y = xy
    return np.array([x / y, 1.0, (1 - x - y) / y])


def xyz_to_lab(xyz: Any, white_xy: Sequence[float] = D65_XY) -> np.ndarray:
    """CIE XYZ (``(..., 3)``, Y of white = 1) -> CIE 1976 L*a*b* relative to ``white_xy``."""
    t = np.asarray(xyz, float) / _white(white_xy)
    f = np.where(t > _EPSILON, np.cbrt(t), (_KAPPA * t + 16) / 116)
    return np.stack([116 * f[..., 1] - 16, 500 * (f[..., 0] - f[..., 1]), 200 * (f[..., 1] - f[..., 2])], -1)


def luminance(rgb: Sequence[float]) -> float:
    """Relative luminance Y of linear Rec.709 ``rgb`` (the middle row of :data:`SRGB_TO_XYZ`)."""
    return float(0.2126 * rgb[0] + 0.7152 * rgb[1] + 0.0722 * rgb[2])


def linear_to_lab(rgb: Any) -> np.ndarray:
    """Linear Rec.709 RGB (``(3,)`` or ``(n, 3)``) -> CIELAB (D65)."""
    return xyz_to_lab(np.asarray(rgb, float) @ SRGB_TO_XYZ.T)


@cache
def _pointer_facets() -> tuple[np.ndarray, np.ndarray]:
    """(normals ``(k, 3)``, offsets ``(k,)``): inside when ``normals @ xyz + offsets <= 0`` for every facet."""
    with knowledge.data_path("pointer_gamut.tsv").open(encoding="utf-8", newline="") as fh:
        rows = [r for r in csv.DictReader((ln for ln in fh if not ln.startswith("#")), delimiter="\t")]
    normals = np.array([[float(r["nx"]), float(r["ny"]), float(r["nz"])] for r in rows])
    return normals, np.array([float(r["offset"]) for r in rows])


#: Tolerance on the facet test (XYZ units; the hull's own rounding is 1e-12).
_ON_FACET = 1e-9


def in_pointer_gamut(rgb: Sequence[float]) -> bool:
    """Whether linear Rec.709 ``rgb`` is inside Pointer's gamut of real surface colours (Pointer 1980)."""
    normals, offsets = _pointer_facets()
    xyz = np.asarray(rgb, float) @ SRGB_TO_XYZ.T
    return bool(np.all(normals @ xyz + offsets <= _ON_FACET))


def pointer_applies(rgb: Sequence[float]) -> bool:
    """Pointer's 4089 samples cover lightness L* 15-90: outside that band the gamut says nothing."""
    return 15.0 <= float(linear_to_lab(rgb)[0]) <= 90.0


def colour_science() -> Any:
    """The colour-science module, or None when it is not installed (used by the knowledge build only)."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # colour-science's notes about optional packages
            import colour  # ~0.5 s: only the knowledge build and tests pay it
    except ImportError:
        return None
    return colour


def lab_to_linear(lab: Any) -> Any:
    """CIELAB (D65) -> linear Rec.709, unclipped (needs colour-science)."""
    colour = colour_science()
    white = colour.CCS_ILLUMINANTS["CIE 1931 2 Degree Standard Observer"]["D65"]
    xyz = colour.Lab_to_XYZ(np.asarray(lab, float), white)
    return colour.XYZ_to_RGB(xyz, colour.RGB_COLOURSPACES["sRGB"], apply_cctf_encoding=False)


def within_pointer_gamut(xyz: Any) -> bool:
    """Whether CIE XYZ ``xyz`` is inside Pointer's gamut, by colour-science's own data (needs colour-science; the
    knowledge build writes :func:`in_pointer_gamut`'s packaged facets from it)."""
    return bool(_pointer_volume().find_simplex(xyz) >= 0)


@cache
def _pointer_volume() -> Any:
    """Pointer's gamut as a triangulated volume, built once (what ``colour.is_within_pointer_gamut`` does per
    call, ~18 ms each, from the same public data)."""
    from scipy.spatial import Delaunay  # with colour-science: the knowledge build only

    colour = colour_science()
    lab = colour.LCHab_to_Lab(colour.models.DATA_POINTER_GAMUT_VOLUME)
    return Delaunay(colour.Lab_to_XYZ(lab, colour.models.CCS_ILLUMINANT_POINTER_GAMUT))


def metal_hull(rows: Iterable[tuple[str, str, float, Any]]) -> list[tuple[float, float]]:
    """Convex hull (counter-clockwise) of the a*b* of the measured metals among ``(name, source, metalness,
    base_color)`` rows: physicallybased.info rows, anodised ones excluded (their colour is a dyed oxide)."""
    pts = []
    for name, source, metalness, rgb in rows:
        if source.startswith("physicallybased.info") and "anodized" not in name and metalness >= 0.9:
            lab = linear_to_lab(rgb)
            pts.append((float(lab[1]), float(lab[2])))
    return convex_hull(pts)


@cache
def packaged_metal_hull() -> list[tuple[float, float]]:
    """:func:`metal_hull` of the packaged knowledge, built once (callers do not modify it)."""
    entries = knowledge.index_entries()
    return metal_hull((e.name, e.source, e.params.base_metalness, e.params.base_color) for e in entries)


def convex_hull(points: list[tuple[float, float]]) -> list[tuple[float, float]]:
    """Andrew's monotone chain: the hull's vertices, counter-clockwise."""
    pts = sorted(set(points))
    if len(pts) <= 2:
        return pts

    def cross(o: tuple[float, float], a: tuple[float, float], b: tuple[float, float]) -> float:
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower: list[tuple[float, float]] = []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    upper: list[tuple[float, float]] = []
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return lower[:-1] + upper[:-1]


def nearest_on_hull(p: tuple[float, float], hull: list[tuple[float, float]]) -> tuple[tuple[float, float], float]:
    """``p`` itself and 0 when it lies inside the polygon, else the nearest point of its boundary and the
    distance to it."""
    edges = list(zip(hull, hull[1:] + hull[:1], strict=True))
    left = [(b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]) for a, b in edges]
    if len(hull) >= 3 and all(x >= 0 for x in left):
        return p, 0.0
    best, best_d = p, math.inf
    for a, b in edges:
        dx, dy = b[0] - a[0], b[1] - a[1]
        span = dx * dx + dy * dy
        t = 0.0 if span == 0 else max(0.0, min(1.0, ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / span))
        q = (a[0] + t * dx, a[1] + t * dy)
        d = math.hypot(p[0] - q[0], p[1] - q[1])
        if d < best_d:
            best, best_d = q, d
    return best, best_d


def hull_distance(p: tuple[float, float], hull: list[tuple[float, float]]) -> float:
    """0 inside the polygon, else the distance to its nearest edge."""
    return nearest_on_hull(p, hull)[1]
