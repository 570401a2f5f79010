from __future__ import annotations

from usd_text2mat import knowledge
from usd_text2mat.finishes import FINISHES, apply_finishes, finish_for
from usd_text2mat.params import MaterialParams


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
    r, g, b = cols["red"]
    assert (r, g, b) == (1.0, 0.0, 0.0)
    # sRGB 0.5 grey (#808080) is 0.216 in linear light
    assert abs(cols["gray"][0] - 0.2159) < 1e-3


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
