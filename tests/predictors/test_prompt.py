"""Two readings of the prompt parser (predictors/prompt.py): hyphenated colour and material names, and what
follows "with"."""

from __future__ import annotations

from usd_text2mat.predictors.prompt import parse_prompt
from usd_text2mat.predictors.registry import predict


def test_a_hyphenated_word_no_table_knows_is_read_apart_when_its_words_are_a_name() -> None:
    assert parse_prompt("off-white").color == parse_prompt("off white").color == "off white"
    assert parse_prompt("non-stick pan").finishes[0].word == "non-stick"  # a known hyphenated word stays whole
    assert parse_prompt("gold-plated brass").noun == "gold"  # a known hyphenated finish: the plating shows


def test_what_follows_with_is_a_part_when_both_sides_name_a_material() -> None:
    lamp = parse_prompt("brass table lamp with linen shade")
    assert lamp.noun == "brass"
    assert any(w.words == "with linen shade" and w.role == "object" for w in lamp.reading)
    assert predict(["brass table lamp with linen shade"])[0].params.is_metal
    # no material after "with": the whole prompt, its finish words included
    finished = parse_prompt("oak with a matte finish")
    assert finished.noun == "oak" and [f.word for f in finished.finishes] == ["matte"]
    assert parse_prompt("table with glass top").noun == "glass"  # no material before "with"
