"""materials/objects.py: objects named without a material word take what they are usually made of (issue 31)."""

from __future__ import annotations

from usd_text2mat.materials.objects import NEUTRAL, object_materials
from usd_text2mat.predictors.prompt import parse_prompt
from usd_text2mat.predictors.registry import predict


def test_objects_have_sourced_materials() -> None:
    table = object_materials()
    assert table["tennis ball"].material == "felt" and table["tennis ball"].source.startswith("curated")
    assert table["sneaker"].material == "canvas" and "canvas shoe" in table["sneaker"].source  # WordNet gloss
    assert table["chair"].material == "" and "WordNet 3.1 artifact" in table["chair"].source
    assert sum(bool(o.material) for o in table.values()) > 1000


def test_an_object_alone_reads_as_its_material() -> None:
    ball = parse_prompt("a tennis ball")
    assert (ball.noun, ball.named, ball.color) == ("felt", True, "yellow green")
    assert [w.role for w in ball.reading if w.words == "tennis ball"] == ["object"]
    assert parse_prompt("an old sneaker").noun == "canvas"
    doormat = parse_prompt("a doormat")
    assert (doormat.name, doormat.noun, doormat.color) == ("coir", "burlap", "tan")  # coir takes burlap's values
    assert parse_prompt("a chair").noun == NEUTRAL  # no source names one: a neutral dielectric
    assert parse_prompt("copper kettle").noun == "copper"  # a material word wins
    assert parse_prompt("lustrous mithril").named is False  # no object: the learned model reads it


def test_no_object_becomes_a_metal_by_an_embedding_accident() -> None:
    for p in predict(["a chair", "a doormat", "a tennis ball", "a sofa", "an old sneaker"], predictor="learned"):
        assert not p.params.is_metal, p.prompt


def test_an_object_whose_name_holds_a_material_word_is_its_own_material() -> None:
    """A coffee mug is stoneware (not coffee), a wine bottle green glass, a paper clip steel wire (curated rows
    with their sources); a material word before an object with no sourced material still names the material
    (a copper kettle), and a compound stays a compound (chromium oxide)."""
    assert parse_prompt("a coffee mug").noun == "stoneware"
    assert parse_prompt("a wine bottle").noun == "green glass"
    assert parse_prompt("paper clip").noun == "steel"
    assert parse_prompt("copper kettle").noun == "copper"
    for prompt, kind in (("a teaspoon", "metal"), ("a beer bottle", "transparent"), ("a windscreen", "transparent")):
        assert predict([prompt], predictor="retrieval")[0].params.kind == kind, prompt
    assert object_materials()["teaspoon"].source.startswith("curated")


def test_an_object_takes_its_genus_material_and_coins_are_objects() -> None:
    """An object with no material of its own takes the material of the hypernym its gloss names as its genus,
    up to two steps (saucepan -> pan: "a wide metal vessel"; stewpan -> saucepan -> pan), a curated row of the
    genus included (car window -> window: float glass), never a material the genus's gloss offers as one of
    several (teapot -> pot: "metal or earthenware cooking vessel" names none); WordNet's possessions are objects
    where a source names their material (a coin is metal - though "a coin" alone reads as the Colour
    thesaurus's colour name, as "a penny" does); a gloss clause ends at "where" (a boiler names no material: "a
    vessel where water is converted to steam"); laboratory glassware is borosilicate glass (ISO 1773, 3819)."""
    table = object_materials()
    assert table["saucepan"].material == "metal" and "saucepan is a pan" in table["saucepan"].source
    assert table["stewpan"].material == "metal" and "stewpan is a saucepan is a pan" in table["stewpan"].source
    assert table["car window"].material == "glass" and "curated" in table["car window"].source
    assert table["teapot"].material == ""
    assert table["coin"].material == "metal" and table["dime"].material == "metal"
    assert table["boiler"].material == ""
    assert table["statue"].material == ""  # "a work of plastic art" names no plastic
    assert table["erlenmeyer flask"].material == "borosilicate glass"
    for p in predict(["a saucepan", "a church bell", "a sewing needle", "a butter knife", "a dime"],
                     predictor="learned"):  # fmt: skip
        assert p.params.is_metal, p.prompt
    assert predict(["an erlenmeyer flask"], predictor="learned")[0].params.kind == "transparent"


def test_closed_compound_objects_and_cited_everyday_metal_objects() -> None:
    """A two-word object WordNet writes closed is found ("brass wood screw": woodscrew, "a metal screw"); a
    thimble, a slinky and a compact disc show metal (Britannica; US patent 2,415,012; IEC 60908's aluminium
    layer), an eyeglass lens is clear (ISO 14889)."""
    rows = {p.prompt: p.params for p in predict(["brass wood screw", "a thimble", "a slinky", "compact disc",
                                                  "an eyeglass lens"], predictor="learned")}  # fmt: skip
    for name in ("brass wood screw", "a thimble", "a slinky", "compact disc"):
        assert rows[name].is_metal, name
    assert rows["an eyeglass lens"].kind == "transparent"
    assert [w.role for w in parse_prompt("brass wood screw").reading if w.words == "wood screw"] == ["object"]


def test_a_gloss_that_calls_an_object_transparent_makes_it_see_through() -> None:
    """WordNet's own gloss of cellophane ("a transparent paperlike product") and of a lens: transparent; glosses
    that offer it as one of several or give it to a part do not count."""
    from usd_text2mat.training.relations_build import gloss_transparent

    assert gloss_transparent("a transparent bowl in which small fish are kept")
    assert gloss_transparent("wrapping consisting of a very thin transparent sheet of plastic")
    assert not gloss_transparent("a glass housing that is transparent or translucent")
    assert not gloss_transparent("a shallow box with a transparent front used to display small items")
    assert not gloss_transparent("a housing for a radar antenna; transparent to radio waves")
    table = object_materials()
    assert table["cellophane"].transparent and table["lens"].transparent and not table["chair"].transparent
    cellophane, chair = predict(["cellophane", "a chair"], predictor="retrieval")
    assert cellophane.params.kind == "transparent" and chair.params.kind != "transparent"


def test_a_natural_object_takes_the_material_its_gloss_opens_with() -> None:
    table = object_materials()
    assert table["pebble"].material == "rock" and table["iceberg"].material == "ice"
    assert parse_prompt("a pebble").noun == table["pebble"].material


def test_an_object_name_over_a_material_word_and_an_object_anywhere() -> None:
    """ "paper fastener" is an object (not paper), so the brass before it is the material; a prompt whose last word
    is no material reads the object before it ("cymbal brilliant finish": WordNet's brass cymbal); a material name
    that is itself two words stays that name ("window pane")."""
    assert parse_prompt("brass paper fastener").noun == "brass"
    assert parse_prompt("cymbal brilliant finish").noun == object_materials()["cymbal"].material
    assert parse_prompt("window pane").name == "window pane"
    fastener, cymbal = predict(["brass paper fastener", "cymbal brilliant finish"], predictor="retrieval")
    assert fastener.params.is_metal and cymbal.params.is_metal


def test_galvanised_is_a_zinc_coat_in_either_spelling() -> None:
    """ISO 1461 hot-dip galvanising: what shows is zinc, a metal, whatever is under it; British and American
    spellings of an -ise/-ize finish are one finish."""
    from usd_text2mat.materials.finishes import finish_for

    assert finish_for("galvanized") is finish_for("galvanised") is not None
    assert finish_for("anodised") is finish_for("anodized")
    assert finish_for("rise") is None and finish_for("size") is None
    can, trough = predict(["galvanised watering can", "galvanized water trough"], predictor="retrieval")
    assert can.params.is_metal and trough.params.is_metal
    zinc = predict(["zinc"], predictor="retrieval")[0].params.base_color
    assert max(abs(a - b) for a, b in zip(can.params.base_color, zinc, strict=True)) < 0.1
