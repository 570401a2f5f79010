"""The wording set and its scorer (usd_text2mat.training.wording; issue 21). Only the validation part is asserted here:
the test part is scored once per release, in docs/learned_model.md."""

from __future__ import annotations

from collections import Counter

from usd_text2mat.core.params import MaterialParams
from usd_text2mat.predictors.registry import get_predictor
from usd_text2mat.training import wording


def test_the_set_has_every_class_on_both_parts() -> None:
    rows = wording.rows()
    assert len(rows) >= 400
    per = Counter((r.cls, r.part) for r in rows)
    for cls in wording.CLASSES:
        assert per[(cls, "validation")] > 0 and per[(cls, "test")] > 0, cls
    assert {r.identity for r in rows} == {"metal", "dielectric", "transparent"}
    # one material is on one side only
    sides: dict[str, set[str]] = {}
    for r in rows:
        sides.setdefault(r.material, set()).add(r.part)
    assert all(len(s) == 1 for s in sides.values())


def test_a_predictor_that_ignores_the_words_fails() -> None:
    """A constant grey paint flips every metal and glass and misses the colour checks: the scorer can fail."""

    def constant(prompts: list[str]) -> list[MaterialParams]:
        return [MaterialParams() for _ in prompts]

    got = wording.score(constant, "validation")
    assert got["all"].flip_rate > 0.2 and got["all"].check_rate < 0.8
    assert got["neutral"].flips > 0 and got["colour_first"].failures


def test_the_default_predictor_keeps_identity_on_validation() -> None:
    """Done-when of issue 21 on the validation part: no neutral token flips identity, >= 95 % of checks hold."""
    got = wording.score(get_predictor("learned"), "validation")
    assert got["neutral"].flips == 0, got["neutral"].failures
    assert got["all"].check_rate >= 0.95, got["all"].failures
