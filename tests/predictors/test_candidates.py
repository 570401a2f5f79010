"""Candidate looks for a prompt (predictors/candidates.py): the next-nearest material nouns, the chosen
predictor's own."""

from __future__ import annotations

from usd_text2mat.predictors.candidates import candidate_prompts
from usd_text2mat.predictors.registry import get_predictor


def test_variant_candidates_use_the_chosen_predictors_knowledge() -> None:
    got = candidate_prompts("worn oak", 3, "retrieval")
    assert got[0] == "worn oak" and len(got) == 3 and all(c.startswith("worn ") for c in got)
    pred = get_predictor("retrieval")
    names = {e.name for e in pred.entries}  # type: ignore[attr-defined]
    assert all(c.removeprefix("worn ") in names for c in got[1:])  # alternatives are that predictor's nouns
    assert candidate_prompts("worn oak", 1) == ["worn oak"]
