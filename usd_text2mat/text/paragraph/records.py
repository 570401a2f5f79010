"""What the paragraph parser returns: ``ParsedText`` of ``ParsedSentence`` of ``ObjectMention``."""

from __future__ import annotations

from dataclasses import dataclass

from ..inflection import singular
from .vocabulary import DETERMINERS, LINK_WORDS


@dataclass(frozen=True, slots=True)
class ObjectMention:
    """An object described with a material. ``span`` is (start, end) character offsets into the text.

    ``object`` is the object phrase without determiners ("iron gate", "upstairs lamps", "red team's
    helmets"); ``head`` its singular head noun; the other words of ``object`` are qualifiers the matcher
    looks for in prim and group names.
    """

    object: str
    head: str
    prompt: str
    span: tuple[int, int]
    sentence: int
    plural: bool
    #: An exception without a look of its own ("... except the middle one"): the prims it names keep what they
    #: had, whatever the mentions before it bind (``prompt`` is "").
    exclude: bool = False

    @property
    def qualifiers(self) -> tuple[str, ...]:
        """Words of the object phrase other than the head (hyphenated words split, no stop words)."""
        words = [w for part in self.object.replace("'s", " ").split() for w in part.split("-")]
        words = ["no" if w == "without" else w for w in words]  # "without creases" ~ a prim's "NoCreases"
        out = [singular(w) for w in words if w and w not in DETERMINERS and w not in LINK_WORDS]
        if out and out[-1] == self.head:
            out.pop()
        elif self.head in out:
            out.remove(self.head)
        return tuple(out)


@dataclass(frozen=True, slots=True)
class DroppedClause:
    """A clause of a sentence with mentions that gives none of its own, and why ("except the first one": an
    exclusion without a look of its own is not applied)."""

    text: str
    span: tuple[int, int]
    reason: str


@dataclass(frozen=True, slots=True)
class ParsedSentence:
    """One sentence: its character span, its mentions, and why it has none (``reason``, else ""); ``dropped``:
    clauses that gave no mention though the sentence has some."""

    index: int
    text: str
    span: tuple[int, int]
    mentions: tuple[ObjectMention, ...]
    reason: str = ""
    dropped: tuple[DroppedClause, ...] = ()


@dataclass(frozen=True, slots=True)
class ParsedText:
    sentences: tuple[ParsedSentence, ...] = ()

    @property
    def mentions(self) -> list[ObjectMention]:
        return [m for s in self.sentences for m in s.mentions]

    @property
    def without_mentions(self) -> list[ParsedSentence]:
        return [s for s in self.sentences if not s.mentions]
