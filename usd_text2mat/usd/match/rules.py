"""The matching rules, each a tier of scored prims for one mention: exact names, generic heads by position,
parts of a whole, qualifiers as heads, look colours, collective nouns, and the best tier by head score."""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import replace

from pxr import UsdGeom

from ...materials import knowledge
from ...materials.colour import luminance
from ...text.encode import TextEncoder
from ...text.paragraph import ObjectMention
from .candidates import Cand, Tier, WhyNot, has_descendant, not_candidate
from .positions import POSITIONS, Scored, by_position
from .records import Match, MatchReport
from .scores import NEAR_THRESHOLD, POSITION_SYNONYMS, QUALIFIER_BONUS, cosines, head_score, mention_terms

#: Heads that name no kind of object, only a place in the scene: "the upper left one", "the top-left strip".
GENERIC_HEADS = frozenset("one strip panel piece shape object square quad block slab card tile item".split())


def _compact(text: str) -> str:
    return re.sub(r"[^a-z0-9]", "", text.lower())


def exact_name(m: ObjectMention, cands: Sequence[Cand]) -> Tier:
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


def generic_by_position(m: ObjectMention, cands: Sequence[Cand]) -> tuple[Tier, WhyNot]:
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
    picked, why = by_position(m, scored)
    if len(picked) != 1:
        return [], (why or f"{m.head!r} with {', '.join(m.qualifiers)}: no one prim lies there", ())
    (x,) = picked
    return [(x[0] + QUALIFIER_BONUS, x[2].path, f"{x[3]}; {why}")], ("", ())


def narrow_to_material(m: ObjectMention, tier: Tier, cands: Sequence[Cand]) -> Tier:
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


def exclude_claimed(m: ObjectMention, tier: Tier, claimed: dict[str, Match], report: MatchReport) -> None:
    """ "... except the middle one": the prims the exception names drop the looks mentions before it gave them."""
    for _, path, why in tier:
        if path in claimed and claimed[path].mention.sentence == m.sentence:
            report.conflicts.append(f"{path}: excluded from {claimed[path].mention.object!r} by {m.object!r} ({why})")
            del claimed[path]


def best_tier(
    m: ObjectMention, by_head: dict[str, list[Cand]], cos: dict[tuple[str, str], float], threshold: float
) -> tuple[Tier, WhyNot]:
    mhead, quals = mention_terms(m.head, m.qualifiers)
    scored: list[tuple[float, float, Cand, str]] = []  # (score with qualifiers, head score, cand, why)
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
    kept, picked = by_position(m, kept)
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


def part_of_whole(m: ObjectMention, by_head: dict[str, list[Cand]], cands: Sequence[Cand]) -> tuple[Tier, str]:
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


def qualifier_as_head(
    m: ObjectMention,
    by_head: dict[str, list[Cand]],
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
        extra = {k: v for k, v in cosines([q], sorted(by_head), encoder).items() if k not in cos}
        tier, _ = best_tier(alt, by_head, {**cos, **extra}, threshold)
        if tier:
            return [(sc, path, f"head {m.head!r} names no prim; qualifier {q!r}: {why}") for sc, path, why in tier]
    return []


def by_look_colour(m: ObjectMention, tier: Tier, cands: Sequence[Cand]) -> Tier:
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


def collective_tier(m: ObjectMention, cands: Sequence[Cand]) -> tuple[Tier, WhyNot]:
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
        paths = [c.path for c in members] or [str(ch.GetPath()) for ch in g.prim.GetChildren() if not not_candidate(ch)]
        tier += [(1.0, p, f"{m.head!r} under group {g.path.rsplit('/', 1)[-1]!r}") for p in paths]
    return tier, ("", ())
