"""Training data: held-out words never reach training prompts; targets follow the documented rules."""

from __future__ import annotations

from usd_text2mat import dataset, knowledge
from usd_text2mat.finishes import apply_finishes


def _words(prompt: str) -> set[str]:
    return set(prompt.replace("-", " ").split()) | set(prompt.split())


def test_split_is_deterministic_and_disjoint() -> None:
    a, b = dataset.word_split(), dataset.word_split("split-v1")
    assert a.heldout_nouns == b.heldout_nouns
    assert 0.08 < len(a.heldout_nouns) / (len(a.heldout_nouns) + len(a.train_nouns)) < 0.2
    assert not set(a.heldout_nouns) & set(a.train_nouns)
    assert not set(a.heldout_forms) & set(a.train_forms)
    # Primary finish words stay in training (the direction tests use them on held-out nouns).
    for word in ("shiny", "matte", "metallic", "transparent", "velvety", "dark"):
        assert word in a.train_forms


def test_training_prompts_hold_no_heldout_word() -> None:
    split = dataset.word_split()
    banned = split.words_heldout()
    samples = dataset.composed_samples(3000, seed=3)
    assert len(samples) == 3000 and len({s.prompt for s in samples}) == 3000
    for s in samples:
        assert not (_words(s.prompt) & banned), s.prompt
    for p in dataset.mined_prompts():
        assert not (set(p.split()) & banned), p
    assert "lustrous" in banned


def test_composed_targets_follow_the_finish_rules() -> None:
    entries = {e.name: e for e in knowledge.index_entries()}
    split = dataset.word_split()
    for s in dataset.composed_samples(400, seed=5):
        if s.finishes and s.params is not None and len(s.prompt.split()) == len(s.finishes) + 1:
            fins = []
            for w in s.finishes:
                if split.train_forms[w] not in fins:
                    fins.append(split.train_forms[w])
            assert s.params == apply_finishes(entries[s.noun].params, fins), s.prompt


def test_eval_sets_use_heldout_words() -> None:
    split = dataset.word_split()
    sets = dataset.eval_samples(split)
    assert all(s.noun in split.heldout_nouns for s in sets["heldout_nouns"])
    assert all(s.finishes[0] in split.heldout_forms for s in sets["heldout_adjectives"])
    assert all(s.noun in split.heldout_nouns and s.finishes[0] in split.heldout_forms for s in sets["heldout_both"])
    assert min(len(v) for v in sets.values()) >= 40


def test_mined_prompts_are_concrete_material_phrases() -> None:
    mined = dataset.mined_prompts()
    assert len(mined) >= 200
    nouns = knowledge.material_nouns()
    assert all(p.split()[-1] in nouns for p in mined)
    assert dataset.data_hash(["a"]) != dataset.data_hash(["b"])
