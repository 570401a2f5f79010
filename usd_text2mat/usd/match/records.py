"""What matching returns: each ``Match`` (mention -> prim), each ``Unmatched`` mention and why, the ``MatchReport``."""

from __future__ import annotations

from dataclasses import dataclass, field

from ...text.paragraph import ObjectMention, ParsedSentence


@dataclass(frozen=True, slots=True)
class Match:
    mention: ObjectMention
    prim: str
    score: float
    why: str


@dataclass(frozen=True, slots=True)
class Unmatched:
    """A mention that binds nothing, or a sentence with no mention, and why (``nearest``: near misses)."""

    reason: str
    mention: ObjectMention | None = None
    sentence: ParsedSentence | None = None
    nearest: tuple[tuple[str, float], ...] = ()


@dataclass
class MatchReport:
    matches: list[Match] = field(default_factory=list)
    unmatched: list[Unmatched] = field(default_factory=list)
    conflicts: list[str] = field(default_factory=list)
    repeated: int = 0  # mentions identical (object and prompt) to an earlier one: same decision, skipped
