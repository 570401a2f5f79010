"""How well a mention's head noun names a prim's: the same word, a compound's last part, a misspelling, else
the MiniLM cosine; the bind and near-miss thresholds."""

from __future__ import annotations

import difflib
import re
from collections.abc import Sequence

import numpy as np

from ...text.encode import TextEncoder
from ..naming import (
    canonical,
    english_word,
)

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


def cosines(
    mention_heads: Sequence[str], heads: Sequence[str], encoder: TextEncoder | None
) -> dict[tuple[str, str], float]:
    if encoder is None or not mention_heads or not heads:
        return {}
    words = list(dict.fromkeys(list(mention_heads) + list(heads)))
    vecs = encoder.encode(words)
    emb = {w: np.asarray(vecs[i]) for i, w in enumerate(words)}
    return {(a, b): float(emb[a] @ emb[b]) for a in mention_heads for b in heads}
