from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest
from pxr import Usd, UsdShade

from usd_text2mat.app.cli import main
from usd_text2mat.text.encode import default_encoder
from usd_text2mat.text.paragraph import parse
from usd_text2mat.usd.layers import new_stage
from usd_text2mat.usd.match import match_mentions
from usd_text2mat.usd.naming import name_words

from ..conftest import ROOT, tree_digest
from ..helpers import bound, cube_mesh

KITCHEN = ROOT / "samples" / "kitchen"
P = "/Kitchen_set/Props_grp"
EXPECTED = {
    f"{P}/North_grp/FridgeArea_grp/Refridgerator_1": "Brushed_Steel",
    f"{P}/North_grp/StoveArea_grp/CookingUtensils_grp/PotA_1": "Copper",
    f"{P}/North_grp/StoveArea_grp/CookingUtensils_grp/PotB_1": "Copper",
    f"{P}/North_grp/StoveArea_grp/CookingUtensils_grp/PanA_1": "Copper",
    f"{P}/North_grp/StoveArea_grp/CookingUtensils_grp/TeaKettle_1": "Red_Enamel",
    f"{P}/North_grp/SinkArea_grp/Sink_grp/Sink_1": "Stainless_Steel",
    f"{P}/North_grp/SinkArea_grp/Countertop_grp/Countertop_1": "Polished_Marble",
    f"{P}/North_grp/SinkArea_grp/Cupboard_grp/CabinetA_1": "Worn_Oak",
    f"{P}/DiningTable_grp/KitchenTable_1": "Walnut",
    f"{P}/DiningTable_grp/ChairB_1": "Painted_Pale_Blue",
    f"{P}/DiningTable_grp/ChairB_3": "Painted_Pale_Blue",
    f"{P}/DiningTable_grp/TableTop_grp/CupCBlue_1": "Glossy_White_Porcelain",
    f"{P}/DiningTable_grp/TableTop_grp/PlateA_2": "Glossy_White_Porcelain",
    f"{P}/DiningTable_grp/TableTop_grp/CerealBowl_grp/BowlD_1": "Matte_Green_Ceramic",
}


def test_name_words() -> None:
    assert name_words("Refridgerator_1") == ("refridgerator",)
    assert name_words("ChairB_1") == ("chair",)
    assert name_words("DiningTable_grp") == ("dining", "table")
    assert name_words("CupCBlue_1") == ("cup", "blue")
    assert name_words("PotA_1") == ("pot",)


def _stage_with(*names: str) -> Usd.Stage:
    stage, _ = new_stage()
    for n in names:
        cube_mesh(stage, f"/World/{n}")
    return stage


@pytest.mark.parametrize(
    ("text", "prims", "expected"),
    [
        ("the fridge is steel", ["Refridgerator_1", "Stove_1"], ["/World/Refridgerator_1"]),  # synonym + misspelling
        ("the refrigerator is steel", ["Refridgerator_1"], ["/World/Refridgerator_1"]),  # fuzzy spelling
        ("oak chairs", ["ChairB_1", "ChairB_2", "Table_1"], ["/World/ChairB_1", "/World/ChairB_2"]),  # plural, variants
        ("copper pots", ["PotA_1", "PotB_1", "PanA_1"], ["/World/PotA_1", "/World/PotB_1"]),
        ("the blue cup is porcelain", ["CupCBlue_1"], ["/World/CupCBlue_1"]),  # shading-variant suffix
        ("the dining table is walnut", ["DiningTable_1", "KitchenTable_1"], ["/World/DiningTable_1"]),  # modifiers
        ("a brass lamp", ["Chair_1"], []),
    ],
)
def test_matcher_cases(text: str, prims: list[str], expected: list[str]) -> None:
    stage = _stage_with(*prims)
    rep = match_mentions(stage, parse(text), encoder=default_encoder())
    assert sorted(m.prim for m in rep.matches) == expected
    if not expected:
        assert rep.unmatched and rep.unmatched[0].mention is not None and rep.unmatched[0].mention.object == "lamp"


def test_repeated_mentions_are_merged_but_real_conflicts_reported() -> None:
    stage = _stage_with("Chair_1", "Table_1")
    rep = match_mentions(
        stage, parse("The chair is oak. The chair is oak. The table is glass. The chair is red."), default_encoder()
    )
    assert rep.repeated == 1
    assert [(m.prim, m.mention.prompt) for m in rep.matches] == [("/World/Chair_1", "oak"), ("/World/Table_1", "glass")]
    assert rep.conflicts == ["/World/Chair_1: kept 'chair' over 'chair'"]  # the red chair: a different material


def test_group_and_component_roots(tmp_path: Path) -> None:
    # the kitchen sample's assets are components: a mention binds the component root, not its meshes
    stage = Usd.Stage.Open(str(KITCHEN / "kitchen.usda"))
    rep = match_mentions(stage, parse("The chairs are oak."), encoder=default_encoder())
    assert {m.prim.rsplit("/", 1)[-1] for m in rep.matches} == {"ChairB_1", "ChairB_2", "ChairB_3"}


@pytest.mark.parametrize("root", ["kitchen.usda", "kitchen_instanced.usda"])
def test_apply_kitchen_sample(capsys: pytest.CaptureFixture[str], tmp_path: Path, root: str) -> None:
    work = tmp_path / "kitchen"
    shutil.copytree(KITCHEN, work)
    digest = tree_digest(work)
    out = work / "kitchen.looks.usda"
    report = tmp_path / "report.json"
    code = main(
        [
            "apply",
            str(work / root),
            "--text-file",
            str(work / "description.txt"),
            "-o",
            str(out),
            "--report",
            str(report),
            "--json",
        ]
    )
    stdout, err = capsys.readouterr()
    assert code == 0, err
    doc = json.loads(stdout)
    assert json.loads(report.read_text()) == doc
    assert doc["validation_errors"] == []
    # what bound nothing is reported with its reason: the sentence without a material, and the skillet (the
    # sample names it CastIron_1, as the Kitchen Set does; no general lexical knowledge links the two)
    assert [(u.get("mention"), u["reason"]) for u in doc["unmatched"]] == [  # in sentence order
        ("skillet", "every prim it matched went to another mention: PanA_1 (by 'pans')"),
        (None, "no material phrase"),
    ]
    assert doc["unmatched"][1] == {
        "sentence": 5,
        "text": "A sense of warmth fills the room.",
        "reason": "no material phrase",
    }
    stage = Usd.Stage.Open(str(out))
    for prim, look in EXPECTED.items():
        assert bound(stage, prim) == f"/Kitchen_set/Looks/{look}", prim
        assert bound(stage, prim + "/Geom/Body" if "Pot" in prim else prim) == f"/Kitchen_set/Looks/{look}"
    after = tree_digest(work)
    del after["kitchen.looks.usda"]
    assert after == digest
    if root.endswith("instanced.usda"):
        assert all(r["bound_on"] == r["prim"] for r in doc["bindings"])  # instance roots are the component roots
        assert len(stage.GetPrototypes()) > 0


def test_apply_no_material_phrase(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    out = tmp_path / "o.usda"
    report = tmp_path / "r.json"
    code = main(
        [
            "apply",
            str(KITCHEN / "kitchen.usda"),
            "--text",
            "A sense of warmth fills the room.",
            "-o",
            str(out),
            "--report",
            str(report),
        ]
    )
    err = capsys.readouterr().err
    assert code == 7 and "nothing to bind" in err
    assert not out.exists() and "no object/material phrase" in json.loads(report.read_text())["error"]


@pytest.mark.parametrize(
    ("args", "code", "needle"),
    [
        (["--text", ""], 4, "text is empty"),
        (["--text-file", "{bad}"], 4, "not UTF-8"),
        (["--text-file", "{missing}"], 3, "does not exist"),
    ],
)
def test_apply_bad_text(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, args: list[str], code: int, needle: str
) -> None:
    (tmp_path / "bad.txt").write_bytes(b"\xff\xfe oak \x80")
    args = [a.replace("{bad}", str(tmp_path / "bad.txt")).replace("{missing}", str(tmp_path / "no.txt")) for a in args]
    got = main(["apply", str(KITCHEN / "kitchen.usda"), *args, "-o", str(tmp_path / "o.usda")])
    err = capsys.readouterr().err
    assert got == code and needle in err and "Traceback" not in err
    assert not (tmp_path / "o.usda").exists()


def test_apply_dry_run_writes_nothing(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    out = tmp_path / "o.usda"
    code = main(
        [
            "apply",
            str(KITCHEN / "kitchen.usda"),
            "--text",
            "the fridge is brushed steel",
            "-o",
            str(out),
            "--dry-run",
            "--json",
        ]
    )
    doc = json.loads(capsys.readouterr().out)
    assert code == 0 and not out.exists()
    assert doc["bindings"][0]["prim"].endswith("Refridgerator_1") and doc["bindings"][0]["material"] is None


@pytest.mark.assets
def test_apply_teapot_and_carkit(capsys: pytest.CaptureFixture[str], teapot_copy: Path, carkit_copy: Path) -> None:
    out = teapot_copy.parent / "t.looks.usda"
    code = main(["apply", str(teapot_copy), "--text", "The teapot is glossy blue ceramic.", "-o", str(out), "--json"])
    doc = json.loads(capsys.readouterr().out)
    assert code == 0 and doc["validation_errors"] == []
    assert bound(Usd.Stage.Open(str(out)), "/Teapot/Geometry/Body") == "/Teapot/Looks/Glossy_Blue_Ceramic"
    out2 = carkit_copy.parent / "c.looks.usda"
    code = main(["apply", str(carkit_copy), "--text", "The tractor is rusty iron.", "-o", str(out2), "--json"])
    doc = json.loads(capsys.readouterr().out)
    assert code == 0 and doc["validation_errors"] == [], doc
    assert any("tractor" in r["prim"] for r in doc["bindings"])


@pytest.mark.parametrize("root", ["kitchen.usda", "kitchen_instanced.usda"])
def test_apply_lookdev_variants(capsys: pytest.CaptureFixture[str], tmp_path: Path, root: str) -> None:
    out = tmp_path / "o.usda"
    text = "The fridge is brushed steel. The kitchen table is walnut."
    before = Usd.Stage.Open(str(KITCHEN / root))
    prototypes = len(before.GetPrototypes())
    code = main(["apply", str(KITCHEN / root), "--text", text, "-o", str(out), "--variants", "3", "--json"])
    stdout, err = capsys.readouterr()
    assert code == 0, err
    doc = json.loads(stdout)
    assert doc["validation_errors"] == []
    fridge = f"{P}/North_grp/FridgeArea_grp/Refridgerator_1"
    table = f"{P}/DiningTable_grp/KitchenTable_1"
    assert set(doc["variants"]) == {fridge, table}
    stage = Usd.Stage.Open(str(out))
    assert len(stage.GetPrototypes()) == prototypes  # the variant sets do not de-instance anything
    for prim_path, first in ((fridge, "Brushed_Steel"), (table, "Walnut")):
        names = doc["variants"][prim_path]
        assert len(names) == 3 and names[0] == first and len(set(names)) == 3
        assert not stage.GetPrimAtPath(prim_path).GetVariantSets().GetNames()  # nothing on the bound prim
        switch = stage.GetPrimAtPath(bound(stage, prim_path))
        assert switch.GetParent().GetName() == "Lookdev"
        vset = switch.GetVariantSet("usd_text2mat_look")
        assert vset.GetVariantNames() == sorted(names) and vset.GetVariantSelection() == first
        seen = []
        for name in names:  # switching the variant switches the composed look
            vset.SetVariantSelection(name)
            seen.append(switch.GetCustomDataByKey("usd_text2mat")["prompt"])
        assert seen == [stage.GetPrimAtPath(f"/Kitchen_set/Looks/{n}").GetCustomDataByKey("usd_text2mat")["prompt"]
                        for n in names]  # fmt: skip
        shader = UsdShade.Material(switch).ComputeSurfaceSource()[0]
        assert shader and shader.GetPath().HasPrefix(switch.GetPath())  # a full look, shaders included
    src = Usd.Stage.Open(str(KITCHEN / root))
    assert not src.GetPrimAtPath(fridge).GetVariantSets().GetNames()  # input untouched


def test_variants_out_of_range(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    code = main(["apply", str(KITCHEN / "kitchen.usda"), "--text", "oak chairs", "-o", str(tmp_path / "o.usda"),
                 "--variants", "40"])  # fmt: skip
    assert code == 4 and "--variants 40" in capsys.readouterr().err
