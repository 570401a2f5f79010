"""What ``--explain`` shows: one typed record, the same shape for every predictor, of how a prompt was read and
where each of its values came from (docs/parameters.md, "Explain")."""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any, Literal

__all__ = ["Explain", "Identity", "Match", "ValueSource", "WordReading"]


@dataclass(frozen=True, slots=True)
class WordReading:
    """How one word (or phrase) of a prompt was read: ``role`` is ``material``, ``colour``, ``pigment``,
    ``finish``, ``condition``, ``form``, ``modifier`` (an adjective the finish table lacks: the learned model
    reads it), ``object`` (what the material is on), ``alloy`` (an alloy designation read as its base metal),
    ``look`` (a library's label), ``translated`` (a word of another language read as the English word it means),
    ``neutral`` (never changes the material) or ``function``;
    ``why`` says what it did and where that comes from."""

    words: str
    role: str
    why: str

    def to_json_dict(self) -> dict[str, str]:
        return {"words": self.words, "role": self.role, "why": self.why}


@dataclass(frozen=True, slots=True)
class Match:
    """A knowledge-base row a value was looked up from: the text it matched, its weight (the cosine similarity
    for the nearest material, the softmax weight among the neighbours otherwise) and, when one value was read
    from the row, that value."""

    matched: str
    weight: float
    value: float | None = None


@dataclass(frozen=True, slots=True)
class ValueSource:
    """Where one value came from: ``how`` in words, and the knowledge rows behind it, nearest first (none when a
    rule or a table set it)."""

    how: str
    rows: tuple[Match, ...] = ()


@dataclass(frozen=True, slots=True)
class Identity:
    """What kind of material the look is and why: the name as read (None for a guess at the last word), the kind
    of the final look, the kind of the named material, the rule that set the kind when the values disagreed with
    the name, and why a substance is no metal."""

    named: str | None
    kind: str
    kind_of_name: str | None = None
    kept: str | None = None
    substance: str | None = None


@dataclass(frozen=True, slots=True)
class Explain:
    """How one prompt became its material. ``values_from`` says what set the eight BRDF values (the knowledge
    entry, the rules or the learned model); ``material`` is the nearest knowledge-base material to
    ``noun_query`` and ``alternatives`` the next ones; ``base_color``, ``transmission_weight``, ``specular_ior``
    and ``lobes`` say where those came from; ``finishes`` the finish words applied; ``model`` and ``latent`` the
    learned model's name and its eight raw outputs (empty for retrieval)."""

    predictor: Literal["retrieval", "learned"]
    reading: tuple[WordReading, ...]
    noun_query: str
    values_from: str
    identity: Identity
    material: Match
    alternatives: tuple[Match, ...]
    base_color: ValueSource
    transmission_weight: ValueSource
    specular_ior: ValueSource
    lobes: ValueSource
    finishes: tuple[str, ...]
    model: str | None = None
    latent: tuple[float, ...] = ()

    def to_json_dict(self) -> dict[str, Any]:
        """The JSON form ``predict --explain --json`` and ``/v1/predict`` give (the fields above, nested)."""
        return asdict(self)
