"""evaluate() on a tiny split: numbers computed, shapes right, a known-bad predictor scores worse."""

from __future__ import annotations

from collections.abc import Sequence

import pytest

from usd_text2mat.core.params import MaterialParams, MaterialPrediction
from usd_text2mat.training import dataset
from usd_text2mat.training.evaluate import REPORTED_FIELDS, auc, evaluate, spearman


class Constant:
    """Predicts the same grey plastic-ish material for everything: what a broken model looks like."""

    name = "constant"

    def predict(self, prompts: Sequence[str]) -> list[MaterialPrediction]:
        return [MaterialPrediction(p, "X", MaterialParams(), "constant") for p in prompts]


@pytest.fixture(scope="module")
def tiny() -> dataset.WordSplit:
    full = dataset.word_split()
    val = tuple(full.validation_nouns[:4])
    forms = dict(sorted(full.validation_forms.items())[:3])
    return dataset.WordSplit(full.train_nouns, val, full.test_nouns[:2], full.train_forms, forms, {}, full.salt)


def test_evaluate_on_a_tiny_split(tiny: dataset.WordSplit) -> None:
    report = evaluate(models=("default",), part="validation", split=tiny, extra={"constant": Constant()})
    assert report.part == "validation" and report.split.nouns == list(tiny.validation_nouns)
    assert set(report.predictors) == {"retrieval", "learned:default", "constant"}
    for res in report.predictors.values():
        nouns = res["heldout_nouns"]
        assert nouns.n == 4 * 7  # each noun alone and with 6 training adjectives
        assert set(nouns.mae) == set(REPORTED_FIELDS) and all(v >= 0 for v in nouns.mae.values())
        assert res["heldout_adjectives"].n == 3 * 4 and res["heldout_both"].n == 4 * 2
        assert res["all"].n == 28 + 12 + 8
    bad = report.predictors["constant"]["heldout_nouns"].mae_learned_mean
    for good in ("retrieval", "learned:default"):
        assert report.predictors[good]["heldout_nouns"].mae_learned_mean < bad
    assert report.predictors["constant"]["heldout_nouns"].roughness_spearman is None  # no ranking at all
    doc = report.to_json_dict()  # the JSON `eval --json` writes keeps the documented paths
    assert doc["predictors"]["constant"]["heldout_nouns"]["mae_learned_mean"] == bad
    assert doc["predictors"]["retrieval"]["all"]["color_ciede2000_by_value"]["base_color"]["n"] == 28 + 12 + 8


def test_rank_metrics() -> None:
    assert auc([0.9, 0.8, 0.1, 0.2], [True, True, False, False]) == 1.0
    assert auc([0.1, 0.2, 0.9, 0.8], [True, True, False, False]) == 0.0
    assert auc([0.5, 0.5], [True, False]) == 0.5 and auc([1.0], [True]) is None
    assert spearman([1, 2, 3, 4], [10, 20, 30, 40]) == pytest.approx(1.0)
    assert spearman([1, 2, 3, 4], [4, 3, 2, 1]) == pytest.approx(-1.0)
    assert spearman([1, 1, 1], [1, 2, 3]) is None
