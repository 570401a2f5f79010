"""WordNet 3.1's material adjectives as lexicon names: an adjective whose first sense says what a thing is made
of ("wooden: made or consisting of ... wood", "woollen: ... made of wool", "oaken: ... made of wood of the oak
tree") names that material ("wooden train track" is wood)."""

from __future__ import annotations

import re
from pathlib import Path

from ..wordnet import adjective_first_senses
from .sources import Entry

__all__ = ["material_adjectives"]

#: "made (or consisting) of X" / "made from X" in the first clause of a gloss, X up to three words ("wood of the
#: oak tree" is oak).
_MADE_OF = re.compile(
    r"(?:^|\bor\s+)(?:made or consisting|made|constructed|fashioned|built)\s+(?:\([^)]*\)\s+)?"
    + r"(?:entirely |chiefly |mainly |wholly |largely |principally )?(?:of|from)\s+(?:\([^)]*\)\s+)?"
    + r"(?:or employing\s+)?(?:the\s+|an?\s+)?(?:wood of (?:the|an?)\s+)?([a-z][a-z-]*(?: [a-z][a-z-]*){0,2})"
)


def material_adjectives(folder: Path, kb_names: dict[str, str], taken: set[str]) -> list[Entry]:
    """An entry for each adjective lemma whose first sense (``index.adj``'s order) is made of a knowledge-base
    material (``kb_names``: every name and alias -> its material), unless the lemma is in ``taken`` (a material,
    colour or finish word already)."""
    out = []
    for lemma, gloss in sorted(adjective_first_senses(folder).items()):
        m = _MADE_OF.search(gloss)
        if lemma in taken or m is None or gloss.startswith("not "):
            continue
        words = m.group(1).split()
        material = next((" ".join(words[:k]) for k in (3, 2, 1) if " ".join(words[:k]) in kb_names), None)
        if material is not None:
            source = f"WordNet 3.1 adjective, first sense: {gloss!r}"
            out.append(Entry(lemma, [], kb_names[material], "", "material", "", source))
    return out
