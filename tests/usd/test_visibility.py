"""The visible-surface ID buffer: a hidden part covers nothing, a part in view covers in proportion."""

from __future__ import annotations

from pathlib import Path

from pxr import Usd, UsdGeom

from usd_text2mat.usd.visibility import visible_shares

from ..helpers import cube_mesh


def _stage(tmp_path: Path) -> Usd.Stage:
    stage = Usd.Stage.CreateNew(str(tmp_path / "v.usda"))
    UsdGeom.SetStageUpAxis(stage, "Z")
    UsdGeom.Xform.Define(stage, "/Car")
    cube_mesh(stage, "/Car/Shell", 2.0)  # a 2 m box
    cube_mesh(stage, "/Car/Inside", 1.8)  # a larger-area-than-nothing box fully inside it: never seen
    cube_mesh(stage, "/Car/Lamp", 0.2, (1.05, 0, 0))  # a small box on the outside
    return stage


def test_a_hidden_part_covers_nothing_and_shares_sum_to_one(tmp_path: Path) -> None:
    stage = _stage(tmp_path)
    p = {n: [stage.GetPrimAtPath(f"/Car/{n}")] for n in ("Shell", "Inside", "Lamp")}
    shares = visible_shares(stage, p)
    assert shares["Inside"] == 0.0
    assert 0 < shares["Lamp"] < 0.05 and shares["Shell"] > 0.9
    assert abs(sum(shares.values()) - 1) < 1e-9


def test_the_same_stage_gives_the_same_shares(tmp_path: Path) -> None:
    stage = _stage(tmp_path)
    p = {n: [stage.GetPrimAtPath(f"/Car/{n}")] for n in ("Shell", "Inside", "Lamp")}
    assert visible_shares(stage, p) == visible_shares(stage, p)


def test_nothing_to_see(tmp_path: Path) -> None:
    stage = Usd.Stage.CreateNew(str(tmp_path / "e.usda"))
    UsdGeom.Xform.Define(stage, "/Empty")
    assert visible_shares(stage, {"a": [stage.GetPrimAtPath("/Empty")]}) == {"a": 0.0}
