"""Match parsed mentions to prims: name tokens + fuzzy spelling + text-embedding similarity + hierarchy.

A prim's name is split into words (``Refridgerator_1`` -> ``refridgerator``; ``ChairB_1`` -> ``chair``;
``DiningTable_grp`` -> ``dining table``): CamelCase and digit boundaries, underscores, ``grp``/``set``/
``geo`` tags, single variant letters and trailing numbers are dropped; words are singularised. A mention's
head noun is compared with the prim's head word (its last word):

* exact or synonym (:data:`SYNONYMS`) -> 1.0;
* otherwise ``max(fuzzy, embedding)`` where fuzzy is difflib's ratio (catches ``refridgerator``) and
  embedding the MiniLM cosine of the two words (catches ``fridge`` ~ ``refrigerator``).

The head score must reach :data:`BIND_THRESHOLD` (0.80). Other words of the mention that also appear in
the prim name add :data:`MODIFIER_BONUS` each (``dining table`` prefers ``DiningTable_grp``). Candidates
are model-kind aware: inside a component, only the component root is a candidate, so a mention binds
``PotA_1`` rather than each mesh below it. Among matches for one mention, a match that is an ancestor of
another match is dropped (the most specific wins).
"""

from __future__ import annotations

import difflib
import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import cache

import numpy as np
from pxr import Kind, Usd, UsdGeom

from .encode import TextEncoder
from .parse import ObjectMention, singular

__all__ = ["BIND_THRESHOLD", "Match", "MatchReport", "match_mentions", "name_words"]

BIND_THRESHOLD = 0.80
MODIFIER_BONUS = 0.05
SYNONYMS = {
    "fridge": "refrigerator",
    "refridgerator": "refrigerator",
    "icebox": "refrigerator",
    "countertop": "counter",
    "worktop": "counter",
    "cupboard": "cabinet",
    "cooker": "stove",
    "oven": "stove",
    "kettle": "teakettle",
    "teakettle": "teakettle",
    "mug": "cup",
    "saucepan": "pot",
    "skillet": "iron",  # the Kitchen Set names its skillet CastIron
    "frypan": "pan",
    "sofa": "couch",
    "lamp": "light",
    "carpet": "rug",
    "tap": "faucet",
    "bin": "trashcan",
    "stool": "stool",
    "jug": "pitcher",
    "cutlery": "fork",
}
_DROP = {
    "grp",
    "group",
    "set",
    "geo",
    "geom",
    "mesh",
    "shape",
    "xform",
    "instance",
    "inst",
    "lod",
    "proxy",
    "render",
    "asset",
    "root",
    "model",
    "obj",
    "node",
    "null",
}
_SPLIT = re.compile(r"[A-Z]+(?=[A-Z][a-z])|[A-Z]?[a-z]+|[A-Z]+|\d+")


@cache
def name_words(name: str) -> tuple[str, ...]:
    """Meaningful singular words of a prim name."""
    words = []
    for w in _SPLIT.findall(name):
        low = w.lower()
        if low.isdigit() or len(low) == 1 or low in _DROP:
            continue
        words.append(singular(low))
    return tuple(words)


def name_head(words: tuple[str, ...]) -> str:
    """The head word of a prim name: the last word that is not a colour or finish (``CupCBlue`` -> ``cup``)."""
    from . import knowledge
    from .finishes import finish_for

    cols = knowledge.colors()
    nouns = knowledge.noun_names()
    for w in reversed(words):
        if (
            (w not in cols or w in nouns)
            and finish_for(w) is None
            and w not in {"clean", "worn", "large", "small", "tall", "short"}
        ):
            return w
    return words[-1]


def _canon(word: str) -> str:
    return SYNONYMS.get(word, word)


@dataclass(frozen=True, slots=True)
class Match:
    mention: ObjectMention
    prim: str
    score: float
    why: str


@dataclass
class MatchReport:
    matches: list[Match] = field(default_factory=list)
    unmatched: list[tuple[ObjectMention, list[tuple[str, float]]]] = field(default_factory=list)
    conflicts: list[str] = field(default_factory=list)
    repeated: int = 0  # mentions identical (object and prompt) to an earlier one: same decision, skipped


def _candidates(stage: Usd.Stage) -> list[Usd.Prim]:
    """Prims a mention may bind: gprims and groups, but only component roots inside components."""
    out = []
    it = iter(Usd.PrimRange(stage.GetPseudoRoot(), Usd.TraverseInstanceProxies(Usd.PrimAllPrimsPredicate)))
    for prim in it:
        if prim.IsPseudoRoot():
            continue
        if not prim.IsActive() or prim.GetTypeName() in ("Material", "Shader", "NodeGraph", "GeomSubset"):
            it.PruneChildren() if hasattr(it, "PruneChildren") else None
            continue
        if not (prim.IsA(UsdGeom.Imageable)):
            continue
        kind = Usd.ModelAPI(prim).GetKind()
        out.append(prim)
        if kind and Kind.Registry.IsA(kind, Kind.Tokens.component):
            it.PruneChildren()
    return out


def has_descendant(path: str, ordered: Sequence[str]) -> bool:
    """Whether the sorted ``ordered`` holds a path below ``path`` (binary search)."""
    import bisect

    prefix = path + "/"
    i = bisect.bisect_left(ordered, prefix)
    return i < len(ordered) and ordered[i].startswith(prefix)


def match_mentions(
    stage: Usd.Stage,
    mentions: Sequence[ObjectMention],
    encoder: TextEncoder | None = None,
    threshold: float = BIND_THRESHOLD,
) -> MatchReport:
    """Decide which prims each mention binds. Every decision is in the returned report."""
    prims = _candidates(stage)
    by_head: dict[str, list[Usd.Prim]] = {}
    words_of: dict[str, tuple[str, ...]] = {}
    for p in prims:
        ws = name_words(p.GetName())
        if not ws:
            continue
        words_of[str(p.GetPath())] = ws
        by_head.setdefault(_canon(name_head(ws)), []).append(p)
    heads = sorted(by_head)
    mention_heads = sorted({_canon(m.head) for m in mentions})
    sim = _head_similarity(mention_heads, heads, encoder)
    report = MatchReport()
    claimed: dict[str, Match] = {}
    seen: set[tuple[str, str]] = set()
    for m in mentions:
        if (m.object, m.prompt) in seen:  # scores equal the first one's, which keeps every tie
            report.repeated += 1
            continue
        seen.add((m.object, m.prompt))
        mh = _canon(m.head)
        row = sim.get(mh, {})
        scored: list[tuple[float, str, str]] = []
        for h, s in row.items():
            for p in by_head[h]:
                path = str(p.GetPath())
                extra = [w for w in m.object.split()[:-1] if singular(w) in words_of[path]]
                score = s + MODIFIER_BONUS * len(extra)  # may exceed 1: modifiers break ties
                scored.append((score, path, f"head {m.head!r}~{h!r} {s:.2f}" + (f" +{extra}" if extra else "")))
        scored.sort(key=lambda x: (-x[0], x[1]))
        hits = [x for x in scored if x[0] >= threshold]
        if not hits:
            near = [(p, round(s, 3)) for s, p, _ in scored[:3]]
            report.unmatched.append((m, near))
            continue
        best = hits[0][0]
        # keep the best-scoring tier (ties within 0.02: "chairs" binds every chair)
        tier = [x for x in hits if x[0] >= best - 0.02]
        ordered = sorted({p for _, p, _ in tier})
        tier = [x for x in tier if not has_descendant(x[1], ordered)]
        for score, path, why in tier:
            if path in claimed and claimed[path].score >= score:
                report.conflicts.append(f"{path}: kept {claimed[path].mention.object!r} over {m.object!r}")
                continue
            if path in claimed:
                report.conflicts.append(f"{path}: {m.object!r} replaced {claimed[path].mention.object!r}")
            claimed[path] = Match(m, path, round(score, 4), why)
    report.matches = sorted(claimed.values(), key=lambda x: (x.mention.span, x.prim))
    return report


def _head_similarity(
    mention_heads: Sequence[str], heads: Sequence[str], encoder: TextEncoder | None
) -> dict[str, dict[str, float]]:
    """mention head -> {prim head: similarity in [0, 1]} for pairs worth considering."""
    out: dict[str, dict[str, float]] = {}
    emb: dict[str, np.ndarray] = {}
    if encoder is not None and mention_heads and heads:
        vecs = encoder.encode(list(mention_heads) + list(heads))
        emb = {w: vecs[i] for i, w in enumerate(list(mention_heads) + list(heads))}
    for mh in mention_heads:
        row: dict[str, float] = {}
        for h in heads:
            if h == mh:
                row[h] = 1.0
                continue
            fuzzy = difflib.SequenceMatcher(None, mh, h).ratio() if abs(len(mh) - len(h)) <= 4 else 0.0
            cos = float(emb[mh] @ emb[h]) if emb else 0.0
            s = max(fuzzy, cos)
            if s >= 0.5:
                row[h] = s
        out[mh] = row
    return out
