"""Looks for parts inside instances go on a class the instances inherit: instancing and prototypes are kept."""

from __future__ import annotations

import hashlib
import json
import shutil
from pathlib import Path

import pytest
from pxr import Gf, Sdf, Usd, UsdGeom

from usd_text2mat import apply_text
from usd_text2mat.text.paragraph import ObjectMention
from usd_text2mat.usd.instancing import class_members, instance_root, plan_instances
from usd_text2mat.usd.match import Match, MatchReport

from ..helpers import bound, cube_mesh, instanced_stage


def _edit(path: Path) -> tuple[Usd.Stage, Sdf.Layer]:
    """A stage on a new in-memory layer over ``path`` (as ``apply`` writes: the input is never edited)."""
    layer = Sdf.Layer.CreateAnonymous("looks.usda")
    layer.subLayerPaths.append(str(path))
    stage = Usd.Stage.Open(layer)
    stage.SetEditTarget(layer)
    return stage, layer


def _referenced_chairs(d: Path, names: tuple[str, ...] = ("Chair_0", "Chair_1")) -> Path:
    """Instances that reference an asset file (no class anywhere), like the Kitchen Set's instanced layout."""
    asset = Usd.Stage.CreateNew(str(d / "chair.usda"))
    root = UsdGeom.Xform.Define(asset, "/Chair")
    asset.SetDefaultPrim(root.GetPrim())
    cube_mesh(asset, "/Chair/Seat")
    cube_mesh(asset, "/Chair/Legs", 0.5, (0, 0, -1))
    asset.GetRootLayer().Save()
    stage = Usd.Stage.CreateNew(str(d / "room.usda"))
    world = UsdGeom.Xform.Define(stage, "/World")
    stage.SetDefaultPrim(world.GetPrim())
    for i, name in enumerate(names):
        inst = UsdGeom.Xform.Define(stage, f"/World/{name}")
        inst.AddTranslateOp().Set(Gf.Vec3d(3 * i, 0, 0))
        inst.GetPrim().GetReferences().AddReference("./chair.usda")
        inst.GetPrim().SetInstanceable(True)
    stage.GetRootLayer().Save()
    return d / "room.usda"


def test_parts_inside_instances_go_on_the_class_they_inherit(tmp_path: Path) -> None:
    src = instanced_stage(tmp_path / "inst.usda")
    before = hashlib.sha256(src.read_bytes()).hexdigest()
    stage, layer = _edit(src)
    res = apply_text(stage, "The chairs are worn oak. Their seats are red velvet.", predictor="retrieval")
    assert res.prototypes == (1, 1)
    assert not res.report.conflicts and not res.unmatched
    for i in range(2):  # every instance: its own seat look, the rest of the chair oak
        assert bound(stage, f"/World/Chair_{i}/Seat").endswith("Red_Velvet")
        assert bound(stage, f"/World/Chair_{i}/Legs").endswith("Worn_Oak")
        assert stage.GetPrimAtPath(f"/World/Chair_{i}").IsInstance()
    seat = next(r for r in res.rows if r.mention == "seats")
    assert seat.bound_on == "/Proto/Seat" and seat.instances == 2
    assert layer.GetPrimAtPath("/Proto/Seat").specifier == Sdf.SpecifierOver  # an over in our layer only
    assert not layer.GetPrimAtPath("/World/Chair_0/Seat")  # nothing authored under an instance
    assert hashlib.sha256(src.read_bytes()).hexdigest() == before


def test_instances_without_a_class_get_one_of_ours(tmp_path: Path) -> None:
    stage, layer = _edit(_referenced_chairs(tmp_path))
    res = apply_text(stage, "The chairs are worn oak. Their seats are red velvet.", predictor="retrieval")
    assert res.prototypes == (1, 1)
    cls = "/_class_/usd_text2mat_Chair"
    assert layer.GetPrimAtPath(cls).specifier == Sdf.SpecifierClass
    assert class_members(stage, cls) == ["/World/Chair_0", "/World/Chair_1"]
    for i in range(2):
        assert bound(stage, f"/World/Chair_{i}/Seat").endswith("Red_Velvet")
        assert bound(stage, f"/World/Chair_{i}/Legs").endswith("Worn_Oak")
    assert "prototypes unchanged" in next(r.why for r in res.rows if r.mention == "seats")


def test_a_part_on_some_instances_of_a_prototype_is_refused_with_the_reason(tmp_path: Path) -> None:
    """Stool_0 shares the chairs' prototype: a seat look for the stool alone would split it."""
    stage, layer = _edit(_referenced_chairs(tmp_path, ("Chair_0", "Chair_1", "Stool_0")))
    res = apply_text(stage, "The stool's seat is red velvet. The chairs are worn oak.", predictor="retrieval")
    assert res.prototypes == (1, 1)
    reasons = [u.reason for u in res.unmatched if u.mention and "seat" in u.mention]
    assert reasons and "split the prototype" in reasons[0]
    assert bound(stage, "/World/Stool_0/Seat") is None  # nothing bound for the refused part
    assert bound(stage, "/World/Chair_0/Seat").endswith("Worn_Oak")  # the whole-object look still binds
    assert not layer.GetPrimAtPath("/_class_")


def test_two_looks_for_one_part_inside_instances_are_a_conflict(tmp_path: Path) -> None:
    """Two mentions with different prompts on the same seats: the earlier keeps them, the other is reported."""
    stage, _ = _edit(instanced_stage(tmp_path / "inst.usda"))
    first = ObjectMention("seats", "seat", "red velvet", (0, 5), 0, True)
    second = ObjectMention("chair seats", "seat", "green leather", (30, 41), 1, True)
    report = MatchReport([Match(m, f"/World/Chair_{i}/Seat", 1.0, "test") for m in (first, second) for i in range(2)])
    plan = plan_instances(stage, report)
    assert [(m.mention.prompt, m.prim) for m in plan.matches] == [("red velvet", "/World/Chair_0/Seat")]
    assert plan.routes["/World/Chair_0/Seat"].class_path == "/Proto"
    assert len(report.conflicts) == 1 and "kept 'seats' ('red velvet') over 'chair seats'" in report.conflicts[0]
    assert [u.mention for u in report.unmatched] == [second]


def test_instance_root_of_a_proxy(tmp_path: Path) -> None:
    stage = Usd.Stage.Open(str(instanced_stage(tmp_path / "inst.usda")))
    assert str(instance_root(stage.GetPrimAtPath("/World/Chair_1/Seat")).GetPath()) == "/World/Chair_1"
    assert instance_root(stage.GetPrimAtPath("/World")) is None


def test_layout_teapots_lids_keep_instancing(
    capsys: pytest.CaptureFixture[str], shared_assets: Path, tmp_path: Path
) -> None:
    """Issue 22 on intent-vfx teapotScene_layout: 494 instances inheriting /_class_/teapot, one prototype."""
    from usd_text2mat.app.cli import main

    shutil.copytree(shared_assets / "intent-vfx", tmp_path / "intent-vfx")
    src = tmp_path / "intent-vfx" / "scenes" / "teapotScene_layout.usd"
    out = tmp_path / "looks.usda"
    text = "The teapots are red enamel. Their lids are brushed steel."
    assert main(["apply", str(src), "--text", text, "--predictor", "retrieval", "-o", str(out), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["prototypes"] == {"before": 1, "after": 1} and doc["conflicts"] == []
    stage = Usd.Stage.Open(str(out))
    lids = looks = 0
    for prim in Usd.PrimRange(stage.GetPseudoRoot(), Usd.TraverseInstanceProxies()):
        if prim.GetName() == "Lid":
            lids += 1
            looks += str(bound(stage, str(prim.GetPath()))).endswith("Brushed_Steel")
        elif prim.GetName() in ("Handle", "Spout"):
            assert str(bound(stage, str(prim.GetPath()))).endswith("Red_Enamel")
    assert lids == looks == 494
    assert sum(1 for p in stage.Traverse() if p.IsInstance()) == 494
