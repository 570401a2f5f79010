"""Turn free text into valid, unique USD prim names (ASCII identifiers)."""

from __future__ import annotations

import re
import unicodedata
from collections.abc import Iterable

__all__ = ["look_name", "unique_name", "words"]

_WORD = re.compile(r"[A-Za-z0-9]+")
# USD keywords and schema-ish tokens that make confusing prim names on their own.
_RESERVED = {
    "def",
    "over",
    "class",
    "variantSet",
    "variants",
    "references",
    "payload",
    "inherits",
    "specializes",
    "subLayers",
    "kind",
    "instanceable",
    "active",
    "None",
    "true",
    "false",
    "uniform",
    "custom",
    "rel",
}


def words(text: str) -> list[str]:
    """ASCII alphanumeric words of ``text`` after Unicode compatibility folding (é -> e)."""
    folded = unicodedata.normalize("NFKD", text).encode("ascii", "ignore").decode("ascii")
    return _WORD.findall(folded)


def look_name(text: str, max_words: int = 6) -> str:
    """A prim-safe CamelCase_Joined name: ``"polished brass!"`` -> ``"Polished_Brass"``.

    Always a valid USD identifier (``[A-Za-z_][A-Za-z0-9_]*``); text with no usable characters gives
    ``"Material"``; a leading digit is prefixed with ``M_``; reserved words get a ``_Look`` suffix.
    """
    ws = words(text)[:max_words]
    if not ws:
        return "Material"
    name = "_".join(w[:1].upper() + w[1:].lower() if not w.isupper() else w for w in ws)
    if name[0].isdigit():
        name = "M_" + name
    if name in _RESERVED or name.lower() in {r.lower() for r in _RESERVED}:
        name += "_Look"
    return name[:120]


def unique_name(base: str, taken: Iterable[str]) -> str:
    """``base``, or ``base_2``, ``base_3``... whichever is not in ``taken``."""
    used = set(taken)
    if base not in used:
        return base
    i = 2
    while f"{base}_{i}" in used:
        i += 1
    return f"{base}_{i}"
