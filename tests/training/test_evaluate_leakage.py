"""Leakage audit: no validation or test word - nor its singular, plural or alias - reaches training prompts,
training targets, the knowledge store evaluation queries, or any vocabulary the evaluated predictors consult.
Each check is shown to fail when one leak is injected."""

from __future__ import annotations

from dataclasses import replace

import pytest

from usd_text2mat.core.resources import MODELS_DIR
from usd_text2mat.materials import knowledge
from usd_text2mat.text.vectordb import documents
from usd_text2mat.training import dataset
from usd_text2mat.training.evaluate import knowledge_vocabulary


@pytest.fixture(scope="module")
def split() -> dataset.WordSplit:
    return dataset.word_split()


def _audit(
    split: dataset.WordSplit, samples: list[dataset.Sample], mined: list[str], entries: list[knowledge.MaterialEntry]
) -> list[str]:  # noqa: E501
    """Every place a held-out word was found (empty when clean)."""
    found = [f"prompt {p!r}" for p in dataset.leaks(split, [s.prompt for s in samples] + mined)]
    held = set(split.heldout_nouns)
    found += [f"target from {s.noun!r} ({s.prompt!r})" for s in samples if s.noun in held]
    banned = split.words_heldout()
    docs = documents(entries, exclude=banned)
    for collection, (texts, _) in docs.items():
        if collection != "colors":  # colour names are not material knowledge ("gold", "silver" stay colours)
            found += [f"store {collection}: {t!r}" for t in dataset.leaks(split, texts)]
    vocab = sorted({n for e in entries for n in (e.name, *e.aliases)})
    found += [f"vocabulary {w!r}" for w in dataset.leaks(split, vocab)]
    found += [f"finish form {w!r}" for w in split.train_forms if w in banned]
    return found


def test_no_heldout_word_reaches_training_or_the_evaluated_knowledge(split: dataset.WordSplit) -> None:
    samples = dataset.composed_samples(8000, seed=0, split=split)
    mined = list(dataset.mined_prompts(split))
    entries, _ = knowledge_vocabulary(split)
    assert _audit(split, samples, mined, entries) == []


@pytest.mark.parametrize("where", ["prompt", "plural", "alias", "target", "store", "vocabulary"])
def test_the_audit_catches_an_injected_leak(split: dataset.WordSplit, where: str) -> None:
    test_noun = split.test_nouns[0]
    entries, _ = knowledge_vocabulary(split)
    samples = dataset.composed_samples(200, seed=0, split=split)
    mined: list[str] = []
    full = {e.name: e for e in knowledge.index_entries()}
    if where == "prompt":
        samples.append(dataset.Sample(f"polished {test_noun}", None, entries[0].name))
    elif where == "plural":
        mined.append(f"old {dataset.variants(test_noun) - {test_noun}}".split("{")[0] + test_noun + "s")
    elif where == "alias":  # a training noun carrying a held-out word as an alias (snow -> 'ice' before)
        entries[0] = replace(entries[0], aliases=(*entries[0].aliases, test_noun))
    elif where == "target":
        samples.append(dataset.Sample("shiny thing", full[test_noun].params, test_noun))
    elif where == "store":
        entries.append(full[test_noun])
    else:
        entries[1] = replace(entries[1], name=f"{test_noun} blend")
    assert _audit(split, samples, mined, entries) != []


def test_shipped_models_record_this_split_and_knowledge(split: dataset.WordSplit) -> None:
    import json

    root = MODELS_DIR
    manifest = dataset.split_manifest(split)
    for name in ("default", "paper"):
        shipped = json.loads((root / name / "split.json").read_text())
        assert shipped == manifest, f"models/{name}/split.json is stale: retrain with usd-text2mat train"
        cfg = json.loads((root / name / "config.json").read_text())
        assert cfg["knowledge_hash"] == dataset.data_hash([])
        assert cfg["split"]["test_nouns"] == list(split.test_nouns)


def test_the_restricted_lexicon_names_no_heldout_word_or_material(split: dataset.WordSplit) -> None:
    """The lexicon a held-out evaluation reads with (training/evaluate.py) leads to training materials only,
    through names that hold no held-out word; the check fails when one leak is injected."""
    from usd_text2mat.materials.lexicon import Lexicon, LexiconEntry, lexicon

    banned = split.words_heldout()
    lex = lexicon().restricted(split.train_nouns, banned)
    assert lex.entries and all(e.material in split.train_nouns for e in lex.entries.values())
    assert dataset.leaks(split, sorted(lex.entries)) == []
    held = split.validation_nouns[0]
    injected = LexiconEntry(f"fancy {held}", held, None, "material", None, "dielectric", "test")
    leaky = Lexicon({**lex.entries, injected.name: injected})
    assert dataset.leaks(split, sorted(leaky.entries)) != []
    assert f"fancy {held}" not in leaky.restricted(split.train_nouns, banned).entries
