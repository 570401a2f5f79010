"""Training and evaluation data for the learned model: prompts with (or without) target parameters.

* **Composed pairs** (semi-supervised, with targets): a knowledge-base noun, 0-2 finish adjectives and an
  optional colour word; the target is the noun's parameters edited by the finishes (the same rules the
  retrieval predictor applies), so every pair is traceable to a documented source.
* **Mined prompts** (unsupervised, text only): adjective + material-noun phrases mined with NLTK from
  public-domain novels and screened for concreteness (``knowledge/data/mined_prompts.tsv``, built by
  :mod:`usd_text2mat.training.knowledge_build`).
* **Split by word** (:func:`word_split`): train / validation / test. Validation and test nouns and finish
  synonyms (with their aliases, singulars and plurals) never occur in a training prompt or target;
  :func:`eval_samples` builds each held-out part's evaluation sets; :func:`leaks` is the leakage audit's check;
  :func:`split_manifest` is what ``models/split.json`` records.

Everything here is deterministic given the seed; :func:`data_hash` identifies a data set in model configs.
"""

from __future__ import annotations

import csv
import hashlib
import random
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from functools import cache

from ..core.params import MaterialParams
from ..materials import knowledge
from ..materials.finishes import FINISHES, Finish
from ..materials.limits import compose
from ..text.paragraph import singular

__all__ = [
    "SPLITS",
    "Sample",
    "WordSplit",
    "composed_samples",
    "data_hash",
    "eval_samples",
    "has_banned",
    "leaks",
    "mined_prompts",
    "noun_forms",
    "split_manifest",
    "word_split",
]

#: Colour words used when composing prompts (all present in the colour table).
PROMPT_COLORS = (
    "red", "green", "blue", "yellow", "orange", "purple", "pink", "brown", "black", "white", "grey", "beige",
    "cream", "navy", "teal", "maroon", "olive", "turquoise", "pale blue", "dark green", "light grey",
    "burgundy", "ivory", "charcoal", "tan", "mustard", "lavender", "mint green", "sky blue", "crimson",
)  # fmt: skip

#: Words are split three ways by a salted hash: train / validation (every choice is made on it) / test
#: (reported once per release). Percent of single-word nouns and of finish synonyms in each held-out part.
VALIDATION_NOUN_PERCENT = 12
TEST_NOUN_PERCENT = 12
#: A noun heading this many material names or more is a category word and always trains (see word_split).
CATEGORY_MIN_NAMES = 3
VALIDATION_SYNONYM_PERCENT = 20
TEST_SYNONYM_PERCENT = 20
#: Test words whatever their hash: the done-when prompt "lustrous copper" must use an unseen adjective.
ALWAYS_TEST = frozenset({"lustrous"})
SPLITS = ("validation", "test")


@dataclass(frozen=True, slots=True)
class Sample:
    """A prompt and, when known, its target parameters."""

    prompt: str
    params: MaterialParams | None
    noun: str = ""
    finishes: tuple[str, ...] = ()


@dataclass(frozen=True, slots=True)
class WordSplit:
    """Which nouns and adjective forms training may use; the validation and test words it never sees."""

    train_nouns: tuple[str, ...]
    validation_nouns: tuple[str, ...]
    test_nouns: tuple[str, ...]
    train_forms: dict[str, Finish]  # adjective form -> its finish
    validation_forms: dict[str, Finish]
    test_forms: dict[str, Finish]
    salt: str = ""

    @property
    def heldout_nouns(self) -> tuple[str, ...]:
        return self.validation_nouns + self.test_nouns

    @property
    def heldout_forms(self) -> dict[str, Finish]:
        return {**self.validation_forms, **self.test_forms}

    def nouns(self, part: str) -> tuple[str, ...]:
        return {"train": self.train_nouns, "validation": self.validation_nouns, "test": self.test_nouns}[part]

    def forms(self, part: str) -> dict[str, Finish]:
        return {"train": self.train_forms, "validation": self.validation_forms, "test": self.test_forms}[part]

    def words_heldout(self) -> frozenset[str]:
        """Every word or phrase training must never see: validation and test nouns and their aliases,
        adjective forms, and the singular and plural of each single word (see :func:`variants`)."""
        return self.part_words("validation") | self.part_words("test") | frozenset(ALWAYS_TEST)

    def part_words(self, part: str) -> frozenset[str]:
        entries = _entries()
        words: set[str] = set(self.forms(part))
        for n in self.nouns(part):
            words.add(n)
            words.update(entries[n].aliases)
        return frozenset(v for w in words for v in (variants(w) if " " not in w else {w}))


def variants(word: str) -> set[str]:
    """A word with its singular and plural forms ("knife" -> knife, knives, knifes)."""

    w = word.lower()
    out = {w, singular(w), w + "s", w + "es"}
    if w.endswith("y"):
        out.add(w[:-1] + "ies")
    if w.endswith(("f", "fe")):
        out.add(w.rstrip("e").rstrip("f") + "ves")
    return out


def _bucket(word: str, salt: str) -> int:
    return int(hashlib.sha256(f"{salt}:{word}".encode()).hexdigest()[:8], 16) % 100


def _entries() -> dict[str, knowledge.MaterialEntry]:
    return {e.name: e for e in knowledge.index_entries()}


def _part(word: str, salt: str, val: int, test: int) -> str:
    b = _bucket(word, salt)
    return "test" if b < test else "validation" if b < test + val else "train"


@cache
def word_split(salt: str = "split-v2") -> WordSplit:
    """The word split (deterministic): single-word nouns and finish synonyms into train / validation / test.

    Primary finish words (shiny, matte, metallic, ...) always stay in training. A noun whose name or alias
    contains a held-out word ("anodized red aluminum" when "aluminum" is held out) is not trained on, and a
    compound adjective holding a held-out form ("semi-gloss" holds "gloss") follows that form.
    """
    entries = _entries()
    # A noun that is the last word of several material names ("glass", "steel", "wood") is a category word the
    # vocabulary is composed from: holding it out would remove every compound with it, so it stays in training.
    heads: dict[str, int] = {}
    for n in entries:
        if " " in n:
            heads[n.split()[-1]] = heads.get(n.split()[-1], 0) + 1
    single = sorted(n for n in entries if " " not in n and "-" not in n and heads.get(n, 0) < CATEGORY_MIN_NAMES)
    parts: dict[str, list[str]] = {"validation": [], "test": []}
    for n in single:
        p = _part(n, salt, VALIDATION_NOUN_PERCENT, TEST_NOUN_PERCENT)
        if p != "train":
            parts[p].append(n)
    forms: dict[str, dict[str, Finish]] = {"train": {}, "validation": {}, "test": {}}
    for f in FINISHES:
        forms["train"][f.word] = f
        for syn in f.synonyms:
            p = "test" if syn in ALWAYS_TEST else _part(syn, salt, VALIDATION_SYNONYM_PERCENT, TEST_SYNONYM_PERCENT)
            forms[p][syn] = f
    for form in [w for w in forms["train"] if "-" in w]:
        for p in SPLITS:
            if set(form.split("-")) & set(forms[p]):
                forms[p][form] = forms["train"].pop(form)
                break
    held = WordSplit((), tuple(parts["validation"]), tuple(parts["test"]), {}, forms["validation"], forms["test"])
    # A training adjective that holds a held-out noun ("wax-like" when "wax" is held out) follows that noun.
    for form in [w for w in forms["train"] if "-" in w]:
        for p in SPLITS:
            if set(form.split("-")) & held.part_words(p):
                forms[p][form] = forms["train"].pop(form)
                break
    held = WordSplit((), tuple(parts["validation"]), tuple(parts["test"]), {}, forms["validation"], forms["test"])
    banned = held.words_heldout()
    train_nouns = tuple(sorted(n for n in entries if n not in held.heldout_nouns and not has_banned(n, banned)))
    return WordSplit(
        train_nouns, held.validation_nouns, held.test_nouns, forms["train"], forms["validation"], forms["test"], salt
    )


def noun_forms(entry: knowledge.MaterialEntry, banned: frozenset[str]) -> list[str]:
    """The entry's name and aliases that hold no banned (held-out) word or phrase."""
    return [f for f in (entry.name, *entry.aliases) if not has_banned(f, banned)]


def _target(entry: knowledge.MaterialEntry, color: str | None, fins: Sequence[Finish]) -> MaterialParams:
    return compose(entry.params, color, fins)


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
    colors = [c for c in PROMPT_COLORS if not has_banned(c, banned)]
    out: dict[str, Sample] = {}
    nouns = list(split.train_nouns)
    # Every noun alone first, then random compositions.
    for name in nouns:
        for form in noun_forms(entries[name], banned):
            out.setdefault(form, Sample(form, entries[name].params, name))
    tries = 0
    while len(out) < n and tries < n * 20:
        tries += 1
        entry = entries[rng.choice(nouns)]
        forms = noun_forms(entry, banned)
        if not forms:
            continue
        n_fin = rng.choices((0, 1, 2), weights=(1, 5, 3))[0]
        color = rng.choice(colors) if rng.random() < 0.3 else None
        s = _compose(rng, entry, rng.choice(forms), split.train_forms, n_fin, color)
        out.setdefault(s.prompt, s)
    return list(out.values())[:n]


def eval_samples(split: WordSplit | None = None, part: str = "validation", seed: int = 1) -> dict[str, list[Sample]]:
    """Evaluation sets of one held-out ``part`` ("validation" or "test"), targets built by the documented rules.

    * ``heldout_nouns``: that part's nouns, alone and with training adjectives;
    * ``heldout_adjectives``: training nouns with that part's adjective forms;
    * ``heldout_both``: that part's adjective + that part's noun.
    """
    if part not in SPLITS:
        raise ValueError(f"part {part!r}: expected one of {SPLITS}")
    split = split or word_split()
    entries = _entries()
    rng = random.Random(f"{seed}:{part}")
    nouns, forms = split.nouns(part), split.forms(part)
    sets: dict[str, list[Sample]] = {"heldout_nouns": [], "heldout_adjectives": [], "heldout_both": []}
    for name in nouns:
        e = entries[name]
        sets["heldout_nouns"].append(Sample(name, e.params, name))
        for word in rng.sample(sorted(split.train_forms), 6):
            sets["heldout_nouns"].append(
                Sample(f"{word} {name}", _target(e, None, [split.train_forms[word]]), name, (word,))
            )
        for word in rng.sample(sorted(forms), min(2, len(forms))):
            sets["heldout_both"].append(Sample(f"{word} {name}", _target(e, None, [forms[word]]), name, (word,)))
    train_nouns = [n for n in split.train_nouns if " " not in n]
    for word, f in sorted(forms.items()):
        for name in rng.sample(train_nouns, 4):
            e = entries[name]
            sets["heldout_adjectives"].append(Sample(f"{word} {name}", _target(e, None, [f]), name, (word,)))
    return sets


def has_banned(text: str, banned: frozenset[str]) -> bool:
    """Whether ``text`` holds a banned word or phrase (of up to four words; hyphens split words)."""
    words = text.lower().replace("-", " ").split()
    return any(" ".join(words[i : i + n]) in banned for n in range(1, 5) for i in range(len(words) - n + 1))


def leaks(split: WordSplit, texts: Iterable[str]) -> list[str]:
    """The texts that hold a held-out word or phrase (any validation/test noun, alias, adjective form, or the
    singular or plural of one): the leakage audit's check for prompts, store documents and vocabularies."""
    banned = split.words_heldout()
    return [t for t in texts if has_banned(t, banned)]


def split_manifest(split: WordSplit | None = None) -> dict[str, object]:
    """The split as written to ``models/split.json``: every word of each part and the knowledge data hash."""
    split = split or word_split()
    return {
        "salt": split.salt,
        "data_hash": data_hash([]),
        "train_nouns": list(split.train_nouns),
        "validation_nouns": list(split.validation_nouns),
        "test_nouns": list(split.test_nouns),
        "train_adjectives": sorted(split.train_forms),
        "validation_adjectives": sorted(split.validation_forms),
        "test_adjectives": sorted(split.test_forms),
    }


def mined_prompts(split: WordSplit | None = None) -> tuple[str, ...]:
    """Mined adjective+noun prompts without held-out words (unsupervised training text)."""
    banned = (split or word_split()).words_heldout()
    with knowledge.data_path("mined_prompts.tsv").open(encoding="utf-8", newline="") as fh:
        rows = [r["prompt"] for r in csv.DictReader(fh, delimiter="\t")]
    return tuple(p for p in rows if not has_banned(p, banned))


def data_hash(prompts: Sequence[str]) -> str:
    """Identity of a training set (recorded in the model's config.json)."""
    h = hashlib.sha256()
    for p in prompts:
        h.update(p.encode("utf-8") + b"\n")
    for name in (
        "materials.json",
        "colors.tsv",
        "mined_prompts.tsv",
        "lexicon.tsv",
        "colour_nouns.tsv",
        "objects.tsv",
        "translations.tsv",
    ):
        h.update(knowledge.data_path(name).read_bytes())
    return h.hexdigest()[:16]
