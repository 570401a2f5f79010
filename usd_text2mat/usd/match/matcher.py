"""``match_mentions``: every mention of a paragraph matched to prims, earlier claims respected."""

from __future__ import annotations

from collections.abc import Sequence

from pxr import Usd

from ...text.encode import TextEncoder
from ...text.paragraph import ObjectMention
from .candidates import Cand, WhyNot, index_candidates
from .positions import POSITIONS
from .records import Match, MatchReport, Unmatched
from .rules import (
    GENERIC_HEADS,
    PART_OF,
    best_tier,
    by_look_colour,
    collective_tier,
    exact_name,
    exclude_claimed,
    generic_by_position,
    narrow_to_material,
    part_of_whole,
    qualifier_as_head,
)
from .scores import BIND_THRESHOLD, COLLECTIVE, cosines, mention_terms


def match_mentions(
    stage: Usd.Stage,
    mentions: Sequence[ObjectMention],
    encoder: TextEncoder | None = None,
    threshold: float = BIND_THRESHOLD,
) -> MatchReport:
    """Decide which prims each mention binds. Every decision, and every mention left unbound, is reported."""
    cands = index_candidates(stage)
    by_head: dict[str, list[Cand]] = {}
    for c in cands:
        if c.head:  # a name that only describes a look names no part
            by_head.setdefault(c.head, []).append(c)
    mention_heads = sorted({mention_terms(m.head, m.qualifiers)[0] for m in mentions})
    cos = cosines(mention_heads, sorted(by_head), encoder)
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
        exact = exact_name(m, cands)
        why_not: WhyNot
        if exact:
            tier, why_not = exact, ("", ())
        elif m.head in COLLECTIVE:
            tier, why_not = by_look_colour(m, [], cands), ("", ())
            if not tier:
                tier, why_not = collective_tier(m, cands)
        elif m.head in GENERIC_HEADS and any(q in POSITIONS for q in m.qualifiers):
            tier, why_not = generic_by_position(m, cands)
        else:
            part = PART_OF.get(mention_terms(m.head, m.qualifiers)[0])
            # a part word never binds its whole ("the rims" are not the wheels)
            heads = {h: g for h, g in by_head.items() if h != part[0]} if part else by_head
            tier, why_not = best_tier(m, heads, cos, threshold)
            tier = narrow_to_material(m, tier, cands)
            if not why_not[0].startswith("ambiguous"):
                tier = by_look_colour(m, tier, cands) or tier
            if not tier and not part and not why_not[0].startswith("ambiguous"):
                tier = qualifier_as_head(m, heads, cos, encoder, threshold)
            if not tier and part:
                tier, part_why = part_of_whole(m, by_head, cands)
                why_not = (part_why, why_not[1]) if part_why else why_not
        if not tier:
            report.unmatched.append(Unmatched(why_not[0], mention=m, nearest=why_not[1]))
            continue
        if m.exclude:
            exclude_claimed(m, tier, claimed, report)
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
