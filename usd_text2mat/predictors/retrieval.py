"""Prompt -> :class:`MaterialPrediction` by retrieval, and the prompt parser every predictor shares (the registry
of predictors by name is :mod:`.registry`).

:func:`parse_prompt` is the one prompt parser: training, retrieval, the learned model and evaluation all use it.

``retrieval`` (the paper's "database retrieval" baseline): the prompt's noun is embedded and its nearest
knowledge-base material fetched from Chroma; a colour phrase replaces ``base_color`` and the finishes edit the
result (:mod:`usd_text2mat.materials.finishes`).
"""

from __future__ import annotations

import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol

from ..core.errors import InputError
from ..core.names import look_name
from ..core.params import MaterialParams, MaterialPrediction
from ..materials import knowledge
from ..materials.finishes import Finish, finish_for
from ..materials.lexicon import CONDITIONS, FORMS, Lexicon, LexiconEntry, lexicon, neutral_words
from ..materials.limits import compose
from ..text.encode import TextEncoder, default_encoder

if TYPE_CHECKING:
    from ..text.vectordb import KnowledgeDB

__all__ = [
    "KnowledgePredictor",
    "Predictor",
    "PromptParts",
    "RetrievalPredictor",
    "WordReading",
    "check_prompt",
    "parse_prompt",
]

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
class WordReading:
    """How one word (or phrase) of a prompt was read: ``role`` is ``material``, ``colour``, ``pigment``,
    ``finish``, ``condition``, ``form``, ``modifier`` (an adjective the finish table lacks: the learned model
    reads it), ``object`` (what the material is on), ``neutral`` (never changes the material) or ``function``;
    ``why`` says what it did and where that comes from."""

    words: str
    role: str
    why: str

    def to_json_dict(self) -> dict[str, str]:
        return {"words": self.words, "role": self.role, "why": self.why}


@dataclass(frozen=True, slots=True)
class PromptParts:
    """A parsed prompt - the one parse that training, retrieval, the learned model and eval share.

    ``noun`` is the knowledge-base material to look up (a lexicon name resolves to its material: "zebrawood" ->
    "wood"); ``name`` the material name as written; ``named`` whether it is a known name (the knowledge base's or
    the lexicon's) rather than a guess at the last word; ``entry`` the lexicon row when the name came from it.
    ``modifiers`` are the words that modify it (finish adjectives and unknown adjectives such as "lustrous");
    ``finishes`` the known finishes among them; ``color`` a colour word of the colour table or None (written, or
    implied by the name: "pink gold"). ``text`` is what the learned model embeds: the prompt without its neutral
    words and the object it is on ("a 14k gold ring" -> "gold"). ``reading`` is every word's role, for
    ``--explain``.
    """

    tokens: tuple[str, ...]
    color: str | None
    finishes: tuple[Finish, ...]
    noun: str
    modifiers: tuple[str, ...] = ()
    name: str = ""
    named: bool = False
    entry: LexiconEntry | None = None
    text: str = ""
    reading: tuple[WordReading, ...] = ()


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
    prompt: str,
    finish_lookup: FinishLookup = finish_for,
    nouns: frozenset[str] | None = None,
    lex: Lexicon | None = None,
) -> PromptParts:
    """A prompt read identity first: neutral words dropped, the material's name read as a unit (longest known
    name wins), then the leftover words as colour, finishes, conditions, forms and other modifiers.

    ``nouns`` is the knowledge-base vocabulary the caller may use (default: every name and alias; evaluation
    passes the training vocabulary only) and ``lex`` the lexicon (default: the packaged one, restricted to
    ``nouns``' materials when ``nouns`` is given); ``finish_lookup`` the finish words it may use.

    * neutral: grades, alloy numbers, sizes, brands, quantities, containers and articles
      (:func:`usd_text2mat.materials.lexicon.neutral_words`) never change what the material is;
    * colour: the longest colour-table or pigment phrase that is not a lone finish word ("dark", "pale"), unless
      it is a material noun in head position ("lustrous copper", "orange") or before an object word ("copper
      kettle"), or lies inside a longer material name ("pink gold", "silver fir", "olive oil", "red wine");
      before another material ("gold paint") it names a colour;
    * material: the longest known name ending the prompt ("cast iron"), else the rightmost known name anywhere
      ("copper kettle", "glass 108"), else the last word with a letter in it; colour- or finish-only prompts
      ("shiny red") describe paint. "X-plated Y" shows X. A lexicon name takes its material's values and
      the colour it implies;
    * modifiers: the other words, except forms ("leaf", "veneer") and object words after the material noun
      ("kettle" in "copper kettle"): only finish words there count; finishes: the known finishes among them.
    """
    kb_vocab = knowledge.material_nouns() if nouns is None else nouns
    if lex is None:
        lex = lexicon() if nouns is None else lexicon().restricted(nouns)
    vocab = lex.vocabulary(kb_vocab)
    pigments = lex.pigments
    raw = tokens(prompt)
    reading: list[WordReading] = []
    protected = {
        j
        for n in (4, 3, 2)
        for i in range(len(raw) - n + 1)
        if " ".join(raw[i : i + n]) in vocab
        for j in range(i, i + n)
    }
    neutral = neutral_words(raw, protected)
    for i, why in sorted(neutral.items()):
        reading.append(WordReading(raw[i], "neutral", why))
    kept = [t for i, t in enumerate(raw) if i not in neutral] or raw
    toks = [t for t in kept if t not in STOPWORDS] or kept
    toks, plated = _plating(toks, vocab, finish_lookup, reading)
    cols = knowledge.colors()
    color: str | None = None
    used = [False] * len(toks)
    for n in (4, 3, 2, 1):
        if color:
            break
        # a plain colour word before a material name used as a colour ("copper blue paint" is blue)
        for i in sorted(range(len(toks) - n + 1), key=lambda i: " ".join(toks[i : i + n]) in vocab):
            phrase = " ".join(toks[i : i + n])
            if (phrase in cols or phrase in pigments) and not any(used[i : i + n]):
                if phrase in vocab and not any(t in vocab for t in toks[i + n :]):
                    continue
                if n == 1 and finish_lookup(phrase) is not None:
                    continue  # "dark", "pale", "light": a finish on the material, not the colour of that name
                if _in_material_name(toks, i, i + n, vocab):
                    continue  # part of a material name ("pink gold", "olive oil", "red wine"), not a colour
                if phrase in pigments and phrase not in cols:
                    color = pigments[phrase].color
                    reading.append(WordReading(phrase, "pigment", f"colour {color!r} ({pigments[phrase].source})"))
                else:
                    color = phrase
                    reading.append(WordReading(phrase, "colour", f"colour table: {knowledge.color_sources()[phrase]}"))
                for j in range(i, i + n):
                    used[j] = True
                break
    rest = [t for j, t in enumerate(toks) if not used[j]] or ([] if color else toks)
    worded = [i for i, t in enumerate(rest) if any(c.isalpha() for c in t)]
    noun, mods, after, named = GENERIC_NOUN, list(rest), [], False
    if worded:
        last = worded[-1]
        noun, mods = rest[last], rest[:last] + rest[last + 1 :]
    for end in range(len(rest), 0, -1):  # the suffix first, then further left
        k = next((k for k in range(min(4, end), 0, -1) if " ".join(rest[end - k : end]) in vocab), 0)
        if k:
            # words after the material noun name the object it is on ("copper kettle"), not the material:
            # only finish words there are modifiers ("canvas ... frosted finish")
            after = rest[end:]
            noun, named = " ".join(rest[end - k : end]), True
            mods = rest[: end - k] + [t for t in after if finish_lookup(t) is not None]
            break
    else:
        if worded and finish_lookup(noun) is not None:  # "shiny red", "polished": a finish, not a noun
            noun, mods = GENERIC_NOUN, list(rest)
    if color is None:  # a colour word left beside a longer name ("pink gold leaf": leaf of pink gold)
        left = [m for m in mods if m in cols and finish_lookup(m) is None and m not in vocab]
        if left:
            color = left[0]
            mods = [m for m in mods if m != color]
            reading.append(WordReading(color, "colour", f"colour table: {knowledge.color_sources()[color]}"))
    name, entry = noun, None
    if noun not in kb_vocab and noun in lex.entries:
        entry = lex.entries[noun]
        noun = entry.material
        if entry.color and color is None:
            color = entry.color
    if named or noun == GENERIC_NOUN:
        why = f"lexicon: {entry.source} -> values of {noun!r}" if entry else "knowledge-base material name"
        if noun == GENERIC_NOUN and not named:
            why = "no material named: colour and finish words describe paint"
        reading.append(WordReading(name, "material", why))
    else:
        reading.append(WordReading(name, "material", "not a known name: the nearest knowledge-base material"))
    if entry and entry.color and color == entry.color:
        reading.append(WordReading(name, "colour", f"colour {color!r} implied by the name"))
    for t in after:
        if t in FORMS:
            reading.append(WordReading(t, "form", "the form it comes in: does not change the look"))
        elif finish_lookup(t) is None:
            reading.append(WordReading(t, "object", "after the material: names the object it is on"))
    for t in plated:
        reading.append(WordReading(t, "object", "under the plating: not visible"))
    fins: list[Finish] = []
    kept_mods: list[str] = []
    for m in mods:
        f = finish_lookup(m)
        if f is not None:
            if f not in fins:
                fins.append(f)
            kept_mods.append(m)
            role = "condition" if m in CONDITIONS else "finish"
            reading.append(WordReading(m, role, f"finish {f.word!r}: {f.why}"))
        elif m in FORMS:
            reading.append(WordReading(m, "form", "the form it comes in: does not change the look"))
        elif m in CONDITIONS:
            reading.append(WordReading(m, "condition", "no documented edit for this condition: ignored"))
        else:
            kept_mods.append(m)
            reading.append(WordReading(m, "modifier", "not in the finish table: the learned model reads it"))
    # what the learned model embeds: the prompt without its neutral words and without the object the material is
    # on ("a 3 mm velvet panel" -> "velvet"); the prompt itself when it has neither
    dropped = {t for t in after if finish_lookup(t) is None}
    words = [t for t in kept if t not in dropped]
    text = " ".join(words) if len(words) < len(raw) else prompt
    return PromptParts(
        tuple(toks), color, tuple(fins), noun, tuple(kept_mods), name, named, entry, text, tuple(reading)
    )


def _plating(
    toks: list[str], vocab: frozenset[str], finish_lookup: FinishLookup, reading: list[WordReading]
) -> tuple[list[str], list[str]]:
    """ "gold-plated brass" / "gold plated brass": the plating metal is what shows; the words naming the
    material under it are dropped (returned second). A plating the finish table knows ("chrome-plated") stays a
    finish."""
    out: list[str] = []
    for t in toks:
        m = re.fullmatch(r"([^\W\d_]+)-plated", t)
        if m and finish_lookup(t) is None and m.group(1) in vocab:
            out += [m.group(1), "plated"]
        else:
            out.append(t)
    if "plated" not in out:
        return out, []
    j = out.index("plated")
    if j == 0 or out[j - 1] not in vocab:
        return out, []
    under = [t for t in out[j + 1 :] if t in vocab]
    reading.append(WordReading("plated", "form", f"plated with {out[j - 1]!r}: the plating is what shows"))
    return [t for t in out[:j]] + [t for t in out[j + 1 :] if t not in vocab], under


def _in_material_name(toks: Sequence[str], start: int, end: int, vocab: frozenset[str]) -> bool:
    """Whether ``toks[start:end]`` lies inside a longer material name of up to 4 words."""
    for a in range(max(0, start - 3), start + 1):
        for b in range(end, min(len(toks), a + 4) + 1):
            if b - a > end - start and " ".join(toks[a:b]) in vocab:
                return True
    return False


def named_values(base: MaterialParams, part: PromptParts) -> MaterialParams:
    """A material's values with a prompt's colour and finishes (:func:`usd_text2mat.materials.limits.compose`) and the
    IOR of the name when the lexicon gives one ("rutile", "moissanite")."""
    params = compose(base, part.color, part.finishes)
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
        from ..text.vectordb import open_db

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
        when the prompt names no known material."""
        if not part.named or part.noun not in self._by_name:
            return None
        key = (part.noun, part.color, tuple(f.word for f in part.finishes), part.entry.ior if part.entry else None)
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
            params = named_values(entry.params, part)
            explain: dict[str, Any] = {
                "reading": [w.to_json_dict() for w in part.reading],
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
