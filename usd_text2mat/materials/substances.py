"""Substances that are no metal: the words a prompt may use for a material the knowledge base does not know,
which WordNet 3.1 files as a substance or a food outside the metals ("nitrile", "kaolin", "molasses", "rust").

``knowledge/data/substances.tsv`` is built by ``python -m usd_text2mat.training.lexicon_build``
(``relations_build.substance_rows``). The learned predictor reads such a word as a non-metal, whatever metal its
embedding happens to sit near: the model decides the values within the kind, a source decides the kind.
"""

from __future__ import annotations

from functools import cache

from . import knowledge

__all__ = ["non_metal_substances"]


@cache
def non_metal_substances() -> frozenset[str]:
    """Every word of ``knowledge/data/substances.tsv`` (a comment line and a header, then one word a row)."""
    lines = knowledge.data_path("substances.tsv").read_text(encoding="utf-8").splitlines()
    return frozenset(ln.split("\t", 1)[0] for ln in lines[2:] if ln)
