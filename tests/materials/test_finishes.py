"""Finishes that cover a metal with a dielectric film (materials/finish_table.py): cookware's non-stick and
seasoned coatings make the visible surface a dark dielectric; without them the metal shows."""

from __future__ import annotations

import pytest

from usd_text2mat.materials.finishes import finish_for
from usd_text2mat.predictors.registry import predict


@pytest.mark.parametrize("word", ["non-stick", "nonstick", "pre-seasoned", "preseasoned"])
def test_cookware_coatings_are_finish_words(word: str) -> None:
    f = finish_for(word)
    assert f is not None and ("set", 0.0) in f.edits["base_metalness"]


@pytest.mark.parametrize("name", ["learned", "retrieval"])
def test_a_coated_pan_is_a_dark_dielectric_and_a_bare_one_a_metal(name: str) -> None:
    bare, nonstick, seasoned = predict(
        ["cast iron skillet", "non-stick frying pan", "cast iron skillet pre-seasoned 10 inch"], predictor=name
    )
    assert bare.params.is_metal
    for p in (nonstick, seasoned):
        assert not p.params.is_metal and max(p.params.base_color) < 0.2, (name, p.prompt, p.params.base_color)
