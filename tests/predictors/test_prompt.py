"""Readings of the prompt parser (predictors/prompt.py) past the words: a metal's chemical compounds."""

from __future__ import annotations

from usd_text2mat.predictors.prompt import parse_prompt
from usd_text2mat.predictors.registry import predict


def test_a_metal_with_an_oxidation_state_and_a_compound_word_is_the_compound() -> None:
    assert parse_prompt("copper(ii) sulfate").name == "copper sulfate"
    assert not predict(["iron(iii) oxide"])[0].params.is_metal
    assert predict(["copper plate"])[0].params.is_metal  # "plate" is no compound
