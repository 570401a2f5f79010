"""The prompt's words as the parser reads them (predictors/prompt_words.py): hyphenated names, what follows
"with", other languages, numbers glued to a name, coats after a comma - seen through parse_prompt and predict."""

from __future__ import annotations

from usd_text2mat.predictors.prompt import parse_prompt
from usd_text2mat.predictors.prompt_words import named_in, tokens
from usd_text2mat.predictors.registry import predict


def test_tokens_fold_accents_and_keep_other_scripts() -> None:
    assert tokens("Lamé, Curaçao") == ["lame", "curacao"]
    assert tokens("زجاج") == ["زجاج"]
    assert named_in(["old", "cast", "iron"], frozenset({"cast iron"})) and not named_in(["old"], frozenset({"iron"}))


def test_words_of_another_language_read_as_the_english_word_they_mean() -> None:
    brass = parse_prompt("messing poliert")
    assert brass.noun == "brass" and [f.word for f in brass.finishes] == ["polished"]
    assert any(w.words == "messing" and w.role == "translated" and "deu-eng" in w.why for w in brass.reading)
    assert parse_prompt("latón pulido").noun == "brass"
    assert predict(["złoto"])[0].params.is_metal  # Polish gold; accents and letters like "ł" kept apart
    # the first material word: the name comes before what qualifies it ("huile" of "huilé", oiled, is not oil)
    assert parse_prompt("chêne massif huilé").noun == "oak"


def test_a_prompt_that_names_a_material_in_english_keeps_it() -> None:
    assert parse_prompt("aluminium moka pot").noun == "aluminium"  # "moka" is no material here
    assert parse_prompt("polished brass").reading == parse_prompt("polished brass").reading
    assert not any(w.role == "translated" for w in parse_prompt("terra cotta red wine").reading)


def test_a_material_name_with_a_number_glued_on_is_that_name() -> None:
    assert parse_prompt("wood049_1k-jpg").noun == "wood"
    assert parse_prompt("Marble006_4K-JPG").noun == "marble"
    assert parse_prompt("ti6al4v").noun == "titanium"  # an alloy designation stays one
    assert parse_prompt("4k-jpg").noun == "paint"  # a code is never the material's name
    assert not predict(["fabric045_4k-jpg"])[0].params.is_metal


def test_a_coat_after_a_comma_is_the_finish_of_the_material_before_it() -> None:
    ply = parse_prompt("birch plywood, clear lacquer")
    assert ply.noun != "lacquer" and "lacquered" in [f.word for f in ply.finishes]
    assert "clear" not in [f.word for f in ply.finishes]  # the coat is clear; the plywood is not
    p = predict(["birch plywood, clear lacquer"])[0].params
    assert not p.is_clear and p.coat_weight > 0.5
    assert "varnished" in [f.word for f in parse_prompt("white oak, clear matte conversion varnish").finishes]
    assert parse_prompt("lacquer").noun == "lacquer"  # no material before it: the lacquer itself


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


def test_a_catalogues_qualifiers_after_a_comma_qualify_the_name_before_it() -> None:
    assert parse_prompt("acetone, hplc grade").noun == "acetone"
    assert parse_prompt("glycerol, anhydrous").noun == "glycerol"
    assert parse_prompt("malachite, banded").name == "malachite"
    # a material named after the comma keeps its place: the reading is the one without the comma
    assert (
        parse_prompt("surfboard, pu foam and polyester resin").noun
        == parse_prompt("surfboard pu foam and polyester resin").noun
    )
