from __future__ import annotations

import pytest

from usd_text2mat.core.params import MaterialParams
from usd_text2mat.materials import knowledge
from usd_text2mat.materials.finishes import FINISHES, apply_finishes, finish_for


def test_all_physicallybased_rows_and_presets_present() -> None:
    rows = knowledge.material_entries()
    sources = [r.source for r in rows]
    assert sum(s.startswith("physicallybased.info") for s in sources) == 110
    assert sum(s.startswith("OpenPBR examples") for s in sources) >= 70
    assert sum(s.startswith("MaterialX examples") for s in sources) >= 20
    assert all(r.source and r.license for r in rows)


def test_at_least_150_distinct_nouns_across_families() -> None:
    nouns = {e.name for e in knowledge.index_entries()}
    assert len(nouns) >= 150
    for noun in [
        "oak",
        "walnut",
        "velvet",
        "denim",
        "abs",
        "rubber",
        "kraft paper",
        "porcelain",
        "granite",
        "bread",
        "cheese",
        "cast iron",
        "glass",
        "copper",
        "brass",
        "stainless steel",
    ]:
        assert noun in nouns, noun


def test_index_prefers_measured_rows() -> None:
    by = {e.name: e for e in knowledge.index_entries()}
    assert by["brass"].source.startswith("physicallybased.info")
    assert by["brass"].params.base_metalness == 1.0


def test_colors_have_xkcd_css4_nbs_and_are_linear() -> None:
    cols = knowledge.colors()
    src = knowledge.color_sources()
    assert len(cols) > 1000
    assert {"XKCD colour survey", "CSS Color Module 4 named colours", "NBS-ISCC colour names"} <= set(src.values())
    shown = knowledge.display_colors()
    # sRGB 0.5 grey (#808080) is 0.216 in linear light (CSS alone names "gray")
    assert abs(shown["gray"][0] - 0.2159) < 1e-3 and src["gray"] == "CSS Color Module 4 named colours"
    # a name several lists give is their consensus: "red" is the median of four lists, not CSS's (1, 0, 0)
    assert src["red"].startswith("consensus of 4 lists") and shown["red"][0] < 1.0


def test_colour_names_are_surface_reflectances() -> None:
    """White is no 1.0 and black no 0.0: every colour name maps into real surfaces' albedo range."""
    from usd_text2mat.usd.plausibility import SurfaceValues, check_surface

    cols = knowledge.colors()
    lum = {n: 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2] for n, c in cols.items()}
    assert 0.85 <= lum["white"] <= 0.90 and 0.029 <= lum["black"] <= 0.031
    assert min(lum.values()) >= 0.029 and max(lum.values()) <= 0.901
    bad = [n for n, c in cols.items() if check_surface(SurfaceValues(base_color=c, specular_roughness=0.4))]
    assert not bad, bad[:10]


def test_metal_tints_stay_on_measured_metal_colours() -> None:
    from usd_text2mat.usd.plausibility import SurfaceValues, check_surface

    tints = knowledge.metal_tints()
    assert "black" not in tints and "navy" not in tints  # dark colours cannot tint a bare metal
    assert {"pink", "gold", "white", "ivory"} <= set(tints)
    bad = [n for n, c in tints.items() if check_surface(SurfaceValues(base_color=c, base_metalness=1.0))]
    assert not bad, bad[:10]


def test_pale_blue_is_the_lists_consensus_not_xkcd_cyan() -> None:
    colour = pytest.importorskip("colour")
    import numpy as np

    def hue(rgb: tuple[float, float, float]) -> float:
        xyz = colour.RGB_to_XYZ(np.asarray(rgb), colour.RGB_COLOURSPACES["sRGB"], apply_cctf_decoding=False)
        lab = colour.XYZ_to_Lab(xyz)
        return float(np.degrees(np.arctan2(lab[2], lab[1])) % 360)

    xkcd_cyan = (0.630, 0.991, 0.991)  # #d0fefe, XKCD's "pale blue": hue ~196 in CIELAB
    assert hue(knowledge.display_colors()["pale blue"]) > hue(xkcd_cyan) + 20


def test_ior_table() -> None:
    t = knowledge.ior_table()
    assert abs(t["water"] - 1.333) < 1e-3 and abs(t["diamond"] - 2.419) < 1e-3


def test_forty_finishes_including_paper_top_ten() -> None:
    words = {f.word for f in FINISHES}
    assert len(words) >= 40
    top10 = {"metallic", "shiny", "smooth", "polished", "rough", "matte", "reflective", "glossy", "dull", "dark"}
    others = {
        "brushed",
        "worn",
        "weathered",
        "lacquered",
        "varnished",
        "frosted",
        "satin",
        "velvety",
        "waxy",
        "translucent",
        "transparent",
        "clear",
        "oxidised",
        "scratched",
        "sandblasted",
        "hammered",
        "painted",
        "pale",
        "light",
    }
    assert top10 | others <= words
    assert all(f.why for f in FINISHES)


def test_finish_directions() -> None:
    base = MaterialParams(specular_roughness=0.5, base_color=(0.5, 0.3, 0.2))
    assert apply_finishes(base, [finish_for("polished")]).specular_roughness < 0.5  # type: ignore[list-item]
    assert apply_finishes(base, [finish_for("matte")]).specular_roughness > 0.5  # type: ignore[list-item]
    assert apply_finishes(base, [finish_for("metallic")]).base_metalness > 0.8  # type: ignore[list-item]
    dark = apply_finishes(base, [finish_for("dark")])  # type: ignore[list-item]
    assert sum(dark.base_color) < sum(base.base_color)
    assert apply_finishes(base, [finish_for("transparent")]).transmission_weight > 0.8  # type: ignore[list-item]
    assert apply_finishes(base, [finish_for("velvety")]).fuzz_weight > 0.7  # type: ignore[list-item]
    assert apply_finishes(base, [finish_for("brushed")]).specular_roughness_anisotropy > 0.7  # type: ignore[list-item]
    assert apply_finishes(base, [finish_for("lacquered")]).coat_weight == 1.0  # type: ignore[list-item]
    assert finish_for("oxidized") is finish_for("oxidised")


def test_lobes_from_physicallybased_and_curated_sources() -> None:
    """physicallybased.info's radii (cm), transmission depths (mm) and film thicknesses (nm) land in metres and
    micrometres; a dyed anodised metal keeps its measured F0 under a coloured coat; blackbody emission follows
    Planck's law (the pre-1979 candela: 60 cd/cm^2 at 2042 K)."""
    from usd_text2mat.training.knowledge_build import blackbody

    by = {(e.name, e.source): e.params for e in knowledge.material_entries()}
    skin = by[("skin i", "physicallybased.info: Skin I")]
    assert abs(skin.subsurface_radius - 0.00482) < 1e-9 and skin.subsurface_radius_scale[0] == 1.0
    wine = by[("red wine", "physicallybased.info: Wine (Red)")]
    assert wine.transmission_color == (0.31, 0.081, 0.053) and abs(wine.transmission_depth - 0.001) < 1e-9
    bubble = by[("soap bubble", "physicallybased.info: Soap Bubble")]
    assert bubble.thin_film_weight == 1.0 and abs(bubble.thin_film_thickness - 0.5) < 1e-9
    red = by[("anodized red aluminum", "physicallybased.info: Aluminum (Anodized Red)")]
    assert red.base_metalness == 1.0 and min(red.base_color) > 0.9 and red.coat_weight == 1.0
    assert red.coat_color[0] > 10 * red.coat_color[1]
    assert abs(blackbody(2042.0)["emission_luminance"] - 6.0e5) < 0.02 * 6.0e5
    lava = {e.name: e.params for e in knowledge.index_entries()}["lava"]
    assert lava.emission_luminance > 1000 and lava.emission_color[0] == 1.0 > lava.emission_color[1]
