"""Every name looks like itself (issue 31): each lexicon name's own look with its sources, one kind per name
whatever the colour word, colour nouns read as colours only where they colour, objects read as what they are
usually made of. The tests read values, not wording."""

from __future__ import annotations

import pytest

from usd_text2mat.core.params import MaterialParams
from usd_text2mat.materials import knowledge
from usd_text2mat.materials.colour import luminance
from usd_text2mat.materials.lexicon import lexicon, reads_as_colour
from usd_text2mat.materials.limits import ALBEDO
from usd_text2mat.materials.substances import clear_liquids, non_metal_substances
from usd_text2mat.predictors.prompt import parse_prompt
from usd_text2mat.predictors.registry import predict
from usd_text2mat.predictors.retrieval import named_values

PREDICTORS = ["learned", "retrieval"]

ISSUE_ROWS = [
    "holly wood", "zebrawood", "padauk", "purpleheart", "malachite", "lapis lazuli", "cinnabar",
    "purple metallic paint", "orange metallic paint", "blued steel", "oil-blackened steel", "sapphire glass",
    "boron nitride", "tennis ball", "ash covered steel", "rust streaked chrome",
]  # fmt: skip


def hue(c: tuple[float, float, float]) -> str:
    """The dominant channel order, e.g. "rgb" for an orange-red (r > g > b)."""
    return "".join(k for _, k in sorted(zip(c, "rgb", strict=True), reverse=True))


@pytest.fixture(scope="module", params=PREDICTORS)
def rows(request: pytest.FixtureRequest) -> dict[str, MaterialParams]:
    return {p.prompt: p.params for p in predict(ISSUE_ROWS, predictor=request.param)}


def test_woods_have_their_own_colours(rows: dict[str, MaterialParams]) -> None:
    holly, zebra, padauk, purple = (rows[n].base_color for n in ("holly wood", "zebrawood", "padauk", "purpleheart"))
    assert luminance(holly) > 0.6  # near-white
    assert luminance(zebra) > 0.4 and zebra != padauk  # pale (its dark stripes are a texture)
    assert padauk[0] > 3 * padauk[1] > 3 * padauk[2] and hue(padauk) == "rgb"  # orange-red
    assert purple[2] > purple[1] and purple[0] > purple[1]  # purple: red and blue over green
    for n in ("holly wood", "zebrawood", "padauk", "purpleheart"):
        assert rows[n].kind == "dielectric" and rows[n].transmission_weight == 0.0


def test_minerals_have_their_own_colours(rows: dict[str, MaterialParams]) -> None:
    malachite, lapis, cinnabar = (rows[n].base_color for n in ("malachite", "lapis lazuli", "cinnabar"))
    assert malachite[1] > 2 * max(malachite[0], malachite[2])  # green
    assert lapis[2] > 2 * lapis[0] and lapis[2] > lapis[1]  # deep blue
    assert cinnabar[0] > 5 * max(cinnabar[1], cinnabar[2])  # vermilion
    assert all(rows[n].kind == "dielectric" for n in ("malachite", "lapis lazuli", "cinnabar"))


def test_metallic_paints_are_metallic_whatever_the_colour(rows: dict[str, MaterialParams]) -> None:
    purple, orange = rows["purple metallic paint"], rows["orange metallic paint"]
    assert purple.is_metal and orange.is_metal
    assert purple.coat_color[2] > purple.coat_color[1]  # the purple shows in the tinted coat over the flakes


def test_treated_steels_stay_dark_metals(rows: dict[str, MaterialParams]) -> None:
    for name in ("blued steel", "oil-blackened steel"):
        p = rows[name]
        assert p.is_metal and p.coat_weight >= 0.5, name  # a thin oxide film over the metal
        assert luminance(p.coat_color) < 0.06, name  # blue-black / black
    assert rows["blued steel"].coat_color[2] > 2 * rows["blued steel"].coat_color[0]


def test_crystals_and_ceramics_are_typed_from_their_source(rows: dict[str, MaterialParams]) -> None:
    sapphire = rows["sapphire glass"]
    assert sapphire.kind == "transparent" and abs(sapphire.specular_ior - 1.768) < 0.01  # refractiveindex.info
    assert min(sapphire.resolved_transmission_color) > 0.8  # clear, not blue
    bn = rows["boron nitride"]
    assert bn.kind == "dielectric" and luminance(bn.base_color) > 0.7 and 2.0 < bn.specular_ior < 2.2


def test_a_tennis_ball_is_yellow_green_felt(rows: dict[str, MaterialParams]) -> None:
    ball = rows["tennis ball"]
    assert ball.kind == "dielectric" and ball.fuzz_weight > 0.3 and ball.specular_roughness > 0.7
    assert ball.base_color[1] > ball.base_color[0] > ball.base_color[2]  # yellow-green


def test_colour_nouns_heading_a_phrase_keep_the_metal(rows: dict[str, MaterialParams]) -> None:
    assert rows["ash covered steel"].is_metal and rows["rust streaked chrome"].is_metal


COLOUR_WORDS = (
    "red orange yellow green blue purple pink brown black white grey navy olive lime salmon mint slate cream"
    + " plum rust ivory gold silver copper teal maroon beige turquoise lavender charcoal"
).split()


def test_kind_never_changes_with_the_colour_word() -> None:
    """Each knowledge-base material x 30 colour words: one kind (the rules' answer every predictor keeps)."""
    assert len(COLOUR_WORDS) == 30
    bad = []
    for e in knowledge.index_entries():
        plain = parse_prompt(e.name)
        kind = named_values(e.params, plain).kind
        for c in COLOUR_WORDS:
            part = parse_prompt(f"{c} {e.name}")
            got = named_values(e.params, part).kind
            if part.noun == e.name and got != kind:
                bad.append(f"{c} {e.name}: {got}, bare {kind}")
    assert bad == []


@pytest.mark.parametrize("predictor", PREDICTORS)
def test_kind_never_changes_with_the_colour_word_through_predict(predictor: str) -> None:
    names = ["steel", "gold", "cast iron", "glass", "water", "oak", "copper", "aluminum", "diamond", "rubber"]
    prompts = [f"{c} {n}" for n in names for c in COLOUR_WORDS[:12]]
    bare = {p.prompt: p.params.kind for p in predict(names, predictor=predictor)}
    got = predict(prompts, predictor=predictor)
    assert [p.params.kind for p in got] == [bare[n] for n in names for _ in COLOUR_WORDS[:12]]


def test_colour_nouns_are_colours_only_where_they_colour() -> None:
    assert parse_prompt("olive leather").color == "olive"
    assert parse_prompt("rust streaked chrome").color is None
    assert parse_prompt("ash covered steel").color is None
    assert parse_prompt("slate grey tile").color == "slate grey"
    assert reads_as_colour(["olive", "leather"], 0) and not reads_as_colour(["olive", "tree"], 0)
    assert not reads_as_colour(["salmon"], 0) and reads_as_colour(["red"], 0)  # a prim named "Salmon"


def test_every_look_value_has_a_source() -> None:
    """A name with its own value says where it comes from; one without keeps its parent's and says so."""
    lex = lexicon()
    for name, e in lex.entries.items():
        if e.role != "material":
            continue
        src = e.look
        assert (e.f0 is not None) == src.color.startswith("refractiveindex.info") or e.color is not None, name
        if e.color is None and e.f0 is None:
            assert src.color.startswith(("parent", "knowledge base")), name
        if e.f0 is not None:
            assert e.kind == "metal" and src.color.startswith("refractiveindex.info"), name
        if e.ior is not None:
            assert src.ior != "parent", name
    own = [e for e in set(lex.entries.values()) if e.role == "material" and e.color and "gloss" in e.look.color]
    assert len(own) >= 150  # WordNet glosses colour a share of the names (docs/lexicon.md gives the coverage)


def test_explain_names_each_value_s_source() -> None:
    p = predict(["sapphire glass"], predictor="retrieval")[0]
    assert p.explain is not None
    look = [w for w in p.explain.reading if w.role == "look"]
    assert look and "refractiveindex.info" in look[0].why and "IOR 1.768" in look[0].why  # 1.7681
    ball = predict(["a tennis ball"], predictor="retrieval")[0]
    assert [w.words for w in ball.explain.reading if w.role == "object"] == ["tennis ball"]


COMPOUNDS = ["zinc oxide", "titanium dioxide", "calcium fluoride", "magnesium fluoride", "titanium nitride",
             "silicon carbide", "zirconia", "cubic zirconia", "garnet", "peridot", "pink tourmaline", "jasper",
             "solder"]  # fmt: skip


@pytest.mark.parametrize("predictor", PREDICTORS)
def test_compounds_gems_and_alloys_are_typed_from_their_sources(predictor: str) -> None:
    """Compounds WordNet defines as a solid and the refractiveindex.info catalogue's compounds are names of their
    own, typed by their source, never by a nearest metal; a mineral WordNet defines as used as a gemstone is a
    transparent gem; an alloy whose name is also a verb is still the alloy."""
    rows = {p.prompt: p.params for p in predict(COMPOUNDS, predictor=predictor)}
    for white in ("zinc oxide", "titanium dioxide", "zirconia"):  # "a white powder used as a pigment"
        assert rows[white].kind == "dielectric" and luminance(rows[white].base_color) > 0.6, white
    assert abs(rows["titanium dioxide"].specular_ior - 2.61) < 0.05  # refractiveindex.info TiO2
    for clear in ("calcium fluoride", "magnesium fluoride"):  # measured clear crystals (k = 0 at 550 nm)
        assert rows[clear].kind == "transparent" and 1.35 < rows[clear].specular_ior < 1.45, clear
    assert rows["titanium nitride"].is_metal and hue(rows["titanium nitride"].base_color)[0] in "rg"  # gold-coloured
    sic = rows["silicon carbide"]  # "an extremely hard blue-black crystalline compound"
    assert sic.kind == "dielectric" and luminance(sic.base_color) < 0.1 and sic.specular_ior > 2.5
    assert rows["cubic zirconia"].kind == "transparent" and rows["cubic zirconia"].specular_ior > 2.1
    for gem in ("garnet", "peridot", "pink tourmaline"):
        assert rows[gem].kind == "transparent", gem
    assert rows["jasper"].kind == "dielectric"  # "an opaque form of quartz"
    assert rows["solder"].is_metal


CLARITY = ["agate", "carnelian", "rose quartz", "moonstone", "amethyst", "silicon nitride", "calcium fluoride",
           "chromium oxide", "red iron oxide", "metallic blue car paint", "light blue paint"]  # fmt: skip


@pytest.mark.parametrize("predictor", PREDICTORS)
def test_translucent_stones_compounds_and_metallic_paints(predictor: str) -> None:
    """A stone WordNet calls translucent or opaque (itself or up its hypernyms: agate is banded chalcedony, "a
    milky or greyish translucent to transparent quartz") is not clear; a catalogue oxide or nitride is a ceramic,
    a halide the clear crystal; a named metal followed by a compound word is that compound, a dielectric; a
    colour phrase led by "metallic" leaves a metallic paint."""
    rows = {p.prompt: p.params for p in predict(CLARITY, predictor=predictor)}
    for stone in ("agate", "carnelian", "rose quartz", "moonstone"):
        assert rows[stone].kind == "dielectric", stone
    assert rows["amethyst"].kind == "transparent"  # "a transparent purple variety of quartz"
    assert rows["silicon nitride"].kind == "dielectric" and rows["calcium fluoride"].kind == "transparent"
    for oxide in ("chromium oxide", "red iron oxide"):
        assert rows[oxide].kind == "dielectric" and rows[oxide].specular_ior <= 2.0, oxide
    red = rows["red iron oxide"].base_color
    assert red[0] > 5 * max(red[1], red[2])
    paint = rows["metallic blue car paint"]
    assert paint.is_metal and paint.coat_color[2] > 3 * paint.coat_color[0]  # blue over the flakes
    light = rows["light blue paint"]
    assert light.kind == "dielectric" and light.base_color[2] > light.base_color[0]


def test_gem_definitions() -> None:
    from usd_text2mat.training.lexicon_build import is_gem

    assert is_gem("any of a group of hard glassy minerals (silicates of various metals) used as gemstones")
    assert is_gem("a pale green variety of chrysolite; used as a gemstone")
    assert not is_gem("an opaque form of quartz; red or yellow or brown or dark green in color; used as a gemstone")
    assert not is_gem("a translucent mineral consisting of hydrated silica of variable color; used as gemstones")
    assert not is_gem("a blue to grey green mineral consisting of copper aluminum phosphate")


@pytest.mark.parametrize("predictor", PREDICTORS)
def test_treatments_written_apart_and_weathering_steel(predictor: str) -> None:
    """Two words that are one finish word ("sand blasted", "powder coated") read as it; weathering steel is the
    rust patina seen on it (its curated treatment), a dielectric."""
    names = ["sand blasted steel", "powder coated steel", "corten steel", "steel"]
    rows = {p.prompt: p.params for p in predict(names, predictor=predictor)}
    assert rows["sand blasted steel"].is_metal
    assert rows["sand blasted steel"].specular_roughness > rows["steel"].specular_roughness + 0.2
    assert rows["powder coated steel"].kind == "dielectric"
    corten = rows["corten steel"]
    assert corten.kind == "dielectric" and corten.base_color[0] > corten.base_color[2] * 1.5  # rust brown


@pytest.mark.parametrize("predictor", PREDICTORS)
def test_a_colour_no_metal_has_covers_the_metal(predictor: str) -> None:
    """A dark colour word on a metal is a film over the whole part (coat weight 1), so what shows is dark: black
    chrome, oil-rubbed bronze (its curated dark-brown film); the metal stays a metal."""
    rows = {p.prompt: p.params for p in predict(["black chrome", "oil rubbed bronze", "bronze"], predictor=predictor)}
    for name in ("black chrome", "oil rubbed bronze"):
        p = rows[name]
        assert p.is_metal and p.coat_weight == 1.0, name
        assert luminance(tuple(b * c for b, c in zip(p.base_color, p.coat_color, strict=True))) < 0.05, name
    rubbed = rows["oil rubbed bronze"].coat_color
    assert rubbed[0] > rubbed[2], "a brown film"


def test_wood_treatments_move_the_colour() -> None:
    """Fumed oak is darker than oak, limed oak paler and greyer, shou sugi ban (charred cedar) near black."""
    rows = {p.prompt: p.params for p in predict(["oak", "fumed oak", "limed oak", "shou sugi ban"])}
    oak = rows["oak"].base_color
    assert luminance(rows["fumed oak"].base_color) < 0.5 * luminance(oak)
    limed = rows["limed oak"].base_color
    assert luminance(limed) > luminance(oak) and max(limed) - min(limed) < max(oak) - min(oak)
    assert luminance(rows["shou sugi ban"].base_color) <= ALBEDO[0] + 1e-6  # as dark as a real surface is kept
    assert all(p.kind == "dielectric" for p in rows.values())


def test_unknown_substances_are_no_metal_and_oils_are_clear() -> None:
    """A word the knowledge does not know but WordNet files as a substance outside the metals is never made a
    metal by the learned model; an oil is a clear liquid."""
    assert {"nitrile", "kaolin", "molasses"} <= non_metal_substances()
    assert not {"iron", "steel", "solder"} & non_metal_substances()
    preds = predict(["blue nitrile", "kaolin", "molasses", "sunflower oil", "linseed oil"])
    for p in preds[:3]:
        assert not p.params.is_metal, p.prompt
    assert preds[0].explain.identity.substance
    for p in preds[3:]:
        assert p.params.kind == "transparent", p.prompt


def test_clear_liquids_are_transparent_and_clouded_ones_are_not() -> None:
    """A substance WordNet files as a liquid, whose definition names nothing that clouds it, is transparent
    through the learned model ("glycerol", "gin", "brewed tea"); milk, stout and ink are no clear liquids."""
    assert {"glycerol", "gin", "tea", "brine"} <= clear_liquids() <= non_metal_substances()
    assert not {"milk", "stout", "ink", "latte", "cholesterol"} & clear_liquids()
    for p in predict(["glycerol", "gin", "brewed tea"], predictor="learned"):
        assert p.params.kind == "transparent", p.prompt
        assert "clear liquid" in (p.explain.identity.substance or ""), p.prompt
    # defined as a liquid or a solution though filed elsewhere; and a liquid's surface is smooth: see-through
    assert {"toluene", "acetone", "benzene", "saline", "mouthwash"} <= clear_liquids()
    for p in predict(["toluene", "london dry gin", "sterile saline solution", "blue mouthwash"], predictor="learned"):
        assert p.params.is_see_through, (p.prompt, p.params.specular_roughness)


def test_an_element_defined_as_nonmetallic_is_no_metal() -> None:
    assert {"nitrogen", "oxygen", "sulfur", "carbon"} <= non_metal_substances()
    assert not predict(["liquid nitrogen"], predictor="learned")[0].params.is_metal


@pytest.mark.parametrize("predictor", PREDICTORS)
def test_named_alloys_and_metallic_minerals_are_metals(predictor: str) -> None:
    """Curated named alloys (Monel, vermeil, paktong as nickel silver, shakudo) and minerals Mindat gives a
    metallic lustre (pyrite, galena) are metals, tungsten carbide too (a curated row outranks the compound rule);
    pyrite is yellow, shakudo dark; hematite keeps its measured dielectric optics."""
    names = ["monel", "vermeil", "paktong", "shakudo", "pyrite", "galena", "tungsten carbide", "hematite"]
    rows = {p.prompt: p.params for p in predict(names, predictor=predictor)}
    for name in names[:-1]:
        assert rows[name].is_metal, name
    r, g, b = rows["pyrite"].base_color
    assert r > b * 2 and g > b * 1.5, "a brass-yellow metal"
    shakudo = rows["shakudo"]
    assert (
        luminance(tuple(x * c for x, c in zip(shakudo.base_color, shakudo.coat_color or (1, 1, 1), strict=True))) < 0.05
    )
    assert not rows["hematite"].is_metal


@pytest.mark.parametrize("predictor", PREDICTORS)
def test_metallised_and_japanned_hide_what_is_under_them(predictor: str) -> None:
    """Metallised film is an aluminium mirror whatever the film; japanned tin is a glossy black dielectric; a
    single letter after a number is a catalogue letter ("Pantone 485 C red" is red paint, no metal)."""
    rows = {p.prompt: p.params for p in predict(["metallised pet film", "metallized paper", "japanned tin",
                                                  "pantone 485 c red"], predictor=predictor)}  # fmt: skip
    for name in ("metallised pet film", "metallized paper"):
        p = rows[name]
        assert p.is_metal and p.transmission_weight == 0 and min(p.base_color) > 0.7, name
    japanned = rows["japanned tin"]
    assert japanned.kind == "dielectric" and luminance(japanned.base_color) < 0.05 and japanned.coat_weight == 1.0
    red = rows["pantone 485 c red"]
    assert not red.is_metal and red.base_color[0] > 5 * max(red.base_color[1:])


@pytest.mark.parametrize("predictor", PREDICTORS)
def test_alloy_designations_and_metal_effect_paints_are_metals(predictor: str) -> None:
    """An alloy in chemical notation is its base metal (Ti-6Al-4V titanium, AlSi10Mg aluminium, CuZn37 brass,
    X5CrNi18-10 stainless steel); a chrome- or metal-effect paint is a metal of that colour; "also" and "an
    effect" are words."""
    names = ["dmls ti-6al-4v", "slm alsi10mg", "cuzn37", "x5crni18-10 sheet", "chrome effect spray paint",
             "copper effect paint", "an effect"]  # fmt: skip
    rows = {p.prompt: p.params for p in predict(names, predictor=predictor)}
    for name in names[:-1]:
        assert rows[name].is_metal, name
    r, g, b = rows["copper effect paint"].base_color
    assert r > g > b, "a copper tint"
    assert not rows["an effect"].is_metal
    assert parse_prompt("dmls ti-6al-4v").noun == "titanium" and parse_prompt("cuzn37").noun == "brass"


@pytest.mark.parametrize("predictor", PREDICTORS)
def test_a_dark_metal_is_a_film_over_a_metal_never_a_dielectric(predictor: str) -> None:
    """Gunmetal's dark grey and a black metallic paint are no metal's F0: the colour is a film over aluminium,
    and the material stays a metal (as a colour word no metal has tints a coat); "silver metallic car paint" is
    silver, "gold-tone hardware" shows gold, "midnight blue metallic" is a metallic paint whatever the model says."""
    prompts = ["gunmetal", "metallic car paint", "silver metallic car paint", "gold-tone hardware"]
    prompts.append("midnight blue metallic")
    rows = {p.prompt: p.params for p in predict(prompts, predictor=predictor)}
    assert all(p.is_metal for p in rows.values()), {k: v.base_metalness for k, v in rows.items()}
    gun = rows["gunmetal"]
    assert gun.coat_weight == 1.0 and gun.coat_color is not None
    assert luminance(tuple(b * c for b, c in zip(gun.base_color, gun.coat_color, strict=True))) < 0.15  # dark grey
    assert luminance(rows["silver metallic car paint"].base_color) > 0.5
    gold = rows["gold-tone hardware"].base_color
    assert gold[0] > gold[2] + 0.2  # a gold tint
