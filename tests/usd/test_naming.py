"""usd/naming.py: every name a prim answers to, and the stage shapes of issue 30 that depend on them (names on
materials, selecting qualifiers, object_part names, a root named like an object, unresolved references)."""

from __future__ import annotations

from pathlib import Path

import pytest
from pxr import Sdf, Usd, UsdGeom, UsdShade

from usd_text2mat import apply_text
from usd_text2mat.text.encode import default_encoder
from usd_text2mat.text.paragraph import parse
from usd_text2mat.usd.layers import new_stage, open_override_stage
from usd_text2mat.usd.match import match_mentions
from usd_text2mat.usd.naming import (
    NameSignal,
    canonical,
    material_signals,
    name_words,
    prim_head,
    prim_signals,
    sibling_variants,
)

from ..helpers import bound, cube_mesh


def _material(stage: Usd.Stage, name: str) -> UsdShade.Material:
    mat = UsdShade.Material.Define(stage, f"/World/Materials/{name}")
    ps = UsdShade.Shader.Define(stage, f"/World/Materials/{name}/PS")
    ps.CreateIdAttr("UsdPreviewSurface")
    mat.CreateSurfaceOutput().ConnectToSource(ps.ConnectableAPI().CreateOutput("surface", Sdf.ValueTypeNames.Token))
    return mat


def _bound_mesh(stage: Usd.Stage, path: str, material: str, offset: float = 0.0) -> None:
    cube_mesh(stage, path, offset=(offset, 0, 0))
    UsdShade.MaterialBindingAPI.Apply(stage.GetPrimAtPath(path)).Bind(_material(stage, material))


def _matched(stage: Usd.Stage, text: str) -> dict[str, list[str]]:
    report = match_mentions(stage, parse(text), default_encoder())
    out: dict[str, list[str]] = {}
    for m in report.matches:
        out.setdefault(m.mention.object, []).append(m.prim)
    return {k: sorted(v) for k, v in out.items()}


def test_spellings_meet_across_british_american_and_other_languages() -> None:
    assert canonical("tyre") == canonical("tire") == canonical("reifen") == canonical("pneu")
    assert canonical("aluminium") == canonical("aluminum") and canonical("colour") == canonical("color")
    assert canonical("fenetre") == canonical("window") and canonical("chair") == "chair"
    assert canonical("table") == "table" and canonical("glass") != canonical("window")
    assert name_words("Fenêtre_01") == ("fenetre",) and name_words("Tür") == ("tuer",)


def test_a_material_name_tells_the_part_its_material_words_and_tags_dropped() -> None:
    (tyre,) = material_signals("tyreRubber_mat")
    assert isinstance(tyre, NameSignal) and tyre.head == "tyre" and tyre.source == "material"
    assert [s.head for s in material_signals("saddleLeather_mat")] == ["saddle"]
    assert [s.head for s in material_signals("Cesium_Man_effect")] == ["man"]
    assert [s.head for s in material_signals("BackPlaneMat")] == ["plane"]
    assert [s.head for s in material_signals("cupGlaze")] == ["cup", "glaze"]
    for look in ("Chrome_mat", "Default_effect", "redMaterial", "Material_003", "oak", "BrushedSteel"):
        assert material_signals(look) == [], look


def test_generic_meshes_answer_to_their_bound_material_and_named_ones_do_not() -> None:
    stage, _ = new_stage()
    _bound_mesh(stage, "/World/Bike/mesh_0", "tyreRubber_mat")
    _bound_mesh(stage, "/World/Bike/Frame", "saddleLeather_mat", 2.0)
    generic = prim_signals(stage.GetPrimAtPath("/World/Bike/mesh_0"), material=_material(stage, "tyreRubber_mat"))
    named = prim_signals(stage.GetPrimAtPath("/World/Bike/Frame"), material=_material(stage, "saddleLeather_mat"))
    assert [s.source for s in generic] == ["material"] and [s.head for s in generic] == ["tyre"]
    assert [s.source for s in named] == ["name"], "a prim with a name of its own is read by it"


def test_names_on_materials_bind_generic_meshes() -> None:
    """Issue 30, shape 1: a glTF-style stage whose meshes are mesh_N and whose materials carry the names."""
    stage, _ = new_stage()
    _bound_mesh(stage, "/World/Bike/mesh_0", "tyreRubber_mat")
    _bound_mesh(stage, "/World/Bike/mesh_1", "saddleLeather_mat", 2.0)
    _bound_mesh(stage, "/World/Bike/mesh_2", "frameSteel_mat", 4.0)
    got = _matched(stage, "The tyres are black rubber and the saddle is brown leather.")
    assert got == {"tyres": ["/World/Bike/mesh_0"], "saddle": ["/World/Bike/mesh_1"]}
    assert _matched(stage, "The tires are worn rubber.") == {"tires": ["/World/Bike/mesh_0"]}


def test_display_name_and_asset_info_are_names() -> None:
    stage, _ = new_stage()
    cube_mesh(stage, "/World/Object001")
    stage.GetPrimAtPath("/World/Object001").SetDisplayName("Lampshade")
    cube_mesh(stage, "/World/node_7", offset=(3, 0, 0))
    stage.GetPrimAtPath("/World/node_7").SetAssetInfoByKey("name", "FlowerVase")
    assert _matched(stage, "The lampshade is linen and the vase is blue ceramic.") == {
        "lampshade": ["/World/Object001"],
        "vase": ["/World/node_7"],
    }


def test_selecting_qualifiers_bind_the_sibling_they_name() -> None:
    """Issue 30, shape 2: "the oak barrels" among barrel_oak / barrel_iron / barrel_plastic is the oak one; "the
    barrels" are all three."""
    names = ["barrel_oak", "barrel_iron", "barrel_plastic"]
    assert [prim_head(n, sibling_variants(names)) for n in names] == ["barrel"] * 3
    assert prim_head("Table_Top", sibling_variants(["Table_Top", "Table_Leg"])) == "top"
    stage, _ = new_stage()
    for i, n in enumerate(names):
        cube_mesh(stage, f"/World/Props/{n}", offset=(2.0 * i, 0, 0))
    assert _matched(stage, "The oak barrels are weathered wood.") == {"oak barrels": ["/World/Props/barrel_oak"]}
    assert _matched(stage, "The iron barrel is rusty iron.") == {"iron barrel": ["/World/Props/barrel_iron"]}
    every = [f"/World/Props/{n}" for n in sorted(names)]
    assert _matched(stage, "The barrels are weathered wood.") == {"barrels": every}


def test_a_qualifier_can_be_read_on_the_bound_material() -> None:
    stage, _ = new_stage()
    _bound_mesh(stage, "/World/Props/Barrel_1/mesh", "oak_planks", 0.0)
    _bound_mesh(stage, "/World/Props/Barrel_2/mesh", "iron_sheet", 2.0)
    got = _matched(stage, "The oak barrel is weathered wood.")
    assert list(got.values()) == [["/World/Props/Barrel_1"]] or list(got.values()) == [["/World/Props/Barrel_1/mesh"]]


def test_object_part_names_answer_to_the_object_and_to_the_part() -> None:
    """Issue 30, shape 3: crate_top / crate_side are the crate's parts: "the crates" binds both, "the crate's
    top" the top only."""
    stage, _ = new_stage()
    cube_mesh(stage, "/World/crate_top")
    cube_mesh(stage, "/World/crate_side", offset=(0, 0, -1))
    assert _matched(stage, "The crates are rough pine.") == {"crates": ["/World/crate_side", "/World/crate_top"]}
    assert _matched(stage, "The crate top is painted red.") == {"crate top": ["/World/crate_top"]}


def test_an_object_part_under_a_group_of_that_object_leaves_it_the_whole() -> None:
    stage, _ = new_stage()
    cube_mesh(stage, "/World/Table/Table_Top")
    cube_mesh(stage, "/World/Table/Table_Leg", offset=(0, 0, -1))
    assert _matched(stage, "The table is oak.") == {"table": ["/World/Table"]}


def test_a_root_named_for_several_objects_is_none_of_them() -> None:
    """Issue 30, shape 4: an asset root named "TeapotAndCup" does not take the cup's mention (its main-surface rule
    would then restyle the teapot); the cup is found on its material."""
    stage, _ = new_stage()
    cube_mesh(stage, "/World/TeapotAndCup/Teapot", size=3.0)
    _bound_mesh(stage, "/World/TeapotAndCup/mesh_1", "cup_glaze", 4.0)
    assert _matched(stage, "The cup is white porcelain.") == {"cup": ["/World/TeapotAndCup/mesh_1"]}
    assert prim_signals(stage.GetPrimAtPath("/World/TeapotAndCup")) == []


def test_unresolved_references_say_the_prim_has_no_geometry(tmp_path: Path) -> None:
    """Issue 30, shape 5: a root layer downloaded without its assets - the mention names a prim that exists but
    has no geometry, and one warning counts the files that do not resolve."""
    root = tmp_path / "scene.usda"
    stage = Usd.Stage.CreateNew(str(root))
    world = UsdGeom.Xform.Define(stage, "/World")
    stage.SetDefaultPrim(world.GetPrim())
    for name in ("Refridgerator", "Stove", "Sink"):
        UsdGeom.Xform.Define(stage, f"/World/{name}").GetPrim().GetReferences().AddReference(f"./assets/{name}.usd")
    cube_mesh(stage, "/World/Table/Geom")
    stage.GetRootLayer().Save()
    opened = open_override_stage(root)
    assert any(w.startswith("3 of 3 file(s) the stage's layers name do not resolve") for w in opened.warnings)
    assert not any(w.startswith("composition error:") for w in opened.warnings), "one line, not one per error"
    text = "The refrigerator is brushed steel. The table is oak."
    res = apply_text(opened.stage, text, predictor="retrieval")
    assert bound(opened.stage, "/World/Table/Geom")
    (miss,) = [u for u in res.unmatched if u.mention == "refrigerator"]
    assert "'/World/Refridgerator' is named like 'refrigerator' but has no geometry" in miss.reason
    assert "3 of 3 file(s)" in miss.reason


@pytest.mark.parametrize("name", ["mesh_0", "Mesh_012", "primitive_12", "Object001", "submesh", "node_3"])
def test_generic_names_have_no_words(name: str) -> None:
    assert name_words(name) == ()


def test_exact_names_with_numbers_and_materials_named_by_position() -> None:
    """Found by the blind table: "Const066" is that prim, not every Const*; glTF boxes bound to materials named
    `outer` / `inner` are "the outer box" / "the inner box" under a root read as a box (`BoxAnimated`)."""
    stage, _ = new_stage()
    for i, n in enumerate(["Const000", "Const033", "Const066"]):
        cube_mesh(stage, f"/World/Const/{n}/Mesh_00{i}", offset=(2.0 * i, 0, 0))
    assert _matched(stage, "Const066 is polished chrome.") == {"const066": ["/World/Const/Const066"]}
    stage, _ = new_stage()
    _bound_mesh(stage, "/World/BoxAnimated/Geom/node_3", "outer")
    _bound_mesh(stage, "/World/BoxAnimated/Geom/node_0/node_1/node_2", "inner")
    got = _matched(stage, "The outer box is blue plastic and the inner box is lavender plastic.")
    assert got == {
        "outer box": ["/World/BoxAnimated/Geom/node_3"],
        "inner box": ["/World/BoxAnimated/Geom/node_0/node_1/node_2"],
    }


def test_a_generic_head_with_positions_is_placed_by_names_then_by_bounds() -> None:
    stage, _ = new_stage()
    for name, (x, y) in {"TopLeft": (0, 2), "TopRight": (2, 2), "BottomLeft": (0, 0), "BottomRight": (2, 0)}.items():
        cube_mesh(stage, f"/World/{name}Obj/{name}Mesh/submesh", offset=(x, y, 0))
    got = _matched(stage, "Give the upper left one a gold leaf look; the lower right one should be dark walnut.")
    assert got == {
        "upper left one": ["/World/TopLeftObj/TopLeftMesh/submesh"],
        "lower right one": ["/World/BottomRightObj/BottomRightMesh/submesh"],
    }
    stage, _ = new_stage()
    z_up = UsdGeom.GetStageUpAxis(stage) == UsdGeom.Tokens.z
    for i, (x, up) in enumerate([(0, 2), (2, 2), (0, 0), (2, 0)]):
        cube_mesh(stage, f"/World/Mesh_00{i}", offset=(x, 0, up) if z_up else (x, up, 0))
    got = _matched(stage, "The top-left strip should be gold and the bottom-right strip natural rubber.")
    assert got == {"top-left strip": ["/World/Mesh_000"], "bottom-right strip": ["/World/Mesh_003"]}


def test_prims_that_are_only_overs_are_no_candidates() -> None:
    """An override layer opened on its own: the teapots are `over`s that nothing defines - never drawn, never bound."""
    stage, _ = new_stage()
    cube_mesh(stage, "/World/Table")
    over = stage.OverridePrim("/World/Teapot")
    body = stage.OverridePrim("/World/Teapot/Body")
    body.SetSpecifier(Sdf.SpecifierDef)
    body.SetTypeName("Mesh")
    assert not over.IsDefined() and not body.IsDefined()
    report = match_mentions(stage, parse("The teapot is red enamel. The table is oak."), default_encoder())
    assert [m.prim for m in report.matches] == ["/World/Table"]


def test_colour_words_of_a_collective_noun_name_look_named_parts() -> None:
    stage, _ = new_stage()
    for i, n in enumerate(["_6_greyLightMax", "_1_greyMediumMax", "_2_redMax"]):
        cube_mesh(stage, f"/World/tractor/geo/{n}", offset=(2.0 * i, 0, 0))
    assert _matched(stage, "The light gray parts should be brushed aluminum.") == {
        "light gray parts": ["/World/tractor/geo/_6_greyLightMax"]
    }


def test_the_kitchen_root_layer_without_its_assets_says_the_fridge_has_no_geometry(tmp_path: Path) -> None:
    """Issue 30's report: the sample's root layer downloaded alone said "no prim named like 'refrigerator'"."""
    from usd_text2mat.core.errors import NoMaterialPhraseError

    root = tmp_path / "kitchen.usda"
    root.write_bytes((Path(__file__).resolve().parents[2] / "samples" / "kitchen" / "kitchen.usda").read_bytes())
    opened = open_override_stage(root)
    with pytest.raises(NoMaterialPhraseError) as e:
        apply_text(opened.stage, "The fridge is brushed steel.", predictor="retrieval")
    (row,) = e.value.unmatched
    assert "Refridgerator_1' is named like 'fridge' but has no geometry" in row["reason"], row["reason"]
    assert "file(s) the stage's layers name do not resolve" in row["reason"]


def test_a_colour_noun_naming_a_prim_is_the_thing_not_a_look_tag() -> None:
    """Issue 31, item 3, in the matcher: a prim named after a plant or stone that is also a colour name is that
    thing ("Olive", "Lavender_1", "Olive_Tree"); colour words before a shader tag or another colour still
    describe a look ("rustMaterial", "SlateGrey", "_9_greyLightMax")."""
    from usd_text2mat.usd.naming import describes_look

    for thing, head in (("Olive", "olive"), ("Lavender_1", "lavender"), ("Olive_Tree", "tree"), ("LimeBowl", "bowl")):
        assert not describes_look(name_words(thing)) and prim_head(thing) == head, thing
    for look in ("rustMaterial", "SlateGrey", "_9_greyLightMax", "_3_redMax"):
        assert describes_look(name_words(look)) and prim_head(look) == "", look
    stage, _ = new_stage()
    cube_mesh(stage, "/World/Olive")
    cube_mesh(stage, "/World/Pot", offset=(2, 0, 0))
    assert _matched(stage, "The olive is glossy green wax.") == {"olive": ["/World/Olive"]}
