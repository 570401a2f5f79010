"""Where a colour word colours (predictors/colour_words.py, issue 31's third point): a colour noun alone, before
a word no table knows, last after a material and its product, and a material name after a tint word."""

from __future__ import annotations

import pytest

from usd_text2mat.materials import knowledge
from usd_text2mat.predictors.prompt import GENERIC_NOUN, parse_prompt
from usd_text2mat.predictors.registry import predict


@pytest.mark.parametrize(
    ("prompt", "color", "noun"),
    [
        ("aubergine", "aubergine", GENERIC_NOUN),  # alone: the colour of the thing it is named after
        ("matte lilac", "lilac", GENERIC_NOUN),  # with finish words only, still alone
        ("pistachio gelato", "pistachio", "gelato"),  # before a word no table knows
        ("nylon ripstop olive", "olive", "nylon"),  # last, after the material and the product
        ("chunky knit throw mustard", "mustard", "knit"),
        ("glass - tinted bronze", "bronze", "glass"),  # a metal's name after a tint word: the tint
    ],
)
def test_a_colour_noun_colours_where_a_catalogue_puts_a_colour(prompt: str, color: str, noun: str) -> None:
    p = parse_prompt(prompt)
    assert (p.color, p.noun) == (color, noun), prompt


@pytest.mark.parametrize(
    ("prompt", "noun"),
    [
        ("olive oil", "olive oil"),  # inside a longer name
        ("rust streaked chrome", "chrome"),  # heading a phrase before another word: the thing
        ("copper rust", "copper"),  # right after the material: the material's condition, no colour
        ("ash covered steel", "steel"),
        ("a pebble", "rock"),  # alone, but a thing whose material a table names
    ],
)
def test_a_colour_noun_elsewhere_is_the_thing(prompt: str, noun: str) -> None:
    p = parse_prompt(prompt)
    assert (p.color, p.noun) == (None, noun), prompt


def test_the_colour_noun_alone_is_its_colour_on_an_opaque_surface() -> None:
    """ "rust" alone was a learned-model metal; it is now the colour of rust, a dielectric, in both predictors."""
    for name in ("learned", "retrieval"):
        rust, aubergine = predict(["rust", "aubergine"], predictor=name)
        assert not rust.params.is_metal and rust.params.kind == "dielectric", name
        assert aubergine.params.base_color == pytest.approx(knowledge.colors()["aubergine"], abs=1e-4), name
        assert aubergine.explain is not None
        why = [w.why for w in aubergine.explain.reading if w.role == "colour"]
        assert why and "named after" in why[0]


def test_tinted_glass_stays_glass() -> None:
    tinted = predict(["glass - tinted bronze"])[0]
    assert tinted.params.kind == "transparent" and tinted.params.base_color[0] > tinted.params.base_color[2]
