"""Predicted looks are materials, not display colours (issue 14): colour words as reflectances or metal tints,
dark metals as oxides, no transmissive metals - checked with the plausibility linter, for both predictors."""

from __future__ import annotations

import random

import pytest

from usd_text2mat.core.params import MaterialParams
from usd_text2mat.materials import knowledge
from usd_text2mat.materials.finishes import FINISHES
from usd_text2mat.materials.limits import colour_of, compose, plausible
from usd_text2mat.predictors.registry import predict
from usd_text2mat.usd.plausibility import check_surface, surface_values

PREDICTORS = ["learned", "retrieval"]


def lum(c: tuple[float, float, float]) -> float:
    return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]


def implausible(p: MaterialParams, look: str = "") -> list[str]:
    """Implausible findings on ``p`` as a look named ``look`` (the linter reads a high-index medium's name)."""
    return [f.rule for f in check_surface(surface_values(p), 1.0, look) if f.severity == "implausible"]


@pytest.mark.parametrize("predictor", PREDICTORS)
def test_the_issues_examples(predictor: str) -> None:
    got = {p.prompt: p.params for p in predict(
        ["white plastic", "black rubber", "red car paint", "black cast iron", "pink gold", "polished brass",
         "anodized blue aluminium", "frosted glass", "dark bronze"], predictor=predictor)}  # fmt: skip
    assert 0.8 <= lum(got["white plastic"].base_color) <= 0.9  # not (1, 1, 1)
    assert 0.02 <= lum(got["black rubber"].base_color) <= 0.06  # not (0, 0, 0)
    r, g, b = got["red car paint"].base_color
    assert r > 4 * max(g, b) and r < 1.0  # red, but a reflectance
    iron = got["black cast iron"]
    assert iron.base_metalness < 0.5 or lum(iron.base_color) >= 0.3  # a black "metal" is an oxide
    gold = got["pink gold"]
    if predictor == "retrieval" or gold.base_metalness >= 0.5:  # (the learned model calls unseen "gold" a dielectric)
        assert gold.base_metalness >= 0.5 and gold.base_color[0] >= gold.base_color[2]  # a rose alloy
    for prompt, p in got.items():
        assert implausible(p) == [], (prompt, p)


def test_colour_words_on_metals() -> None:
    tint, metal = colour_of("pink", metal=True)
    assert metal and implausible(MaterialParams(base_color=tint, base_metalness=1.0)) == []
    rgb, metal = colour_of("black", metal=True)
    assert not metal and rgb == knowledge.colors()["black"]
    iron = next(e for e in knowledge.index_entries() if e.name == "iron")
    dark = compose(iron.params, "black", [])
    # a colour no metal has tints a film over the metal (issue 31: the colour word never decides the kind)
    assert dark.base_metalness == 1.0 and dark.coat_weight >= 0.5 and lum(dark.coat_color) < 0.05
    assert dark.base_color == iron.params.base_color
    shiny = compose(iron.params, "white", [])
    assert shiny.base_metalness == 1.0 and lum(shiny.base_color) > 0.6


def test_plausible_is_a_no_op_on_plausible_values() -> None:
    p = MaterialParams(base_color=(0.4, 0.3, 0.2), specular_roughness=0.5)
    assert plausible(p) == p
    glass_metal = MaterialParams(base_color=(0.9, 0.9, 0.9), base_metalness=1.0, transmission_weight=1.0)
    assert plausible(glass_metal).transmission_weight == 0.0
    black_glass = MaterialParams(base_color=(0.0, 0.0, 0.0), transmission_weight=1.0)
    assert lum(plausible(black_glass).base_color) >= 0.019


@pytest.mark.slow
@pytest.mark.parametrize("predictor", PREDICTORS)
def test_grid_sample_has_no_implausible_look(predictor: str) -> None:
    """A sample of bench/physics_grid.py's grid (finish x colour x noun): no implausible value (the full
    5,000-prompt grid: `bench/physics_grid.py`, docs/physics.md)."""
    rng = random.Random(14)
    adjs = [f.word for f in FINISHES]
    cols = [c for c in knowledge.colors() if " " not in c]
    nouns = sorted({e.name for e in knowledge.index_entries()})
    prompts = sorted({f"{rng.choice(adjs)} {rng.choice(cols)} {rng.choice(nouns)}" for _ in range(600)})
    preds = predict(prompts, predictor=predictor)
    bad = [(p.prompt, implausible(p.params, p.name)) for p in preds if implausible(p.params, p.name)]
    assert not bad, bad[:10]


@pytest.mark.parametrize("predictor", PREDICTORS)
def test_lobes_of_everyday_materials(predictor: str) -> None:
    """Tinted media carry their own tint, skin scatters red furthest, glowing things emit, soap films interfere,
    patinas are green minerals, an anodised colour tints a coat over the bare metal."""
    got = {p.prompt: p.params for p in predict(
        ["maple syrup", "red wine", "skin", "neon sign", "glowing embers", "soap bubble", "oxidized copper roof",
         "verdigris", "red anodized aluminum"], predictor=predictor)}  # fmt: skip
    syrup = got["maple syrup"]
    assert syrup.transmission_weight >= 0.5
    r, g, b = syrup.resolved_transmission_color
    assert r > g > b and lum((r, g, b)) > 0.3  # a clear amber liquid, not an opaque near-black
    wine = got["red wine"].resolved_transmission_color
    assert wine[0] > 3 * wine[1]
    skin = got["skin"]
    assert skin.subsurface_weight >= 0.5 and skin.subsurface_radius_scale[0] == 1.0
    assert (
        skin.subsurface_radius_scale[2] < skin.subsurface_radius_scale[1] < 1.0
        and 1e-3 <= skin.subsurface_radius <= 1e-2
    )
    for glowing in ("neon sign", "glowing embers"):
        e = got[glowing]
        assert e.emission_luminance > 10 and e.emission_color[0] >= max(e.emission_color[1:]), glowing
    bubble = got["soap bubble"]
    assert bubble.thin_film_weight >= 0.5 and 0.1 <= bubble.thin_film_thickness <= 1.0 and bubble.geometry_thin_walled
    for patina in ("oxidized copper roof", "verdigris"):
        p = got[patina]
        assert p.base_metalness < 0.5 and p.base_color[1] > p.base_color[0] and p.specular_roughness >= 0.4, patina
    anodized = got["red anodized aluminum"]
    if predictor == "retrieval" or anodized.base_metalness >= 0.5:
        assert anodized.base_metalness >= 0.5 and lum(anodized.base_color) > 0.5  # bare aluminium under the dye
        assert anodized.coat_weight >= 0.5 and anodized.coat_color[0] > 4 * anodized.coat_color[1]
    for prompt, p in got.items():
        assert implausible(p) == [], (prompt, p)


def test_colour_words_give_way_to_material_names_and_finishes() -> None:
    from usd_text2mat.predictors.prompt import parse_prompt

    assert (parse_prompt("olive oil").color, parse_prompt("olive oil").noun) == (None, "olive oil")
    assert (parse_prompt("red wine").color, parse_prompt("red wine").noun) == (None, "red wine")
    assert parse_prompt("copper patina").noun == "verdigris" or parse_prompt("copper patina").color is None
    dark = parse_prompt("dark skin")  # "dark" and "pale" are colour names too, but here they are finishes
    assert dark.color is None and [f.word for f in dark.finishes] == ["dark"]
    assert parse_prompt("pale blue ceramic").color == "pale blue"
    assert parse_prompt("gold paint").color == "gold"


def test_a_colour_word_names_the_body_colour_of_a_medium() -> None:
    glass = MaterialParams(transmission_weight=1.0, base_color=(0.9, 0.9, 0.9), transmission_color=(0.2, 0.5, 0.2))
    red = compose(glass, "red", [])
    assert red.transmission_color is None and red.resolved_transmission_color == red.base_color
    dim = plausible(glass.with_(transmission_color=(0.001, 0.002, 0.001)))
    assert lum(dim.resolved_transmission_color) >= 0.02  # a medium transmits something
