"""The colour tables: each name's dielectric reflectance and metal tint (colour-science), and Pointer's gamut."""

from __future__ import annotations

import csv
from pathlib import Path
from typing import Any

from ...materials.colour import (
    colour_science,
    lab_to_linear,
    linear_to_lab,
    metal_hull,
    nearest_on_hull,
    within_pointer_gamut,
)
from .values import hex_to_linear

COLOR_LISTS = [  # (file, source label, licence); earlier lists win on a name clash
    ("css4_colors.tsv", "CSS Color Module 4 named colours", "facts (W3C)"),
    ("xkcd_colors_cc0.tsv", "XKCD colour survey", "CC0-1.0"),
    ("nbsIscc_cc0.tsv", "NBS-ISCC colour names", "CC0-1.0"),
    ("werner_cc0.tsv", "Werner's Nomenclature of Colours", "CC0-1.0"),
    ("thesaurus_cc0.tsv", "Colour thesaurus", "CC0-1.0"),
    ("mlmc_english_cc0.tsv", "Many Lists Many Colours (English)", "CC0-1.0"),
]


#: Albedo luminance a colour name is mapped into (physicallybased.info: charcoal 0.02 ... toothpaste 0.94;
#: the linter's range is 0.015-0.95, so mapped colours keep a margin).
ALBEDO_RANGE = (0.03, 0.90)


#: F0 lightness (CIELAB L*) of measured metals (physicallybased.info: silicon 67 ... silver 99).
METAL_L_RANGE = (68.0, 97.0)


#: A colour word darker than this (L* of its reflectance) cannot tint a bare metal: it is an oxide, a paint or
#: a coating over it (limits.compose tints a coat over the metal, which stays a metal).
METAL_TINT_MIN_L = 50.0


def reflectance(colour: Any, lab: Any) -> Any:
    """A colour name's display colour (CIELAB) -> a plausible surface reflectance (linear Rec.709).

    Lightness: the display luminance is mapped linearly into :data:`ALBEDO_RANGE` (white paper and snow are
    ~0.85, charcoal 0.02; a display white of 1.0 is no surface). Chroma: reduced at constant hue and lightness
    until the colour lies in Pointer's gamut of real surface colours (for L* 15-90, the range Pointer's samples
    cover; above 90 the limit at 90 is used). Channels are then kept inside [0, 1].
    """
    import numpy as np

    lo, hi = ALBEDO_RANGE
    y = float(colour.Lab_to_XYZ(np.asarray(lab, float))[1])
    y2 = lo + (hi - lo) * min(max(y, 0.0), 1.0)
    light = 116.0 * (y2 ** (1.0 / 3.0) if y2 > 216 / 24389 else (24389 / 27 * y2 + 16) / 116) - 16.0
    a, b = float(lab[1]), float(lab[2])

    def fits(scale: float) -> bool:
        cand = np.array([light, a * scale, b * scale])
        rgb = lab_to_linear(cand)
        if (rgb < 0).any() or (rgb > 1).any():
            return False
        if light < 15.0:
            return True
        probe = cand if light <= 90.0 else np.array([90.0, a * scale, b * scale])
        return within_pointer_gamut(colour.Lab_to_XYZ(probe))

    lo_s, hi_s = 0.0, 1.0
    if not fits(1.0):
        for _ in range(30):
            mid = (lo_s + hi_s) / 2
            lo_s, hi_s = (mid, hi_s) if fits(mid) else (lo_s, mid)
        scale = 0.95 * lo_s  # a margin inside the boundary (the table keeps 5 decimals)
    else:
        scale = 1.0
    rgb = lab_to_linear(np.array([light, a * scale, b * scale]))
    return np.clip(rgb, 0.0, 1.0)


def metal_tint(lab: Any, hull: list[tuple[float, float]]) -> Any | None:
    """The F0 a colour word gives a bare metal: its hue and chroma projected onto the hull of measured metals'
    a*b* (alloys mix their components' colours), lightness in :data:`METAL_L_RANGE`. None for dark colours."""
    import numpy as np

    if float(lab[0]) < METAL_TINT_MIN_L:
        return None
    p, _ = nearest_on_hull((float(lab[1]), float(lab[2])), hull)
    light = min(max(float(lab[0]), METAL_L_RANGE[0]), METAL_L_RANGE[1])
    return np.clip(lab_to_linear(np.array([light, p[0], p[1]])), 0.0, 1.0)


def colors(root: Path, mats: list[dict[str, Any]]) -> list[list[str]]:
    """Every colour name once: the consensus of the lists that name it (the per-channel median in CIELAB, so
    one list's outlier does not decide; of two lists, their mean: XKCD's cyan "pale blue" #d0fefe and MLMC's
    #86bee2 meet between), mapped to a plausible surface reflectance and to a metal tint."""
    import numpy as np

    colour = colour_science()
    found: dict[str, list[tuple[str, Any]]] = {}
    for fname, label, _lic in COLOR_LISTS:
        with open(root / "colors" / fname, newline="") as fh:
            for rec in csv.DictReader(fh, delimiter="\t"):
                name = " ".join(rec["name"].lower().replace("'", "").split())
                if name:
                    found.setdefault(name, []).append((label, linear_to_lab(hex_to_linear(rec["hex"]))))
    hull = metal_hull(
        (m["name"], str(m.get("source", "")), float(m["params"]["base_metalness"]), m["params"]["base_color"])
        for m in mats
    )
    rows = []
    for name, votes in found.items():
        labs = np.stack([lab for _, lab in votes])
        lab = np.median(labs, axis=0)  # (of two lists: their mean)
        refl = reflectance(colour, lab)
        tint = metal_tint(lab, hull)
        shown = np.clip(lab_to_linear(lab), 0.0, 1.0)
        labels = sorted({label for label, _ in votes}, key=[c[1] for c in COLOR_LISTS].index)
        source = labels[0] if len(votes) == 1 else f"consensus of {len(votes)} lists: " + ", ".join(labels)
        rows.append(
            [name, *(f"{x:.5f}" for x in refl), *(f"{x:.5f}" for x in shown)]
            + ([f"{x:.5f}" for x in tint] if tint is not None else ["", "", ""])
            + [source]
        )
    return rows


def pointer_gamut(out: Path) -> None:
    """Pointer's gamut (colour-science's copy of Pointer 1980: 576 LCh points under illuminant C) as the facets
    of its convex hull in CIE XYZ - the volume ``physics`` triangulated per process before - so the run-time
    check (``usd_text2mat.materials.colour.in_pointer_gamut``) needs neither colour-science nor scipy."""
    from scipy.spatial import ConvexHull

    colour = colour_science()
    lab = colour.LCHab_to_Lab(colour.models.DATA_POINTER_GAMUT_VOLUME)
    hull = ConvexHull(colour.Lab_to_XYZ(lab, colour.models.CCS_ILLUMINANT_POINTER_GAMUT))
    with open(out, "w", newline="") as fh:
        fh.write("# Pointer (1980) gamut: facets n.xyz + offset <= 0 of its convex hull in XYZ (colour-science data)\n")
        w = csv.writer(fh, delimiter="\t", lineterminator="\n")
        w.writerow(["nx", "ny", "nz", "offset"])
        w.writerows([f"{v:.12g}" for v in eq] for eq in hull.equations)
