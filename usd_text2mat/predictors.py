"""Prompt -> :class:`MaterialPrediction` by retrieval, and the prompt parser every predictor shares (the registry
of predictors by name is :mod:`.registry`).

:func:`parse_prompt` is the one prompt parser: training, retrieval, the learned model and evaluation all use it.

``retrieval`` (the paper's "database retrieval" baseline): the prompt's noun is embedded and its nearest
knowledge-base material fetched from Chroma; a colour phrase replaces ``base_color`` and the finishes edit the
result (:mod:`usd_text2mat.finishes`).
"""

from __future__ import annotations

import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol

from . import knowledge
from .encode import TextEncoder, default_encoder
from .errors import InputError
from .finishes import Finish, finish_for
from .names import look_name
from .params import MaterialPrediction
from .physical import compose

if TYPE_CHECKING:
    from .vectordb import KnowledgeDB

__all__ = ["KnowledgePredictor", "Predictor", "PromptParts", "RetrievalPredictor", "check_prompt", "parse_prompt"]

MAX_PROMPT_CHARS = 1000
_TOKEN = re.compile(r"[^\W_]+(?:[-'][^\W_]+)*")  # Unicode words: "زجاج" and "naïve" are words too
STOPWORDS = frozenset(
    (
        "a an the of with and in on made from finish finished look looking surface material texture some very"
        + " slightly quite rather bit kind sort like"
    ).split()
)
#: Noun used when a prompt names only colours and finishes ("shiny red").
GENERIC_NOUN = "paint"


class Predictor(Protocol):
    name: str

    def predict(self, prompts: Sequence[str]) -> list[MaterialPrediction]: ...


@dataclass(frozen=True, slots=True)
class PromptParts:
    """A parsed prompt - the one parse that training, retrieval, the learned model and eval share.

    ``noun`` is the material noun phrase to look up; ``modifiers`` the other words (finish adjectives and
    unknown adjectives such as "lustrous"); ``finishes`` the known finishes among them; ``color`` a colour
    phrase of the colour table or None.
    """

    tokens: tuple[str, ...]
    color: str | None
    finishes: tuple[Finish, ...]
    noun: str
    modifiers: tuple[str, ...] = ()


def tokens(prompt: str) -> list[str]:
    return _TOKEN.findall(prompt.lower().replace("\u2019", "'"))


def check_prompt(prompt: object) -> str:
    if not isinstance(prompt, str):
        raise InputError(f"prompt: expected a string, got {type(prompt).__name__}")
    text = " ".join(prompt.split())
    if not text:
        raise InputError("prompt is empty; expected a material description such as 'polished brass'")
    if len(text) > MAX_PROMPT_CHARS:
        raise InputError(
            f"prompt is {len(text)} characters; expected at most {MAX_PROMPT_CHARS} (use 'apply' for paragraphs)"
        )
    if not tokens(text):
        raise InputError(f"prompt {text[:60]!r} has no words; expected a material description such as 'polished brass'")
    return text


FinishLookup = Callable[[str], Finish | None]


def parse_prompt(
    prompt: str, finish_lookup: FinishLookup = finish_for, nouns: frozenset[str] | None = None
) -> PromptParts:
    """Colour phrase, finishes, noun and modifiers of a prompt.

    ``nouns`` is the material-noun vocabulary the caller may use (default: the whole knowledge base's names and
    aliases; evaluation passes the training vocabulary only), ``finish_lookup`` the finish words it may use.

    * colour: the longest colour-table phrase that is not a lone finish word ("dark", "pale"), unless it is a
      material noun in head position ("lustrous
      copper", "orange") or before an object word ("copper kettle"), or begins a material name ("olive oil",
      "copper patina") or is inside one ("red wine"); before another material ("gold paint") it names a colour;
    * noun: the longest known material-noun suffix ("cast iron"), else the rightmost known material noun
      anywhere ("copper kettle", "glass 108"), else the last word with a letter in it; colour- or finish-only
      prompts ("shiny red") describe paint;
    * modifiers: the other words, except object words after the material noun ("kettle" in "copper kettle"):
      only numbers and finish words there count; finishes: the known finishes among the modifiers.
    """
    vocab = knowledge.material_nouns() if nouns is None else nouns
    toks = [t for t in tokens(prompt) if t not in STOPWORDS] or tokens(prompt)
    cols = knowledge.colors()
    color: str | None = None
    used = [False] * len(toks)
    for n in (4, 3, 2, 1):
        if color:
            break
        for i in range(len(toks) - n + 1):
            phrase = " ".join(toks[i : i + n])
            if phrase in cols and not any(used[i : i + n]):
                if phrase in vocab and not any(t in vocab for t in toks[i + n :]):
                    continue
                if n == 1 and finish_lookup(phrase) is not None:
                    continue  # "dark", "pale", "light": a finish on the material, not the colour of that name
                if _in_material_name(toks, i, i + n, vocab):
                    continue  # part of a material name ("olive oil", "copper patina", "red wine"), not a colour
                color = phrase
                for j in range(i, i + n):
                    used[j] = True
                break
    rest = [t for j, t in enumerate(toks) if not used[j]] or ([] if color else toks)
    worded = [i for i, t in enumerate(rest) if any(c.isalpha() for c in t)]
    noun, mods = GENERIC_NOUN, list(rest)
    if worded:
        last = worded[-1]
        noun, mods = rest[last], rest[:last] + rest[last + 1 :]
    for end in range(len(rest), 0, -1):  # the suffix first, then further left
        k = next((k for k in range(min(4, end), 0, -1) if " ".join(rest[end - k : end]) in vocab), 0)
        if k:
            # words after the material noun name the object it is on ("copper kettle"), not the material:
            # only numbers and finish words there are modifiers ("oak 2x4", "canvas ... frosted finish")
            after = [t for t in rest[end:] if not t.isalpha() or finish_lookup(t) is not None]
            noun, mods = " ".join(rest[end - k : end]), rest[: end - k] + after
            break
    else:
        if worded and finish_lookup(noun) is not None:  # "shiny red", "polished": a finish, not a noun
            noun, mods = GENERIC_NOUN, list(rest)
    fins: list[Finish] = []
    for m in mods:
        f = finish_lookup(m)
        if f is not None and f not in fins:
            fins.append(f)
    return PromptParts(tuple(toks), color, tuple(fins), noun, tuple(mods))


def _in_material_name(toks: Sequence[str], start: int, end: int, vocab: frozenset[str]) -> bool:
    """Whether ``toks[start:end]`` lies inside a longer material name of up to 4 words."""
    for a in range(max(0, start - 3), start + 1):
        for b in range(end, min(len(toks), a + 4) + 1):
            if b - a > end - start and " ".join(toks[a:b]) in vocab:
                return True
    return False


MEMO_MAX = 100_000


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
    ) -> None:
        from .vectordb import open_db

        self.encoder = encoder
        self.db = db or open_db(self.encoder, chroma_url=chroma_url)
        self.entries = tuple(entries) if entries is not None else knowledge.index_entries()
        #: the material nouns this predictor may recognise in a prompt: its entries' names and aliases
        self.nouns = frozenset(n for e in self.entries for n in (e.name, *e.aliases))
        self.finish_lookup = finish_lookup
        self._memo: dict[str, MaterialPrediction] = {}

    def predict(self, prompts: Sequence[str]) -> list[MaterialPrediction]:
        return memoized(self._memo, [check_prompt(p) for p in prompts], self._predict)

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
    ) -> None:
        """``db``/``entries``/``finish_lookup`` restrict the knowledge (evaluation on held-out words)."""
        self._knowledge(encoder or default_encoder(), chroma_url, db, entries, finish_lookup)

    def _predict(self, clean: list[str]) -> list[MaterialPrediction]:
        parts = [parse_prompt(p, self.finish_lookup, self.nouns) for p in clean]
        if not parts:
            return []
        hits = self.db.query("materials", self.encoder.encode([p.noun for p in parts]), k=3)
        entries = self.entries
        out = []
        for prompt, part, h in zip(clean, parts, hits, strict=True):
            entry = entries[int(h[0].metadata["entry"])]
            params = compose(entry.params, part.color, part.finishes)
            explain: dict[str, Any] = {
                "noun_query": part.noun,
                "material": {
                    "name": entry.name,
                    "matched": h[0].document,
                    "similarity": round(h[0].similarity, 4),
                    "source": entry.source,
                },
                "alternatives": [{"matched": x.document, "similarity": round(x.similarity, 4)} for x in h[1:]],
                "color": {"name": part.color, "source": knowledge.color_sources()[part.color]} if part.color else None,
                "finishes": [f.word for f in part.finishes],
                "lobes": params.lobes(),
            }
            desc = [f"material {entry.name!r} (sim {h[0].similarity:.2f}, {entry.source})"]
            if part.color:
                desc.append(f"colour {part.color!r}")
            if part.finishes:
                desc.append("finishes " + ", ".join(f.word for f in part.finishes))
            out.append(MaterialPrediction(prompt, look_name(prompt), params, "retrieval: " + "; ".join(desc), explain))
        return out
