"""Training data: held-out words never reach training prompts; targets follow the documented rules."""

from __future__ import annotations

from usd_text2mat.materials import knowledge
from usd_text2mat.materials.finishes import apply_finishes
from usd_text2mat.materials.limits import plausible
from usd_text2mat.training import dataset


def test_split_is_deterministic_and_three_way_disjoint() -> None:
    a, b = dataset.word_split(), dataset.word_split("split-v2")
    assert a.validation_nouns == b.validation_nouns and a.test_nouns == b.test_nouns
    parts = [set(a.train_nouns), set(a.validation_nouns), set(a.test_nouns)]
    assert not (parts[0] & parts[1] or parts[0] & parts[2] or parts[1] & parts[2])
    n = sum(len(p) for p in parts)
    assert 0.05 < len(a.validation_nouns) / n < 0.2 and 0.05 < len(a.test_nouns) / n < 0.2
    forms = [set(a.train_forms), set(a.validation_forms), set(a.test_forms)]
    assert not (forms[0] & forms[1] or forms[0] & forms[2] or forms[1] & forms[2])
    # Primary finish words stay in training; category words ("glass", "wood") too.
    for word in ("shiny", "matte", "metallic", "transparent", "velvety", "dark"):
        assert word in a.train_forms
    assert {"glass", "wood", "plastic"} <= set(a.train_nouns)
    assert "lustrous" in a.test_forms or "lustrous" in a.words_heldout()


def test_training_prompts_hold_no_heldout_word() -> None:
    split = dataset.word_split()
    samples = dataset.composed_samples(3000, seed=3)
    assert len(samples) == 3000 and len({s.prompt for s in samples}) == 3000
    assert dataset.leaks(split, [s.prompt for s in samples]) == []
    assert dataset.leaks(split, dataset.mined_prompts()) == []
    assert "lustrous" in split.words_heldout()


def test_composed_targets_follow_the_finish_rules() -> None:
    entries = {e.name: e for e in knowledge.index_entries()}
    split = dataset.word_split()
    for s in dataset.composed_samples(400, seed=5):
        if s.finishes and s.params is not None and len(s.prompt.split()) == len(s.finishes) + 1:
            fins = []
            for w in s.finishes:
                if split.train_forms[w] not in fins:
                    fins.append(split.train_forms[w])
            # the finish rules, then the physical limits (usd_text2mat/materials/limits.py) every predictor applies
            assert s.params == plausible(apply_finishes(entries[s.noun].params, fins)), s.prompt


def test_eval_sets_use_their_part_only() -> None:
    split = dataset.word_split()
    for part in ("validation", "test"):
        sets = dataset.eval_samples(split, part)
        nouns, forms = split.nouns(part), split.forms(part)
        assert all(s.noun in nouns for s in sets["heldout_nouns"])
        assert all(s.finishes[0] in forms for s in sets["heldout_adjectives"])
        assert all(s.noun in nouns and s.finishes[0] in forms for s in sets["heldout_both"])
        assert min(len(v) for v in sets.values()) >= 30


def test_mined_prompts_are_concrete_material_phrases() -> None:
    mined = dataset.mined_prompts()
    assert len(mined) >= 200
    nouns = knowledge.material_nouns()
    assert all(p.split()[-1] in nouns for p in mined)
    assert dataset.data_hash(["a"]) != dataset.data_hash(["b"])
