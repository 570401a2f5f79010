"""Material, finish and colour words of other languages and the English word each one means ("messing": brass,
"acciaio": steel, "poliert": polished, "blu": blue).

``knowledge/data/translations.tsv`` is built by ``python -m usd_text2mat.training.translations_build`` from the
FreeDict bilingual dictionaries (see its docstring and ``SOURCES.md``); it holds no English word, so a prompt in
English reads as it did. The prompt parser reads each listed word as its English word before anything else.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

from . import knowledge
from .row_table import RowTable

__all__ = ["Translation", "TranslationTable", "translations"]


@dataclass(frozen=True, slots=True)
class Translation:
    """A word of another language (folded as prompts are), the ``english`` word it means, that word's ``role``
    (``material``, ``finish`` or ``colour``) and the FreeDict dictionaries that say so (``dictionaries``:
    "deu-eng nld-eng"; their licences in ``knowledge/data/licenses/freedict_SOURCE_AND_LICENSE.txt``)."""

    word: str
    english: str
    role: str
    dictionaries: str

    @property
    def source(self) -> str:
        return "FreeDict " + ", ".join(self.dictionaries.split())


class TranslationTable(RowTable[Translation]):
    """``translations.tsv`` by word; a row is parsed when it is looked up."""

    def __init__(self, lines: list[str]) -> None:
        super().__init__(lines, lambda line: Translation(*line.split("\t")))
        self.longest = max((k.count(" ") + 1 for k in self), default=0)


@cache
def translations() -> TranslationTable:
    """Word -> :class:`Translation` (``knowledge/data/translations.tsv``)."""
    lines = knowledge.data_path("translations.tsv").read_text(encoding="utf-8").splitlines()
    return TranslationTable(lines[2:])  # after a comment line and the header
