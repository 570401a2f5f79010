"""Objects named without a material word ("a tennis ball", "a doormat", "an old sneaker") and the material they
are usually made of.

``knowledge/data/objects.tsv`` (built by ``python -m usd_text2mat.training.lexicon_build``) lists WordNet 3.1's
artifact nouns, each with the material it is usually made of where a source names one - cited curated rows
(``knowledge/curated_objects.tsv``: a tennis ball is yellow felt), then WordNet's substance meronyms, then the
first material name in the leading clause of its gloss ("sneaker: a canvas shoe ...") - and none otherwise; natural
objects whose WordNet gloss opens with a material too ("pebble: a small smooth rounded rock"), and whether the
gloss calls the object transparent ("cellophane: a transparent paperlike product"). The
prompt parser reads an object with a material as that material and one without as a neutral dielectric
(:data:`NEUTRAL`), never as whatever material its embedding happens to be nearest.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from functools import cache

from . import knowledge
from .row_table import RowTable

__all__ = ["NEUTRAL", "ObjectMaterial", "ObjectTable", "object_materials"]

#: What an object with no sourced material is read as: paint, the knowledge base's plain opaque dielectric (the
#: same noun a colour-only prompt describes).
NEUTRAL = "paint"


@dataclass(frozen=True, slots=True)
class ObjectMaterial:
    """An object's usual ``material`` (a lexicon or knowledge-base name; "" when no source names one), the
    colour word it usually has (or None), whether its source calls it ``transparent``, and the source."""

    name: str
    material: str
    color: str | None
    source: str
    transparent: bool = False

    @property
    def why(self) -> str:
        clear = ", transparent (its gloss says so)" if self.transparent else ""
        if not self.material:
            return (
                f"an object with no material word and no sourced material ({self.source}): a neutral dielectric{clear}"
            )
        colour = f", {self.color}" if self.color else ""
        return f"an object with no material word: usually {self.material}{colour}{clear} ({self.source})"


class ObjectTable(RowTable[ObjectMaterial]):
    """``objects.tsv`` by object name; a row is parsed when it is looked up (a prompt looks up a few of ~14,000)."""

    def __init__(self, lines: list[str]) -> None:
        super().__init__(lines, _object_row)


def _object_row(line: str) -> ObjectMaterial:
    obj, material, color, look, source = next(csv.reader([line], delimiter="\t"))
    if source.startswith("artifact "):
        source = f"WordNet 3.1 artifact noun, synset {source.removeprefix('artifact ')}"
    return ObjectMaterial(obj, material, color or None, source, look == "transparent")


@cache
def object_materials() -> ObjectTable:
    """Object name -> :class:`ObjectMaterial` (``knowledge/data/objects.tsv``)."""
    lines = knowledge.data_path("objects.tsv").read_text(encoding="utf-8").splitlines()
    return ObjectTable(lines[2:])  # after a comment line and the header
