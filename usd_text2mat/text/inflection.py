"""English inflection without a dictionary: the singular of a noun (the paragraph parser's and the prompt
reader's one rule)."""

from __future__ import annotations

__all__ = ["singular"]

_IRREGULAR = {
    "knives": "knife", "shelves": "shelf", "leaves": "leaf", "loaves": "loaf", "glasses": "glass", "dishes": "dish",
    "benches": "bench", "boxes": "box", "brushes": "brush", "matches": "match", "women": "woman", "men": "man",
    "feet": "foot", "teeth": "tooth", "mice": "mouse", "geese": "goose", "potatoes": "potato",
    "tomatoes": "tomato", "series": "series", "species": "species", "furniture": "furniture",
}  # fmt: skip


def singular(word: str) -> str:
    """A light English singulariser for nouns (no dictionary needed): pots -> pot, shelves -> shelf."""
    w = word.lower()
    if w in _IRREGULAR:
        return _IRREGULAR[w]
    if len(w) <= 3 or w.endswith(("ss", "us", "is")):
        return w
    if w.endswith("ies") and len(w) > 4:
        return w[:-3] + "y"
    if w.endswith(("ches", "shes", "xes", "sses", "zes")):
        return w[:-2]
    if w.endswith("s"):
        return w[:-1]
    return w
