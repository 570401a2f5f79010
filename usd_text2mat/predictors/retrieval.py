"""Prompt -> :class:`MaterialPrediction` by retrieval, and what every predictor shares: the :class:`Predictor`
protocol and :class:`KnowledgePredictor` (prompts read by :func:`.prompt.parse_prompt`, the knowledge base, the
memo). Predictors by name: :mod:`.registry`.

``retrieval`` (the paper's "database retrieval" baseline): the prompt's noun is embedded and its nearest
knowledge-base material fetched from Chroma; a colour phrase replaces ``base_color`` and the finishes edit the
result (:mod:`usd_text2mat.materials.finishes`).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any, Protocol

from ..core.explain import Explain, Identity, Match, ValueSource
from ..core.names import look_name
from ..core.params import MaterialParams, MaterialPrediction
from ..materials import knowledge
from ..materials.finishes import finish_for
from ..materials.lexicon import Lexicon, lexicon
from ..materials.limits import compose
from ..text.encode import TextEncoder, default_encoder
from ..text.vectordb import Hit, KnowledgeDB, open_db
from .prompt import GENERIC_NOUN, FinishLookup, PromptParts, check_prompt, parse_prompt

__all__ = ["KnowledgePredictor", "Predictor", "RetrievalPredictor", "named_values"]


class Predictor(Protocol):
    name: str

    def predict(self, prompts: Sequence[str]) -> list[MaterialPrediction]: ...


def named_values(base: MaterialParams, part: PromptParts, sourced: bool = True) -> MaterialParams:
    """A material's values with a prompt's colour and finishes (:func:`usd_text2mat.materials.limits.compose`) and the
    name's own look when the lexicon gives one: a metal's measured F0 ("zirconium"), its IOR ("rutile", "sapphire
    glass"); its colour word and finishes are the prompt's already (:func:`.prompt.parse_prompt`). ``sourced``:
    the prompt names the material (not the nearest to an unknown word)."""
    if part.entry is not None and part.entry.f0 is not None and base.is_metal:
        base = base.with_(base_color=part.entry.f0)
    params = compose(base, part.color, part.finishes, sourced)
    if part.entry is not None and part.entry.ior is not None and not params.is_metal:
        params = params.with_(specular_ior=part.entry.ior)
    return params


#: Predictions kept per predictor in memory (cleared when full): small enough that a long-running service fed
#: ever-new prompts plateaus (issue 23); the persisted caches keep the embeddings and lookups.
MEMO_MAX = 10_000
#: Rule answers kept per predictor (keyed by material, colour, finishes): a new prompt about a known material
#: and known words costs a dict lookup.
REFERENCES_MAX = 20_000


def memoized(
    memo: dict[str, MaterialPrediction], clean: Sequence[str], compute: Callable[[list[str]], list[MaterialPrediction]]
) -> list[MaterialPrediction]:
    """Predictions for ``clean`` prompts, computing only those not in ``memo`` (an in-process cache)."""
    todo = [p for p in dict.fromkeys(clean) if p not in memo]
    if todo:
        if len(memo) + len(todo) > MEMO_MAX:
            memo.clear()
        for p in compute(todo):
            memo[p.prompt] = p
    return [memo[p] for p in clean]


class KnowledgePredictor:
    """What every knowledge-backed predictor shares: encoder, Chroma database, entries, finish lookup,
    and an in-process memo of predictions (a prompt seen before costs a dict lookup)."""

    def _knowledge(
        self,
        encoder: TextEncoder,
        chroma_url: str | None,
        db: KnowledgeDB | None,
        entries: Sequence[knowledge.MaterialEntry] | None,
        finish_lookup: FinishLookup,
        lex: Lexicon | None = None,
    ) -> None:

        self.encoder = encoder
        self.db = db or open_db(self.encoder, chroma_url=chroma_url)
        self.entries = tuple(entries) if entries is not None else knowledge.index_entries()
        #: the material nouns this predictor may recognise in a prompt: its entries' names and aliases
        self.nouns = frozenset(n for e in self.entries for n in (e.name, *e.aliases))
        #: the lexicon names it may read, each leading to one of its entries
        self.lexicon = lex if lex is not None else lexicon().restricted(e.name for e in self.entries)
        self.finish_lookup = finish_lookup
        # a name is its own entry's; an alias held by several entries ("aluminium": aluminum and anodized red
        # aluminum) is the first one's in name order
        self._by_name = {e.name: e for e in self.entries}
        for e in self.entries:
            for a in e.aliases:
                self._by_name.setdefault(a, e)
        self._memo: dict[str, MaterialPrediction] = {}
        self._references: dict[tuple[Any, ...], MaterialParams] = {}

    def predict(self, prompts: Sequence[str]) -> list[MaterialPrediction]:
        return memoized(self._memo, [check_prompt(p) for p in prompts], self._predict)

    def parse(self, prompt: str) -> PromptParts:
        """``prompt`` read with this predictor's vocabulary, lexicon and finishes."""
        return parse_prompt(prompt, self.finish_lookup, self.nouns, self.lexicon)

    def reference(self, part: PromptParts) -> MaterialParams | None:
        """What the documented rules make of a prompt that names a known material: the material's values with
        the colour and finishes applied (retrieval's answer; the identity the learned model must keep). None
        when the prompt names no known material; a prompt of colour and finish words only describes paint (the
        documented reading), so its reference is paint's."""
        if not (part.named or part.noun == GENERIC_NOUN) or part.noun not in self._by_name:
            return None
        own = (part.entry.ior, part.entry.f0) if part.entry else None
        key = (part.noun, part.color, tuple(f.word for f in part.finishes), own)
        got = self._references.get(key)
        if got is None:
            got = self._references[key] = named_values(self._by_name[part.noun].params, part)
            if len(self._references) > REFERENCES_MAX:
                self._references.clear()
        return got

    def _predict(self, clean: list[str]) -> list[MaterialPrediction]:
        raise NotImplementedError


class RetrievalPredictor(KnowledgePredictor):
    """Nearest knowledge-base noun + colour words + finish adjectives."""

    name = "retrieval"

    def __init__(
        self,
        encoder: TextEncoder | None = None,
        chroma_url: str | None = None,
        db: KnowledgeDB | None = None,
        entries: Sequence[knowledge.MaterialEntry] | None = None,
        finish_lookup: FinishLookup = finish_for,
        lex: Lexicon | None = None,
    ) -> None:
        """``db``/``entries``/``finish_lookup``/``lex`` restrict the knowledge (evaluation on held-out words)."""
        self._knowledge(encoder or default_encoder(), chroma_url, db, entries, finish_lookup, lex)

    def _predict(self, clean: list[str]) -> list[MaterialPrediction]:
        parts = [self.parse(p) for p in clean]
        if not parts:
            return []
        hits = self.db.query("materials", self.encoder.encode([p.noun for p in parts]), k=3)
        entries = self.entries
        out = []
        for prompt, part, h in zip(clean, parts, hits, strict=True):
            entry = entries[int(h[0].metadata["entry"])]
            params = named_values(entry.params, part, sourced=part.named or part.noun == GENERIC_NOUN)
            explain = _explain(part, entry, h, params)
            desc = [f"material {entry.name!r} (sim {h[0].similarity:.2f}, {entry.source})"]
            if part.color:
                desc.append(f"colour {part.color!r}")
            if part.finishes:
                desc.append("finishes " + ", ".join(f.word for f in part.finishes))
            out.append(MaterialPrediction(prompt, look_name(prompt), params, "retrieval: " + "; ".join(desc), explain))
        return out


def _explain(part: PromptParts, entry: knowledge.MaterialEntry, hits: Sequence[Hit], params: MaterialParams) -> Explain:
    """``explain`` for retrieval: every value from the nearest knowledge entry, then the colour word and the
    finishes on top."""
    values = ValueSource(f"the knowledge entry {entry.name!r} ({entry.source})")
    color = (
        ValueSource(f"the colour word {part.color!r} ({knowledge.color_sources()[part.color]})")
        if part.color
        else values
    )
    return Explain(
        predictor="retrieval",
        reading=part.reading,
        noun_query=part.noun,
        values_from=values.how,
        identity=Identity(named=part.name if part.named else None, kind=params.kind),
        material=Match(hits[0].document, round(hits[0].similarity, 4)),
        alternatives=tuple(Match(x.document, round(x.similarity, 4)) for x in hits[1:]),
        base_color=color,
        transmission_weight=values,
        specular_ior=values,
        lobes=values,
        finishes=tuple(f.word for f in part.finishes),
    )
