"""Colour maths in NumPy: linear Rec.709 -> CIE XYZ -> CIELAB (D65), and Pointer's gamut of real surface colours.

The same conversions colour-science makes (its sRGB colourspace matrix, IEC 61966-2-1, and CIE 1976 L*a*b*),
without importing it (about 0.5 s) on the paths that lint a stage or score a prediction. Pointer's gamut is
packaged as the half-spaces of its convex hull in XYZ (``knowledge/data/pointer_gamut.tsv``, written by the
knowledge build from colour-science's copy of Pointer's 1980 data); ``tests/test_physics.py`` checks the answers
against ``colour.is_within_pointer_gamut``.
"""

from __future__ import annotations

import csv
from collections.abc import Sequence
from functools import cache
from typing import Any

import numpy as np

from . import knowledge

__all__ = ["SRGB_TO_XYZ", "in_pointer_gamut", "linear_to_lab", "luminance", "xyz_to_lab"]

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
