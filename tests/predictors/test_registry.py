from __future__ import annotations

import pytest

from usd_text2mat.core.errors import InputError
from usd_text2mat.materials import knowledge
from usd_text2mat.predictors.prompt import parse_prompt
from usd_text2mat.predictors.registry import predict


def one(prompt: str):  # type: ignore[no-untyped-def]
    return predict([prompt])[0]


def test_done_when_values() -> None:
    brass, plastic, glass = predict(["polished brass", "dull plastic", "frosted glass"])
    assert brass.params.base_metalness >= 0.9 and brass.params.specular_roughness <= 0.35
    assert plastic.params.base_metalness <= 0.1 and plastic.params.specular_roughness >= 0.4
    assert glass.params.transmission_weight >= 0.8 and 1.4 <= glass.params.specular_ior <= 1.6
    assert brass.name == "Polished_Brass" and brass.source.startswith("learned")


def test_parse_colour_finish_noun() -> None:
    p = parse_prompt("glossy pale blue ceramic")
    assert p.color == "pale blue" and [f.word for f in p.finishes] == ["glossy"] and p.noun == "ceramic"
    assert parse_prompt("lustrous copper").color is None  # head noun stays the material
    assert parse_prompt("gold paint").color == "gold"
    assert parse_prompt("shiny red").noun == "paint"


@pytest.mark.parametrize(
    ("prompt", "noun"),
    [
        ("red wool coat", "wool"),  # not car paint through a 'coat' tag
        ("audio speaker grille", "paint"),  # an object with no sourced material: the neutral dielectric, not brick
        ("grey slate", "slate"),  # 'grey' is a colour, not gray card
        ("worn leather armchair", "leather"),
        ("terracotta pot", "terracotta"),
        ("snow globe", "glass"),  # an object whose name holds a material word: a cited row (a glass sphere)
        ("black rubber tyre", "tyre"),  # a name of the tire material (a spelling variant)
        ("clear plexi sheet", "plexi"),  # a trade name of acrylic plastic
        ("frosted glass vase", "frosted glass"),
        ("milk jug", "milk"),
    ],
)
def test_everyday_prompts_find_their_noun(prompt: str, noun: str) -> None:
    assert parse_prompt(prompt).noun == noun


def test_aliases_are_names_not_tags() -> None:
    aliases = {a for e in knowledge.index_entries() for a in e.aliases}
    assert not aliases & {"coat", "audio", "acoustics", "sss", "pet", "grey", "gem", "clay", "rubber", "ice"}
    assert {"aluminium", "tyre", "plexi", "chrome"} <= aliases


def test_colour_word_sets_base_color() -> None:
    red = one("red ceramic")
    r, g, b = red.params.base_color
    assert r > 0.5 and r > 8 * max(g, b) and r < 1.0  # red, as a surface reflects it (no 1.0 channel)


def test_adjective_directions_on_one_noun() -> None:
    rough = {w: one(f"{w} oak").params.specular_roughness for w in ["polished", "glossy", "matte", "rough"]}
    assert max(rough["polished"], rough["glossy"]) < min(rough["matte"], rough["rough"])
    assert one("dark oak").params.base_color[0] < one("oak").params.base_color[0]


def test_explain_lists_sources() -> None:
    e = predict(["brushed steel"], predictor="retrieval")[0].explain
    assert e is not None and e.material.matched == "steel" and e.finishes == ("brushed",)
    assert e.predictor == "retrieval" and "'steel'" in e.values_from and e.base_color == e.specular_ior


@pytest.mark.parametrize("bad", ["", "   ", "!!!", "?" * 5])
def test_bad_prompts(bad: str) -> None:
    with pytest.raises(InputError):
        predict([bad])


def test_unicode_and_emoji_do_not_crash() -> None:
    p = one("שולחן oak 🙂 table")
    assert p.name.isascii() and p.params is not None


@pytest.mark.parametrize(
    ("prompt", "noun", "mods"),
    [
        ("lustrous copper", "copper", ["lustrous"]),  # an unknown adjective stays a modifier
        ("brushed stainless steel", "stainless steel", ["brushed"]),  # the longest known suffix
        ("oak 2x4", "oak", []),  # a known noun left of a number: sizes and grades are neutral
        ("frosted glass 108", "frosted glass", []),
        ("polished zorbanite", "zorbanite", ["polished"]),  # unknown noun: the last word
        ("polished zorbanite 7", "zorbanite", ["polished"]),  # ... with a letter in it
        ("copper kettle", "copper", []),  # the object a material is on is no modifier of the material
        ("worn leather armchair", "leather", ["worn"]),
        ("canvas with a frosted finish", "canvas", ["frosted"]),  # a finish word after the noun still counts
    ],
)
def test_parse_prompt_noun(prompt: str, noun: str, mods: list[str]) -> None:
    got = parse_prompt(prompt)
    assert (got.noun, list(got.modifiers)) == (noun, mods)


def test_a_trailing_number_does_not_become_the_material() -> None:
    glass = one("frosted glass 108")
    assert "glass" in glass.explain.noun_query and glass.params.transmission_weight >= 0.8


@pytest.mark.parametrize(
    ("prompt", "material", "color"),
    [
        ("copper kettle", "copper", None),  # a material word before an object word is the material
        ("silver spoon", "silver", None),
        ("gold paint", "paint", "gold"),  # ... before another material it is a colour
        ("red kettle", "metal", "red"),  # an object alone: what it is made of (WordNet: "a metal pot")
    ],
)
def test_material_word_or_colour(prompt: str, material: str, color: str | None) -> None:
    got = parse_prompt(prompt)
    assert (got.noun, got.color) == (material, color)


def test_copper_kettle_is_copper() -> None:
    kettle = one("copper kettle")
    assert kettle.params.base_metalness >= 0.9 and kettle.explain.noun_query == "copper"


def test_accents_are_folded_but_other_scripts_kept() -> None:
    """The tables are written without accents: "wengé", "curaçao", "lamé" read as "wenge", "curacao", "lame"."""
    from usd_text2mat.predictors.prompt import tokens

    assert tokens("Wengé Curaçao LAMÉ crème-brûlée") == ["wenge", "curacao", "lame", "creme-brulee"]
    assert tokens("زجاج 硝子") == ["زجاج", "硝子"]


def test_a_library_category_label_is_no_colour_and_satin_after_a_metal_is_its_finish() -> None:
    """Material libraries name a category first ("metal copper", "m_metal_copper", "wood oak"): a colour noun
    before a name of the category it names is a label, not a colour; before another material it still colours it.
    A finish word that is also a material (satin) after a material name is that material's finish."""
    from usd_text2mat.materials.lexicon import category

    assert category("copper") == "metal" and category("oak") == "wood"
    for prompt, name in (("m_metal_copper", "copper"), ("metal copper", "copper"), ("wood oak", "oak")):
        pp = parse_prompt(prompt)
        assert (pp.name, pp.color) == (name, None), prompt
    assert parse_prompt("steel grey paint").color == "steel grey"
    assert parse_prompt("olive leather").color == "olive"
    for prompt, name in (("brass satin finish", "brass"), ("chrome satin", "chrome"), ("satin dress", "satin")):
        pp = parse_prompt(prompt)
        assert pp.name == name, prompt
        assert ("satin" in [f.word for f in pp.finishes]) == (name != "satin"), prompt
    copper, brass = predict(["m_metal_copper", "brass satin finish"], predictor="retrieval")
    assert copper.params.is_metal and brass.params.is_metal
