"""Match parsed mentions to prims: name words + embedding similarity + hierarchy. No scene-specific tables.

A prim answers to every name the stage gives it - its own, a ``displayName``, ``assetInfo``, the object of an
``object_part`` name, or (when its own name is generic) its bound material's - each a
:class:`~usd_text2mat.usd.naming.NameSignal` with a weight (:mod:`usd_text2mat.usd.naming`). A
mention's head noun scores against a prim's head:

* the same word -> 1.0; the last part of a compound (``kettle`` in ``teakettle``) -> 0.95;
* a misspelling -> 0.9: one edit away, when the prim's word is no English word (``refridgerator``, not
  ``plane`` for ``plate``) - "English word" means a word of the Lancaster norms' 39,707;
* otherwise the MiniLM cosine of the two words (``fridge`` ~ ``refrigerator``, ``sofa`` ~ ``couch``).

A prim binds at :data:`BIND_THRESHOLD` or above; between :data:`NEAR_THRESHOLD` and it, the prim is a
near miss, reported and not bound. Both were chosen on ``tests/data/name_pairs.tsv`` (92 labelled pairs
in usd-wg, Kitchen-Set and DCC naming): the highest non-match there scores 0.62 (lamp ~ Light), the lowest
match 0.71 (mug ~ Cup); 0.66 sits between. tap ~ Faucet (0.46) is the one match missed.
Qualifiers of the mention ("upstairs lamps", "red team's helmets", "kitchen table") found in the prim's
name or an ancestor's name add :data:`QUALIFIER_BONUS` each, and only the best tier binds, so "the
upstairs lamps" binds the lamps under ``Upstairs_grp``.
Collective nouns ("the chess pieces", "the props") bind the components under the group they name.

Candidates are renderable geometry only: gprims, GeomSubsets, and the groups and models above them;
lights, cameras, materials and guide/proxy purposes never are. When a component and a prim inside it
both match, the component wins (the whole object); otherwise the most specific match wins.
"""

from __future__ import annotations

import bisect
import difflib
import re
from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import numpy as np
from pxr import Kind, Usd, UsdGeom, UsdShade

from ..materials import knowledge
from ..materials.colour import luminance
from ..text.encode import TextEncoder
from ..text.paragraph import ObjectMention, ParsedSentence
from .naming import (
    NameSignal,
    Variants,
    bound_materials,
    canonical,
    english_word,
    is_drawn,
    name_words,
    prim_signals,
    sibling_variants,
)

__all__ = [
    "BIND_THRESHOLD",
    "NEAR_THRESHOLD",
    "Match",
    "MatchReport",
    "Unmatched",
    "candidate_prims",
    "head_score",
    "match_mentions",
    "geometryless_names",
    "named_without_geometry",
]

BIND_THRESHOLD = 0.66
NEAR_THRESHOLD = 0.50
QUALIFIER_BONUS = 0.05
#: Nouns that name a set of objects rather than one: they bind the components under the group they name.
COLLECTIVE = {"piece", "part", "prop", "furniture", "item", "object", "element", "component", "asset", "model"}
#: Position words a mention writes and the ones prim names use for the same side ("tail lights" are the back lights).
POSITION_SYNONYMS = {
    "head": ("front",),
    "front": ("head",),
    "tail": ("back", "rear"),
    "rear": ("back", "tail"),
    "back": ("rear", "tail"),
    "brake": ("back", "rear", "tail"),
    "upper": ("top",),
    "top": ("upper",),
    "lower": ("bottom",),
    "bottom": ("lower",),
}
#: Compound part words that are a position and a lamp ("headlights" ~ frontLight, "taillights" ~ backLight).
_LAMP_COMPOUND = re.compile(r"^(head|tail|rear|back|brake|front)(light|lamp)$")


def mention_terms(head: str, qualifiers: Sequence[str]) -> tuple[str, frozenset[str]]:
    """The head a mention matches prim heads with, and its qualifiers with position synonyms: "headlights" ->
    ("light", {"head", "front"}), "tail lights" -> ("light", {"tail", "back", "rear"})."""
    quals = set(qualifiers)
    m = _LAMP_COMPOUND.match(head)
    if m:
        head = "light"
        quals.add(m.group(1))
    for q in list(quals):
        quals.update(POSITION_SYNONYMS.get(q, ()))
        quals.add(canonical(q))
    return head, frozenset(quals)


def _one_edit(a: str, b: str) -> bool:
    """``a`` and ``b`` differ by one insertion, deletion, substitution or swap of neighbours."""
    if a == b or abs(len(a) - len(b)) > 1:
        return False
    if len(a) == len(b):
        diff = [i for i in range(len(a)) if a[i] != b[i]]
        return len(diff) == 1 or (len(diff) == 2 and diff[1] == diff[0] + 1 and a[diff[0]] == b[diff[1]])
    short, long_ = sorted((a, b), key=len)
    return any(long_[:i] + long_[i + 1 :] == short for i in range(len(long_)))


def head_score(mention_head: str, prim_head: str, cosine: float) -> tuple[float, str]:
    """How well ``prim_head`` names ``mention_head`` (0..1), and the rule that gave it."""
    if mention_head == prim_head:
        return 1.0, "same word"
    if canonical(mention_head) == canonical(prim_head):
        return 1.0, "spelling variant"
    rest = prim_head[: -len(mention_head)]
    if prim_head.endswith(mention_head) and len(rest) >= 2 and english_word(rest):
        return 0.95, "compound"
    if min(len(mention_head), len(prim_head)) >= 5 and not english_word(prim_head):
        if _one_edit(mention_head, prim_head) or difflib.SequenceMatcher(None, mention_head, prim_head).ratio() >= 0.9:
            return 0.9, "spelling"
    return max(0.0, cosine), "meaning"


@dataclass(frozen=True, slots=True)
class Match:
    mention: ObjectMention
    prim: str
    score: float
    why: str


@dataclass(frozen=True, slots=True)
class Unmatched:
    """A mention that binds nothing, or a sentence with no mention, and why (``nearest``: near misses)."""

    reason: str
    mention: ObjectMention | None = None
    sentence: ParsedSentence | None = None
    nearest: tuple[tuple[str, float], ...] = ()


@dataclass
class MatchReport:
    matches: list[Match] = field(default_factory=list)
    unmatched: list[Unmatched] = field(default_factory=list)
    conflicts: list[str] = field(default_factory=list)
    repeated: int = 0  # mentions identical (object and prompt) to an earlier one: same decision, skipped


@dataclass(frozen=True, slots=True)
class _Cand:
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


def _skip(prim: Usd.Prim) -> bool:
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
        if not prim.IsActive() or prim.IsAbstract() or not prim.IsDefined() or _skip(prim):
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


def _index(stage: Usd.Stage) -> list[_Cand]:
    """Every candidate prim under every name it answers to (:func:`naming.prim_signals`)."""
    prims = candidate_prims(stage)
    drawn = [p for p in prims if is_drawn(p)]
    material = dict(zip((str(p.GetPath()) for p in drawn), bound_materials(drawn), strict=True))
    out: list[_Cand] = []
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
            out.append(_Cand(p, path, words, "", ctx, comp))
        for sig in signals:
            out.append(_Cand(p, path, words, sig.head, ctx, comp, sig))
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


def match_mentions(
    stage: Usd.Stage,
    mentions: Sequence[ObjectMention],
    encoder: TextEncoder | None = None,
    threshold: float = BIND_THRESHOLD,
) -> MatchReport:
    """Decide which prims each mention binds. Every decision, and every mention left unbound, is reported."""
    cands = _index(stage)
    by_head: dict[str, list[_Cand]] = {}
    for c in cands:
        if c.head:  # a name that only describes a look names no part
            by_head.setdefault(c.head, []).append(c)
    mention_heads = sorted({mention_terms(m.head, m.qualifiers)[0] for m in mentions})
    cos = _cosines(mention_heads, sorted(by_head), encoder)
    report = MatchReport()
    claimed: dict[str, Match] = {}
    seen: set[tuple[str, str, str, int]] = set()
    tiers: list[tuple[ObjectMention, list[str]]] = []
    for m in mentions:
        same = (m.object, m.head, m.prompt, m.sentence if m.exclude else -1)
        if same in seen:  # scores equal the first one's, which keeps every tie
            report.repeated += 1
            continue
        seen.add(same)
        exact = _exact_name(m, cands)
        why_not: WhyNot
        if exact:
            tier, why_not = exact, ("", ())
        elif m.head in COLLECTIVE:
            tier, why_not = _by_look_colour(m, [], cands), ("", ())
            if not tier:
                tier, why_not = _collective(m, cands)
        elif m.head in GENERIC_HEADS and any(q in POSITIONS for q in m.qualifiers):
            tier, why_not = _generic_by_position(m, cands)
        else:
            part = PART_OF.get(mention_terms(m.head, m.qualifiers)[0])
            # a part word never binds its whole ("the rims" are not the wheels)
            heads = {h: g for h, g in by_head.items() if h != part[0]} if part else by_head
            tier, why_not = _best_tier(m, heads, cos, threshold)
            tier = _narrow_to_material(m, tier, cands)
            if not why_not[0].startswith("ambiguous"):
                tier = _by_look_colour(m, tier, cands) or tier
            if not tier and not part and not why_not[0].startswith("ambiguous"):
                tier = _qualifier_as_head(m, heads, cos, encoder, threshold)
            if not tier and part:
                tier, part_why = _part_of_whole(m, by_head, cands)
                why_not = (part_why, why_not[1]) if part_why else why_not
        if not tier:
            report.unmatched.append(Unmatched(why_not[0], mention=m, nearest=why_not[1]))
            continue
        if m.exclude:
            _exclude(m, tier, claimed, report)
            continue
        tiers.append((m, [path for _, path, _ in tier]))
        for score, path, why in tier:
            if path in claimed and claimed[path].score >= score:
                report.conflicts.append(f"{path}: kept {claimed[path].mention.object!r} over {m.object!r}")
                continue
            if path in claimed:
                report.conflicts.append(f"{path}: {m.object!r} replaced {claimed[path].mention.object!r}")
            claimed[path] = Match(m, path, round(score, 4), why)
    report.matches = sorted(claimed.values(), key=lambda x: (x.mention.span, x.prim))
    bound = {id(x.mention) for x in report.matches}
    for m, lost in tiers:
        if id(m) not in bound:
            taken = ", ".join(
                f"{p.rsplit('/', 1)[-1]} (by {claimed[p].mention.object!r})"
                for p in [q for q in lost if q in claimed][:3]
            )
            why = f"went to another mention: {taken}" if taken else "was excluded by an 'except ...' of its sentence"
            report.unmatched.append(Unmatched(f"every prim it matched {why}", mention=m))
    return report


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
        elif not p.IsA(UsdGeom.Subset) and not _skip(p):
            prims.append(p)
    return [(str(p.GetPath()), s.head) for p in prims if str(p.GetPath()) not in holders for s in prim_signals(p)]


def named_without_geometry(
    m: ObjectMention, empty: Sequence[tuple[str, str]], encoder: TextEncoder | None = None
) -> str | None:
    """The best-named prim for the mention's head among ``empty`` (:func:`geometryless_names`), by the same head
    scores as candidates, or None. Only read when a mention found no candidate."""
    head = mention_terms(m.head, m.qualifiers)[0]
    cos = _cosines([head], sorted({h for _, h in empty}), encoder)
    scored = [(head_score(head, h, cos.get((head, h), 0.0))[0], path) for path, h in empty]
    best = max(scored, default=(0.0, ""))
    return best[1] if best[0] >= BIND_THRESHOLD else None


#: Heads that name no kind of object, only a place in the scene: "the upper left one", "the top-left strip".
GENERIC_HEADS = frozenset("one strip panel piece shape object square quad block slab card tile item".split())


def _compact(text: str) -> str:
    return re.sub(r"[^a-z0-9]", "", text.lower())


def _exact_name(m: ObjectMention, cands: Sequence[_Cand]) -> Tier:
    """A mention written as a prim's own name ("Tex000:", "Const066 is ...", "Pyramid_EdgeCreases:"): that prim,
    before any reading of words (which drops numbers and reads siblings' shared kind). Only for names with a digit
    or of more than one word: "the table" still reads every table."""
    want = _compact(m.object)
    if not any(ch.isdigit() for ch in want) and len(m.object.split()) < 2:
        return []
    found = {c.path: c for c in cands if _compact(c.prim.GetName()) == want}
    paths = sorted(found)
    kept = [p for p in paths if not any(p.startswith(o + "/") for o in paths)]
    if not m.plural and len({p.rsplit("/", 1)[0] for p in kept}) > 1:
        return []  # one name in several groups: the words' reading says which, or that it is ambiguous
    return [(1.0 + 2 * QUALIFIER_BONUS, p, f"exact name {found[p].prim.GetName()!r}") for p in kept]


def _generic_by_position(m: ObjectMention, cands: Sequence[_Cand]) -> tuple[Tier, WhyNot]:
    """ "the upper left one", "the top-left strip": a head that names no kind, with position words - the drawn
    prim (a gprim, or the subsets of one) whose bounds' centre lies furthest toward every position named."""
    drawn = [c for c in {c.path: c for c in cands if c.prim.IsA(UsdGeom.Gprim)}.values()]
    places = [q for q in m.qualifiers if q in POSITIONS]
    named = [
        c
        for c in drawn
        if all(q in c.context or any(s in c.context for s in POSITION_SYNONYMS.get(q, ())) for q in places)
    ]
    if len(named) == 1:  # TopLeftObj/TopLeftMesh/submesh for "the upper left one": its names place it
        (c,) = named
        return [(1.0 + QUALIFIER_BONUS, c.path, f"head {m.head!r} names no kind; {places} in its names")], ("", ())
    scored: list[Scored] = [(1.0, 1.0, c, f"head {m.head!r} names no kind") for c in drawn]
    picked, why = _by_position(m, scored)
    if len(picked) != 1:
        return [], (why or f"{m.head!r} with {', '.join(m.qualifiers)}: no one prim lies there", ())
    (x,) = picked
    return [(x[0] + QUALIFIER_BONUS, x[2].path, f"{x[3]}; {why}")], ("", ())


def _narrow_to_material(m: ObjectMention, tier: Tier, cands: Sequence[_Cand]) -> Tier:
    """A group matched by its head whose qualifier only the materials below it carry ("the outer box": the asset
    BoxAnimated, whose meshes are bound to ``outer`` and ``inner``): the gprims below it bound to that material."""
    by_path = {c.path: c for c in cands}
    drawn = [c for c in by_path.values() if c.prim.IsA(UsdGeom.Gprim) or c.prim.IsA(UsdGeom.Subset)]
    out: Tier = []
    for score, path, why in tier:
        c = by_path.get(path)
        quals = [q for q in m.qualifiers if c is not None and q in c.below and q not in c.context]
        below = (
            [d for d in drawn if d.path.startswith(path + "/") and all(q in d.words for q in quals)] if quals else []
        )
        if not below:
            out.append((score, path, why))
            continue
        out += [(score, d.path, f"{why}; {quals} name the material of {d.prim.GetName()!r}") for d in below]
    return out


def _exclude(m: ObjectMention, tier: Tier, claimed: dict[str, Match], report: MatchReport) -> None:
    """ "... except the middle one": the prims the exception names drop the looks mentions before it gave them."""
    for _, path, why in tier:
        if path in claimed and claimed[path].mention.sentence == m.sentence:
            report.conflicts.append(f"{path}: excluded from {claimed[path].mention.object!r} by {m.object!r} ({why})")
            del claimed[path]


Tier = list[tuple[float, str, str]]
WhyNot = tuple[str, tuple[tuple[str, float], ...]]


def _best_tier(
    m: ObjectMention, by_head: dict[str, list[_Cand]], cos: dict[tuple[str, str], float], threshold: float
) -> tuple[Tier, WhyNot]:
    mhead, quals = mention_terms(m.head, m.qualifiers)
    scored: list[tuple[float, float, _Cand, str]] = []  # (score with qualifiers, head score, cand, why)
    heads = [(head, group, *head_score(mhead, head, cos.get((mhead, head), 0.0))) for head, group in by_head.items()]
    heads = [h for h in heads if h[2] >= NEAR_THRESHOLD]
    # a qualifier every candidate's ancestors share ("kitchen" when everything sits under Kitchen_set) says
    # nothing about which one is meant: it counts only in a candidate's own name, or where not all share it
    contexts = [c.context for _, group, _, _ in heads for c in group]
    shared = frozenset.intersection(*contexts) if len(contexts) > 1 else frozenset()
    for head, group, s, rule in heads:
        for c in group:
            found = sorted(q for q in quals if q in c.words or q in c.below or (q in c.context and q not in shared))
            weighted = s * c.weight
            total = weighted + QUALIFIER_BONUS * len(found)
            why = f"head {mhead!r}~{head!r}{c.source} {weighted:.2f} ({rule})" + (f" +{found}" if found else "")
            scored.append((total, weighted, c, why))
    scored.sort(key=lambda x: (-x[0], x[2].path))
    scored = list({x[2].path: x for x in reversed(scored)}.values())[::-1]  # a prim counts once, by its best name
    scored.sort(key=lambda x: (-x[0], x[2].path))
    hits = [x for x in scored if x[1] >= threshold]
    if not hits:
        near = tuple((x[2].path, round(x[1], 3)) for x in scored[:3])
        if near:
            name = near[0][0].rsplit("/", 1)[-1]
            return [], (f"near miss only: {name!r} scored {near[0][1]:.2f}, below the {threshold:.2f} to bind", near)
        return [], (f"no prim named like {m.object.split()[-1]!r}", ())
    best = hits[0][0]
    tier = [x for x in hits if x[0] >= best - 0.02]  # ties within 0.02: "chairs" binds every chair
    paths = sorted(x[2].path for x in tier)
    comps = {x[2].path for x in tier if x[2].component}
    kept = []
    for x in tier:
        parts = x[2].path.split("/")
        inside = any("/".join(parts[:k]) in comps for k in range(2, len(parts)))  # below a matched component
        if inside or (x[2].path not in comps and has_descendant(x[2].path, paths)):
            continue  # a component and a part inside it: the component; a group and a match below: the match
        kept.append(x)
    kept, picked = _by_position(m, kept)
    if not kept:
        return [], (picked, ())
    if picked:  # the selecting word counts as a qualifier found: "the first box" outranks "the boxes"
        return [(x[0] + QUALIFIER_BONUS, x[2].path, f"{x[3]}; {picked}") for x in kept], ("", ())
    if not m.plural and len(kept) > 1:
        parents = sorted({x[2].path.rsplit("/", 1)[0] for x in kept})
        if len(parents) > 1:
            names = ", ".join(p.rsplit("/", 1)[-1] for p in parents[:3])
            near = tuple((x[2].path, round(x[0], 3)) for x in kept[:3])
            hint = parents[0].rsplit("/", 1)[-1].split("_")[0].lower()
            why = f"ambiguous: {len(kept)} prims in {len(parents)} groups ({names}); name one: 'the {hint} {m.head}'"
            return [], (why, near)
    return [(x[0], x[2].path, x[3]) for x in kept], ("", ())


#: Ordinals and the index they pick in reading order (``None``: the middle one).
ORDINALS = {"first": 0, "second": 1, "third": 2, "fourth": 3, "fifth": 4, "last": -1, "middle": None}
#: Position words and (axis, which end): axis 0 is x, "up" the stage's up axis, "depth" the axis a default camera
#: looks along (+z toward it in a y-up stage, -y in a z-up one).
POSITIONS = {
    "left": ("x", min), "leftmost": ("x", min), "right": ("x", max), "rightmost": ("x", max),
    "top": ("up", max), "upper": ("up", max), "topmost": ("up", max), "bottom": ("up", min), "lower": ("up", min),
    "front": ("depth", max), "back": ("depth", min), "rear": ("depth", min),
}  # fmt: skip

Scored = tuple[float, float, "_Cand", str]


def _by_position(m: ObjectMention, kept: list[Scored]) -> tuple[list[Scored], str]:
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


#: Part words and the whole they belong to, with how a TD tells that part among the whole's look-named parts:
#: a tyre is a wheel's darkest part (rubber), a rim or hub its lightest (metal). A part word never binds the whole.
PART_OF = {
    "tyre": ("wheel", "darkest"),
    "tire": ("wheel", "darkest"),
    "rim": ("wheel", "lightest"),
    "hub": ("wheel", "lightest"),
    "hubcap": ("wheel", "lightest"),
}
_TONE = {"light": 1.6, "pale": 1.6, "bright": 1.4, "medium": 1.0, "mid": 1.0, "dark": 0.5, "deep": 0.5}


def _tone(words: Sequence[str]) -> float:
    """How light a look name reads: its colour word's luminance scaled by its tone words
    ("greyLight" > "greyMedium")."""

    cols = knowledge.colors()
    base = next((cols[w] for w in words if w in cols and w not in _TONE), (0.5, 0.5, 0.5))
    lum = luminance(base)
    for w in words:
        lum *= _TONE.get(w, 1.0)
    return lum


def _chromatic(words: Sequence[str]) -> bool:
    """Whether a look name's colour word is a saturated colour (red, blue), not a grey, black, white or metal."""

    cols = knowledge.colors()
    rgb = next((cols[w] for w in words if w in cols and w not in _TONE), None)
    return rgb is not None and max(rgb) - min(rgb) > 0.2


def _part_of_whole(m: ObjectMention, by_head: dict[str, list[_Cand]], cands: Sequence[_Cand]) -> tuple[Tier, str]:
    """ "the tyres" where no prim is named tyre: under each prim named like the whole ("wheel"), the part its
    look names tell apart (the darkest neutral one for a tyre, the lightest for a rim); nothing when a whole has
    fewer than two look-named parts. The whole itself is never bound for a part word."""
    head = mention_terms(m.head, m.qualifiers)[0]
    whole, cue = PART_OF[head]
    wholes = by_head.get(whole, [])
    tier: Tier = []
    picked: set[str] = set()
    for w in wholes:
        parts = [c for c in cands if c.path.startswith(w.path + "/") and not c.head and c.words]
        if len(parts) < 2:
            continue
        # rubber and metal are neutral: a saturated part (the formula wheel's red) is neither the tyre nor the rim
        neutral = [c for c in parts if not _chromatic(c.words)] or parts
        pick = (min if cue == "darkest" else max)(neutral, key=lambda c: (_tone(c.words), c.path))
        if pick.path in picked:  # a wheel group and the wheel mesh inside it name the same part
            continue
        picked.add(pick.path)
        tier.append((0.9, pick.path, f"{head!r}: the {cue} part of {w.path.rsplit('/', 1)[-1]!r} (a {whole})"))
    if not tier:
        why = f"part word {head!r}: no {whole} with look-named parts to tell it by" if wholes else ""
        return [], why
    return tier, ""


def _qualifier_as_head(
    m: ObjectMention,
    by_head: dict[str, list[_Cand]],
    cos: dict[tuple[str, str], float],
    encoder: TextEncoder | None,
    threshold: float,
) -> Tier:
    """When the head names no prim, the nearest qualifier noun that does: "the box walls" (no prim is a wall) are
    the box's, "the formula car" is the asset named formula, "the van body" the van (whose main surface is then
    restyled), "the back wall" the prim named back. Colour words are never tried (they name looks)."""

    cols = knowledge.colors()
    for q in reversed(m.qualifiers):
        if q in cols or not q.isalpha() or len(q) < 3:
            continue
        alt = replace(m, head=q)
        extra = {k: v for k, v in _cosines([q], sorted(by_head), encoder).items() if k not in cos}
        tier, _ = _best_tier(alt, by_head, {**cos, **extra}, threshold)
        if tier:
            return [(sc, path, f"head {m.head!r} names no prim; qualifier {q!r}: {why}") for sc, path, why in tier]
    return []


def _by_look_colour(m: ObjectMention, tier: Tier, cands: Sequence[_Cand]) -> Tier:
    """ "the blue lights", "the red stripes": a colour word of the mention names the look of parts whose names
    only describe their look (``_6_blueMax``, ``_3_redMax``). They are what is meant when nothing matched the
    head, or when the head matched only parts that are not that colour by name and matched none of the mention's
    qualifiers (the ambulance's ``frontLight`` for "blue lights") - then the parts beside those (same parent).
    A head matched with its qualifiers ("red tail lights" -> ``backLight``) or a whole object ("the blue van")
    is kept: empty result."""

    cols = knowledge.colors()
    colours = [q for q in m.qualifiers if q in cols]
    if not colours:
        return []
    tones = [q for q in m.qualifiers if q in _TONE]  # "the light gray parts": greyLight, not greyMedium
    looks = [c for c in cands if not c.head and any(q in c.words for q in colours)]
    looks = [c for c in looks if all(t in c.words for t in tones)]
    if not looks:
        return []
    if tier:
        by_path = {c.path: c for c in cands}
        members = [by_path[p] for _, p, _ in tier]
        _, quals = mention_terms(m.head, m.qualifiers)
        if any(not (c.prim.IsA(UsdGeom.Gprim) or c.prim.IsA(UsdGeom.Subset)) for c in members):
            return []
        if any(q in c.context and not all(q in lk.context for lk in looks) for c in members for q in quals):
            return []  # matched with a qualifier that tells it apart (one the look-named parts share does not)
        parents = {c.path.rsplit("/", 1)[0] for c in members}
        looks = [c for c in looks if c.path.rsplit("/", 1)[0] in parents]
    out: Tier = []
    for c in looks:
        q = next(q for q in colours if q in c.words)
        out.append((1.0, c.path, f"colour {q!r} names the look of {c.prim.GetName()!r}"))
    return out


def _collective(m: ObjectMention, cands: Sequence[_Cand]) -> tuple[Tier, WhyNot]:
    """ "the chess pieces" -> the components (else the direct children) under the group named 'chess'."""
    want = set(m.qualifiers) or {m.head}
    groups = [c for c in cands if want & set(c.words) and not c.prim.IsA(UsdGeom.Gprim)]
    groups = [g for g in groups if not any(g.path.startswith(o.path + "/") for o in groups)]
    if not groups:
        what = " ".join(sorted(want))
        return [], (f"collective noun {m.object.split()[-1]!r}: no group named like {what!r}", ())
    tier: Tier = []
    for g in groups:
        members = [c for c in cands if c.component and c.path.startswith(g.path + "/")]
        members = [c for c in members if not any(c.path.startswith(o.path + "/") for o in members)]
        paths = [c.path for c in members] or [str(ch.GetPath()) for ch in g.prim.GetChildren() if not _skip(ch)]
        tier += [(1.0, p, f"{m.head!r} under group {g.path.rsplit('/', 1)[-1]!r}") for p in paths]
    return tier, ("", ())


def _cosines(
    mention_heads: Sequence[str], heads: Sequence[str], encoder: TextEncoder | None
) -> dict[tuple[str, str], float]:
    if encoder is None or not mention_heads or not heads:
        return {}
    words = list(dict.fromkeys(list(mention_heads) + list(heads)))
    vecs = encoder.encode(words)
    emb = {w: np.asarray(vecs[i]) for i, w in enumerate(words)}
    return {(a, b): float(emb[a] @ emb[b]) for a in mention_heads for b in heads}
