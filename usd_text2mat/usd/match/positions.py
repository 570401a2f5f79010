"""Ordinal and positional words ("the first chair", "the left door"): prims ordered by name or by their
centres along an axis."""

from __future__ import annotations

import re
from collections.abc import Sequence

from pxr import Usd, UsdGeom

from ...text.paragraph import ObjectMention
from .candidates import Cand

#: Ordinals and the index they pick in reading order (``None``: the middle one).
ORDINALS = {"first": 0, "second": 1, "third": 2, "fourth": 3, "fifth": 4, "last": -1, "middle": None}


#: Position words and (axis, which end): axis 0 is x, "up" the stage's up axis, "depth" the axis a default camera
#: looks along (+z toward it in a y-up stage, -y in a z-up one).
POSITIONS = {
    "left": ("x", min), "leftmost": ("x", min), "right": ("x", max), "rightmost": ("x", max),
    "top": ("up", max), "upper": ("up", max), "topmost": ("up", max), "bottom": ("up", min), "lower": ("up", min),
    "front": ("depth", max), "back": ("depth", min), "rear": ("depth", min),
}  # fmt: skip


Scored = tuple[float, float, Cand, str]


def by_position(m: ObjectMention, kept: list[Scored]) -> tuple[list[Scored], str]:
    """ "the first box", "the last bolt", "the left chair": among several prims the head matched, the one an
    ordinal picks in reading order (natural order of their paths) or a position word picks by the centres of their
    world bounds, and why; nothing, and why, when the position does not tell them apart. Only a word no
    candidate's name has (``FrontDoor`` is named so) and only among two or more."""
    if len(kept) < 2:
        return kept, ""
    words = [q for q in m.qualifiers if q in ORDINALS or q in POSITIONS]
    words = [q for q in words if not any(q in x[2].words for x in kept)]
    if not words:
        return kept, ""
    q = words[0]
    places = [w for w in words if w in POSITIONS]
    if len(places) > 1:  # "upper left", "bottom-right": furthest toward every one of them
        return _by_places(places, kept)
    if q in ORDINALS:
        order = sorted(kept, key=lambda x: _natural(x[2].path))
        i = ORDINALS[q]
        if i is not None and i >= len(order):
            return kept, ""
        pick = order[len(order) // 2 if i is None else i]
        return [pick], f"{q!r}: {len(order)} in reading order"
    axis, end = POSITIONS[q]
    centres = _centres([x[2].prim for x in kept], axis)
    if centres is None:
        return kept, ""
    best = end(centres)
    if sum(1 for c in centres if abs(c - best) < 1e-6) > 1:
        return [], f"ambiguous: {q!r} does not tell {len(kept)} prims apart (their centres are level)"
    return [kept[centres.index(best)]], f"{q!r}: by the centres of {len(kept)} bounds"


def _by_places(places: Sequence[str], kept: list[Scored]) -> tuple[list[Scored], str]:
    """The one candidate furthest toward several positions at once: each axis's centres scaled to 0..1 toward its
    named end, summed."""
    total = [0.0] * len(kept)
    for q in places:
        axis, end = POSITIONS[q]
        centres = _centres([x[2].prim for x in kept], axis)
        if centres is None:
            return kept, ""
        lo, hi = min(centres), max(centres)
        span = (hi - lo) or 1.0
        for i, c in enumerate(centres):
            total[i] += (c - lo) / span if end is max else (hi - c) / span
    best = max(total)
    if sum(1 for t in total if best - t < 1e-6) > 1:
        return [], f"ambiguous: {' '.join(places)!r} does not tell {len(kept)} prims apart"
    return [kept[total.index(best)]], f"{' '.join(places)!r}: by the centres of {len(kept)} bounds"


def _natural(path: str) -> list[object]:
    return [int(t) if t.isdigit() else t.lower() for t in re.split(r"(\d+)", path)]


def _centres(prims: Sequence[Usd.Prim], axis: str) -> list[float] | None:
    if not prims:
        return None
    stage = prims[0].GetStage()
    up = UsdGeom.GetStageUpAxis(stage)
    index = {"x": 0, "up": 2 if up == UsdGeom.Tokens.z else 1, "depth": 1 if up == UsdGeom.Tokens.z else 2}[axis]
    sign = -1.0 if axis == "depth" and up == UsdGeom.Tokens.z else 1.0
    cache = UsdGeom.BBoxCache(Usd.TimeCode.Default(), [UsdGeom.Tokens.default_, UsdGeom.Tokens.render])
    out = []
    for p in prims:
        target = p.GetParent() if p.IsA(UsdGeom.Subset) else p
        box = cache.ComputeWorldBound(target).ComputeAlignedRange()
        if box.IsEmpty():
            return None
        out.append(sign * float(box.GetMidpoint()[index]))
    return out
