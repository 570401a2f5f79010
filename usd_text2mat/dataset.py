"""Training and evaluation data for the learned model: prompts with (or without) target parameters.

* **Composed pairs** (semi-supervised, with targets): a knowledge-base noun, 0-2 finish adjectives and an
  optional colour word; the target is the noun's parameters edited by the finishes (the same rules the
  retrieval predictor applies), so every pair is traceable to a documented source.
* **Mined prompts** (unsupervised, text only): adjective + material-noun phrases mined with NLTK from
  public-domain novels and screened for concreteness (``knowledge/data/mined_prompts.tsv``, built by
  :mod:`usd_text2mat.knowledge.build`).
* **Held-out split by word** (:func:`word_split`): some single-word nouns and some finish synonyms never
  occur in any training prompt; :func:`eval_samples` builds the held-out evaluation sets from them.

Everything here is deterministic given the seed; :func:`data_hash` identifies a data set in model configs.
"""

from __future__ import annotations

import csv
import hashlib
import random
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from functools import cache

from . import knowledge
from .finishes import FINISHES, Finish, apply_finishes
from .params import MaterialParams

__all__ = [
    "DIRECTION_TESTS",
    "Sample",
    "WordSplit",
    "composed_samples",
    "data_hash",
    "eval_samples",
    "mined_prompts",
    "word_split",
]

#: Colour words used when composing prompts (all present in the colour table).
PROMPT_COLORS = (
    "red", "green", "blue", "yellow", "orange", "purple", "pink", "brown", "black", "white", "grey", "beige",
    "cream", "navy", "teal", "maroon", "olive", "turquoise", "pale blue", "dark green", "light grey",
    "burgundy", "ivory", "charcoal", "tan", "mustard", "lavender", "mint green", "sky blue", "crimson",
)  # fmt: skip

#: Adjective-direction checks (issue: "shiny/polished/glossy give lower roughness than matte/rough/dull"...):
#: (name, adjectives that should raise, adjectives that should lower or a baseline of no adjective, field).
DIRECTION_TESTS: tuple[tuple[str, tuple[str, ...], tuple[str, ...], str], ...] = (
    ("smooth beats rough", ("matte", "rough", "dull"), ("shiny", "polished", "glossy"), "specular_roughness"),
    ("metallic raises metalness", ("metallic",), (), "base_metalness"),
    ("dark lowers albedo", (), ("dark",), "luminance"),
    ("transparent raises transmission", ("transparent",), (), "transmission_weight"),
    ("velvety raises fuzz", ("velvety",), (), "fuzz_weight"),
    ("lacquered raises coat", ("lacquered",), (), "coat_weight"),
    ("waxy raises subsurface", ("waxy",), (), "subsurface_weight"),
    ("brushed raises anisotropy", ("brushed",), (), "specular_roughness_anisotropy"),
)

HELDOUT_NOUN_PERCENT = 15
HELDOUT_SYNONYM_PERCENT = 40
#: Words held out whatever their hash: the done-when prompt "lustrous copper" must use an unseen adjective.
ALWAYS_HELDOUT = frozenset({"lustrous"})


@dataclass(frozen=True, slots=True)
class Sample:
    """A prompt and, when known, its target parameters."""

    prompt: str
    params: MaterialParams | None
    noun: str = ""
    finishes: tuple[str, ...] = ()


@dataclass(frozen=True, slots=True)
class WordSplit:
    """Which nouns and adjective forms training may use, and which are kept for evaluation."""

    train_nouns: tuple[str, ...]
    heldout_nouns: tuple[str, ...]
    train_forms: dict[str, Finish]  # adjective form -> its finish
    heldout_forms: dict[str, Finish]

    def words_heldout(self) -> frozenset[str]:
        return frozenset(self.heldout_nouns) | frozenset(self.heldout_forms) | ALWAYS_HELDOUT


def _bucket(word: str, salt: str) -> int:
    return int(hashlib.sha256(f"{salt}:{word}".encode()).hexdigest()[:8], 16) % 100


def _entries() -> dict[str, knowledge.MaterialEntry]:
    return {e.name: e for e in knowledge.index_entries()}


@cache
def word_split(salt: str = "split-v1") -> WordSplit:
    """The held-out split (deterministic): ~15% of single-word nouns, ~40% of finish synonyms.

    Primary finish words (shiny, matte, metallic, ...) always stay in training: the adjective-direction
    tests apply them to held-out nouns.
    """
    entries = _entries()
    single = sorted(n for n in entries if " " not in n and "-" not in n)
    held_nouns = tuple(n for n in single if _bucket(n, salt) < HELDOUT_NOUN_PERCENT)
    held_set = set(held_nouns)
    train_nouns = tuple(sorted(n for n in entries if n not in held_set and not (set(n.split()) & held_set)))
    train_forms: dict[str, Finish] = {}
    held_forms: dict[str, Finish] = {}
    for f in FINISHES:
        train_forms[f.word] = f
        for s in f.synonyms:
            (held_forms if _bucket(s, salt) < HELDOUT_SYNONYM_PERCENT else train_forms)[s] = f
    # A compound that contains a held-out word ("semi-gloss" holds "gloss") is held out too.
    for form in [w for w in train_forms if "-" in w and set(w.split("-")) & set(held_forms)]:
        held_forms[form] = train_forms.pop(form)
    return WordSplit(train_nouns, held_nouns, train_forms, held_forms)


def _forms(entry: knowledge.MaterialEntry, banned: frozenset[str]) -> list[str]:
    return [f for f in (entry.name, *entry.aliases) if not (set(f.replace("-", " ").split()) & banned)]


def _target(entry: knowledge.MaterialEntry, color: str | None, fins: Sequence[Finish]) -> MaterialParams:
    p = entry.params
    if color:
        p = p.with_(base_color=knowledge.colors()[color])
    return apply_finishes(p, list(fins))


def _compose(
    rng: random.Random,
    entry: knowledge.MaterialEntry,
    noun_form: str,
    forms: dict[str, Finish],
    n_fin: int,
    color: str | None,
) -> Sample:
    words = rng.sample(sorted(forms), n_fin) if n_fin else []
    fins: list[Finish] = []
    for w in words:
        if forms[w] not in fins:
            fins.append(forms[w])
    parts = words + ([color] if color else []) + [noun_form]
    prompt = " ".join(parts)
    if n_fin == 1 and not color and rng.random() < 0.15:
        prompt = f"{noun_form} with a {words[0]} finish"
    return Sample(prompt, _target(entry, color, fins), entry.name, tuple(words))


def composed_samples(n: int, seed: int = 0, split: WordSplit | None = None) -> list[Sample]:
    """``n`` distinct composed training prompts with targets, using only training words."""
    split = split or word_split()
    banned = split.words_heldout()
    entries = _entries()
    rng = random.Random(seed)
    colors = [c for c in PROMPT_COLORS if not (set(c.split()) & banned)]
    out: dict[str, Sample] = {}
    nouns = list(split.train_nouns)
    # Every noun alone first, then random compositions.
    for name in nouns:
        for form in _forms(entries[name], banned):
            out.setdefault(form, Sample(form, entries[name].params, name))
    tries = 0
    while len(out) < n and tries < n * 20:
        tries += 1
        entry = entries[rng.choice(nouns)]
        forms = _forms(entry, banned)
        if not forms:
            continue
        n_fin = rng.choices((0, 1, 2), weights=(1, 5, 3))[0]
        color = rng.choice(colors) if rng.random() < 0.3 else None
        s = _compose(rng, entry, rng.choice(forms), split.train_forms, n_fin, color)
        out.setdefault(s.prompt, s)
    return list(out.values())[:n]


def eval_samples(split: WordSplit | None = None, seed: int = 1) -> dict[str, list[Sample]]:
    """Held-out evaluation sets, each with targets built by the same documented rules.

    * ``heldout_nouns``: unseen nouns, alone and with training adjectives;
    * ``heldout_adjectives``: training nouns with unseen adjective forms;
    * ``heldout_both``: unseen adjective + unseen noun.
    """
    split = split or word_split()
    entries = _entries()
    rng = random.Random(seed)
    sets: dict[str, list[Sample]] = {"heldout_nouns": [], "heldout_adjectives": [], "heldout_both": []}
    for name in split.heldout_nouns:
        e = entries[name]
        sets["heldout_nouns"].append(Sample(name, e.params, name))
        for word in rng.sample(sorted(split.train_forms), 6):
            sets["heldout_nouns"].append(
                Sample(f"{word} {name}", _target(e, None, [split.train_forms[word]]), name, (word,))
            )
        for word in rng.sample(sorted(split.heldout_forms), 2):
            f = split.heldout_forms[word]
            sets["heldout_both"].append(Sample(f"{word} {name}", _target(e, None, [f]), name, (word,)))
    train_nouns = [n for n in split.train_nouns if " " not in n]
    for word, f in sorted(split.heldout_forms.items()):
        for name in rng.sample(train_nouns, 4):
            e = entries[name]
            sets["heldout_adjectives"].append(Sample(f"{word} {name}", _target(e, None, [f]), name, (word,)))
    return sets


def direction_prompts(nouns: Iterable[str]) -> list[tuple[str, str, str, str]]:
    """(test name, noun, prompt that should be higher, prompt that should be lower) for each noun and test."""
    out = []
    for noun in nouns:
        for name, raise_, lower, _field in DIRECTION_TESTS:
            highs = [f"{a} {noun}" for a in raise_] or [noun]
            lows = [f"{a} {noun}" for a in lower] or [noun]
            for hi in highs:
                for lo in lows:
                    out.append((name, noun, hi, lo))
    return out


def mined_prompts(split: WordSplit | None = None) -> tuple[str, ...]:
    """Mined adjective+noun prompts without held-out words (unsupervised training text)."""
    banned = (split or word_split()).words_heldout()
    with knowledge.data_path("mined_prompts.tsv").open(encoding="utf-8", newline="") as fh:
        rows = [r["prompt"] for r in csv.DictReader(fh, delimiter="\t")]
    return tuple(p for p in rows if not (set(p.split()) & banned))


def data_hash(prompts: Sequence[str]) -> str:
    """Identity of a training set (recorded in the model's config.json)."""
    h = hashlib.sha256()
    for p in prompts:
        h.update(p.encode("utf-8") + b"\n")
    for name in ("materials.json", "colors.tsv", "mined_prompts.tsv"):
        h.update(knowledge.data_path(name).read_bytes())
    return h.hexdigest()[:16]
