"""training/appearance_build.py: a lexicon name's look, value by value from the most specific source (issue 31)."""

from __future__ import annotations

from usd_text2mat.materials import knowledge
from usd_text2mat.training.appearance_build import Named, gloss_colour, gloss_finishes, look_of
from usd_text2mat.training.optics_build import Optics

KB = {e.name: e.params for e in knowledge.index_entries()}


def test_gloss_colours() -> None:
    assert gloss_colour("a green or blue mineral used as an ore of copper", plant=False) == "green"
    assert gloss_colour("an azure blue semiprecious stone", plant=False) == "azure blue"
    assert gloss_colour("tree native to Asia having reddish wood with a striped black grain", plant=True) == "reddish"
    # a plant's gloss colours its flowers and berries, not its wood; a later clause describes something else
    assert gloss_colour("any tree of the genus Ilex having red berries", plant=True) is None
    assert gloss_colour("a soft metal used for making white paint", plant=False) is None
    assert gloss_finishes("a glossy translucent resin; soft and light") == ("glossy", "translucent")


def _named(parent: str, **kw: object) -> Named:
    base = {"color": "", "color_source": "", "ior": "", "finishes": (), "gloss": "", "plant": False}
    return Named(KB[parent], **{**base, **kw})  # type: ignore[arg-type]


def test_sources_in_order() -> None:
    metal = Optics("x", "metal", (0.9, 0.8, 0.4), None, "refractiveindex.info main/Au/Rakic-BB (Rakic)", "Rakic")
    look = look_of(_named("metal", gloss="a soft silvery metal"), metal)
    assert look.f0 == (0.9, 0.8, 0.4) and look.color == "" and look.color_source.startswith("refractiveindex")
    glass = Optics("x", "dielectric", None, 1.768, "refractiveindex.info main/Al2O3/Malitson-o", "Malitson")
    look = look_of(_named("glass"), glass)
    assert look.ior == "1.768" and look.kind == "transparent" and look.color_source == "parent"
    look = look_of(_named("stone", own_colour="jade", gloss="a red mineral"), None)
    assert look.color == "jade" and look.color_source.startswith("colour table")
    look = look_of(_named("stone", gloss="a heavy reddish mineral"), None)
    assert look.color == "reddish" and look.color_source.startswith("WordNet gloss")
    look = look_of(_named("stone"), None)
    assert (look.color, look.ior, look.finishes) == ("", "", ()) and look.color_source == "parent"


def test_a_gloss_colour_never_changes_a_metal_s_kind() -> None:
    look = look_of(_named("metal", gloss="a dark brown metal"), None)
    assert look.color == "" and look.color_source.startswith("parent") and look.kind == "metal"
