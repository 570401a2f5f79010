"""Substances that are no metal: the words a prompt may use for a material the knowledge base does not know,
which WordNet 3.1 files as a substance or a food outside the metals ("nitrile", "kaolin", "molasses", "rust").

``knowledge/data/substances.tsv`` is built by ``python -m usd_text2mat.training.lexicon_build``
(``relations_build.substance_rows``). The learned predictor reads such a word as a non-metal, whatever metal its
embedding happens to sit near, and one WordNet files as a clear liquid as transparent ("glycerol", "gin"): the
model decides the values within the kind, a source decides the kind.
"""

from __future__ import annotations

from functools import cache

from . import knowledge

__all__ = ["clear_liquids", "non_metal_substances"]


@cache
def non_metal_substances() -> frozenset[str]:
    """Every word of ``knowledge/data/substances.tsv`` (a comment line and a header, then one word a row)."""
    return frozenset(word for word, _ in _rows())


@cache
def clear_liquids() -> frozenset[str]:
    """The words of :func:`non_metal_substances` that WordNet files as a liquid and whose definition names
    nothing that clouds it ("gin", "brine", "glycerol", "tea"; not "milk", "stout"): transparent."""
    return frozenset(word for word, state in _rows() if state == "clear liquid")


@cache  # both sets above read it: one read of the file
def _rows() -> tuple[tuple[str, str], ...]:
    """(word, state) per row of ``knowledge/data/substances.tsv`` (after a comment line and the header)."""
    lines = knowledge.data_path("substances.tsv").read_text(encoding="utf-8").splitlines()
    return tuple((f[0], f[3] if len(f) > 3 else "") for f in (ln.split("\t") for ln in lines[2:] if ln))
