"""The prims a mention may bind: renderable geometry and the groups above it, each indexed with its names,
heads and the words of the materials bound below it."""

from __future__ import annotations

import bisect
from collections.abc import Sequence
from dataclasses import dataclass, replace

from pxr import Kind, Usd, UsdGeom, UsdShade

from ...text.encode import TextEncoder
from ...text.paragraph import ObjectMention
from ..naming import (
    NameSignal,
    Variants,
    bound_materials,
    canonical,
    is_drawn,
    name_words,
    prim_signals,
    sibling_variants,
)
from .scores import BIND_THRESHOLD, cosines, head_score, mention_terms


@dataclass(frozen=True, slots=True)
class Cand:
    """A prim under one of the names it answers to (a prim with several signals is several candidates)."""

    prim: Usd.Prim
    path: str
    words: tuple[str, ...]  # the words of every name the prim answers to, and their canonical spellings
    head: str
    context: frozenset[str]  # those words and every ancestor's
    component: bool
    signal: NameSignal | None = None  # None: a prim whose names have no head (it qualifies, never heads)
    below: frozenset[str] = frozenset()  # words of the materials bound below it ("the oak barrel": Barrel_1/mesh)

    @property
    def weight(self) -> float:
        return self.signal.weight if self.signal else 1.0

    @property
    def source(self) -> str:
        """Where its head came from, when not its own name: " (material 'tyreRubber_mat')"."""
        return f" ({self.signal.describe()})" if self.signal and self.signal.source != "name" else ""


def not_candidate(prim: Usd.Prim) -> bool:
    if prim.IsA(UsdShade.Material) or prim.IsA(UsdShade.Shader) or prim.IsA(UsdShade.NodeGraph):
        return True
    if prim.IsA(UsdGeom.Camera) or _is_light(prim):
        return True
    if prim.IsA(UsdGeom.Imageable):
        purpose = UsdGeom.Imageable(prim).GetPurposeAttr().Get()
        return purpose in (UsdGeom.Tokens.guide, UsdGeom.Tokens.proxy)
    return False


def candidate_prims(stage: Usd.Stage) -> list[Usd.Prim]:
    """Prims a mention may bind: gprims, their GeomSubsets, and the groups/models that hold gprims."""
    geometry: list[Usd.Prim] = []
    lights: list[Usd.Prim] = []
    it = iter(Usd.PrimRange(stage.GetPseudoRoot(), Usd.TraverseInstanceProxies(Usd.PrimAllPrimsPredicate)))
    for prim in it:
        if prim.IsPseudoRoot():
            continue
        if prim.IsActive() and _is_light(prim):
            lights.append(prim)
        if not prim.IsActive() or prim.IsAbstract() or not prim.IsDefined() or not_candidate(prim):
            # a class is not drawn (its inheritors are), nor an over that nothing defines
            it.PruneChildren()
            continue
        if prim.IsA(UsdGeom.Gprim) or prim.IsA(UsdGeom.Subset):
            geometry.append(prim)
    holders: dict[str, Usd.Prim] = {}
    count: dict[str, list[int]] = {}  # group -> [gprims, lights] below it
    for items, slot in ((geometry, 0), (lights, 1)):
        for g in items:
            if slot == 0 and g.IsA(UsdGeom.Subset):
                continue
            parent = g.GetParent()
            while parent and not parent.IsPseudoRoot():
                count.setdefault(str(parent.GetPath()), [0, 0])[slot] += 1
                if slot == 0:
                    holders[str(parent.GetPath())] = parent
                parent = parent.GetParent()
    # a group of lights with their emitter cards ("lights", "emitterTop") is lighting, not an object
    groups = [p for k, p in holders.items() if count[k][1] < count[k][0]]
    return sorted(geometry + groups, key=lambda p: str(p.GetPath()))


def _is_light(prim: Usd.Prim) -> bool:
    return prim.HasAPI("LightAPI") or prim.GetTypeName().endswith("Light")


def has_descendant(path: str, ordered: Sequence[str]) -> bool:
    """Whether the sorted ``ordered`` holds a path below ``path`` (binary search)."""
    prefix = path + "/"
    i = bisect.bisect_left(ordered, prefix)
    return i < len(ordered) and ordered[i].startswith(prefix)


def index_candidates(stage: Usd.Stage) -> list[Cand]:
    """Every candidate prim under every name it answers to (:func:`naming.prim_signals`)."""
    prims = candidate_prims(stage)
    drawn = [p for p in prims if is_drawn(p)]
    material = dict(zip((str(p.GetPath()) for p in drawn), bound_materials(drawn), strict=True))
    out: list[Cand] = []
    context: dict[str, frozenset[str]] = {}
    by_parent: dict[str, Variants] = {}
    for p in prims:
        path = str(p.GetPath())
        parent = path.rsplit("/", 1)[0]
        above = context.get(parent, frozenset())
        variants = None
        if "_" in p.GetName():
            if parent not in by_parent:
                by_parent[parent] = sibling_variants([c.GetName() for c in p.GetParent().GetChildren()])
            variants = by_parent[parent]
        mat = material.get(path)
        signals = prim_signals(p, variants, mat, above)
        own = name_words(p.GetName())
        found = [*own, *(w for s in signals for w in s.words)]
        if mat is not None:  # a material's words tell siblings apart ("the oak barrels") even when they name none
            found += name_words(mat.GetPrim().GetName())
        words = tuple(dict.fromkeys([*found, *(canonical(w) for w in found)]))
        ctx = above | frozenset(words)
        context[path] = ctx
        kind = Usd.ModelAPI(p).GetKind()
        comp = bool(kind) and Kind.Registry.IsA(kind, Kind.Tokens.component)
        if not signals and (own or is_drawn(p)):
            # a name that only describes a look qualifies and tells parts apart; a generic gprim ("submesh") can
            # still be placed ("the upper left one")
            out.append(Cand(p, path, words, "", ctx, comp))
        for sig in signals:
            out.append(Cand(p, path, words, sig.head, ctx, comp, sig))
    below = _material_words_below(material)
    return [replace(c, below=below.get(c.path, frozenset())) if not is_drawn(c.prim) else c for c in out]


def _material_words_below(material: dict[str, UsdShade.Material | None]) -> dict[str, frozenset[str]]:
    """Group path -> the words of the materials bound to the gprims below it."""
    out: dict[str, set[str]] = {}
    for path, mat in material.items():
        if mat is None:
            continue
        words = set(name_words(mat.GetPrim().GetName()))
        parent = path.rsplit("/", 1)[0]
        while parent:
            out.setdefault(parent, set()).update(words)
            parent = parent.rsplit("/", 1)[0]
    return {k: frozenset(v) for k, v in out.items()}


def geometryless_names(stage: Usd.Stage) -> list[tuple[str, str]]:
    """(path, head) of every name of every prim that holds no geometry (its reference did not resolve, or an empty
    group), in one walk of the stage."""
    holders: set[str] = set()
    prims: list[Usd.Prim] = []
    for p in Usd.PrimRange(stage.GetPseudoRoot(), Usd.TraverseInstanceProxies()):
        if p.IsPseudoRoot():
            continue
        if p.IsA(UsdGeom.Gprim):
            path = str(p.GetPath())
            while path and path != "/" and path not in holders:
                holders.add(path)
                path = path.rsplit("/", 1)[0]
        elif not p.IsA(UsdGeom.Subset) and not not_candidate(p):
            prims.append(p)
    return [(str(p.GetPath()), s.head) for p in prims if str(p.GetPath()) not in holders for s in prim_signals(p)]


def named_without_geometry(
    m: ObjectMention, empty: Sequence[tuple[str, str]], encoder: TextEncoder | None = None
) -> str | None:
    """The best-named prim for the mention's head among ``empty`` (:func:`geometryless_names`), by the same head
    scores as candidates, or None. Only read when a mention found no candidate."""
    head = mention_terms(m.head, m.qualifiers)[0]
    cos = cosines([head], sorted({h for _, h in empty}), encoder)
    scored = [(head_score(head, h, cos.get((head, h), 0.0))[0], path) for path, h in empty]
    best = max(scored, default=(0.0, ""))
    return best[1] if best[0] >= BIND_THRESHOLD else None


Tier = list[tuple[float, str, str]]


WhyNot = tuple[str, tuple[tuple[str, float], ...]]
