from __future__ import annotations

import json
from pathlib import Path

import pytest
from pxr import Usd, UsdGeom, UsdShade

from usd_text2mat.app.cli import main
from usd_text2mat.core.params import LOBE_FIELDS, PARAM_FIELDS

from ..conftest import tree_digest
from ..helpers import bound, cube_mesh, instanced_stage


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_help_lists_commands(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run(capsys, "--help")
    assert code == 0
    for cmd in ("predict", "material", "assign", "validate"):
        assert cmd in out


def test_predict_json(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run(capsys, "predict", "polished brass", "dull plastic", "--json")
    assert code == 0
    data = json.loads(out)
    assert [d["prompt"] for d in data] == ["polished brass", "dull plastic"]
    assert set(data[0]) == {"prompt", "name", "params", "source"}
    assert set(data[0]["params"]) == set(PARAM_FIELDS) | set(LOBE_FIELDS)  # the paper's 11 and the lobes


def test_material_done_when(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    out_path = tmp_path / "looks.usda"
    code, _, err = run(
        capsys,
        "material",
        "polished brass",
        "dull plastic",
        "frosted glass",
        "-o",
        str(out_path),
        "--mdl-dir",
        str(tmp_path / "mdl"),
    )
    assert code == 0, err
    stage = Usd.Stage.Open(str(out_path))
    looks = {p.GetName(): UsdShade.Material(p) for p in stage.GetPrimAtPath("/World/Looks").GetChildren()}
    assert set(looks) == {"Polished_Brass", "Dull_Plastic", "Frosted_Glass"}
    for m in looks.values():
        for ctx in ("", "mdl", "mtlx"):
            assert m.ComputeSurfaceSource(ctx)[0], ctx

    def get(p: str) -> float:
        return float(stage.GetAttributeAtPath(p).Get())

    assert get("/World/Looks/Polished_Brass/OpenPBR.inputs:base_metalness") >= 0.9
    assert get("/World/Looks/Polished_Brass/OpenPBR.inputs:specular_roughness") <= 0.35
    assert get("/World/Looks/Dull_Plastic/OpenPBR.inputs:base_metalness") <= 0.1
    assert get("/World/Looks/Dull_Plastic/OpenPBR.inputs:specular_roughness") >= 0.4
    assert get("/World/Looks/Frosted_Glass/OpenPBR.inputs:transmission_weight") >= 0.8
    assert 1.4 <= get("/World/Looks/Frosted_Glass/OpenPBR.inputs:specular_ior") <= 1.6
    mdl = (tmp_path / "mdl" / "Frosted_Glass.mdl").read_text()
    assert mdl.startswith("mdl 1.6;") and "export material Frosted_Glass(" in mdl
    asset = stage.GetAttributeAtPath("/World/Looks/Frosted_Glass/MDLShader.info:mdl:sourceAsset").Get()
    assert asset.path == "./mdl/Frosted_Glass.mdl"
    assert stage.GetRootLayer().customLayerData["usd_text2mat"]["predictor"] == "learned"
    code, out, _ = run(capsys, "validate", str(out_path), "--json")
    assert code == 0 and json.loads(out)["ok"] is True


def test_assign_instanced_stage(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    src = instanced_stage(tmp_path / "inst.usda")
    before = src.read_bytes()
    out_path = tmp_path / "inst.looks.usda"
    code, out, err = run(
        capsys, "assign", str(src), "--assign", "/World/Chair_1/Seat=worn oak", "-o", str(out_path), "--json"
    )
    assert code == 0, err
    rep = json.loads(out)
    assert rep["bindings"][0]["bound_on"] == "/World/Chair_1" and rep["validation_errors"] == []
    stage = Usd.Stage.Open(str(out_path))
    assert bound(stage, "/World/Chair_1/Seat") == "/World/Looks/Worn_Oak"
    assert src.read_bytes() == before
    layer = stage.GetRootLayer()
    assert list(layer.subLayerPaths) == ["./inst.usda"]
    assert layer.defaultPrim == "World" and layer.pseudoRoot.GetInfo("upAxis") == "Z"


@pytest.mark.assets
def test_assign_teapot_done_when(capsys: pytest.CaptureFixture[str], teapot_copy: Path) -> None:
    digest = tree_digest(teapot_copy.parent)
    out_path = teapot_copy.parent / "teapot.looks.usda"
    code, _, err = run(
        capsys, "assign", str(teapot_copy), "--assign", "/Teapot/Geometry=glossy red ceramic", "-o", str(out_path)
    )
    assert code == 0, err
    stage = Usd.Stage.Open(str(out_path))
    assert bound(stage, "/Teapot/Geometry") == "/Teapot/Looks/Glossy_Red_Ceramic"
    for sub in ("Body", "Lid", "Spout", "Handle"):
        assert bound(stage, f"/Teapot/Geometry/{sub}") == "/Teapot/Looks/Glossy_Red_Ceramic"
    after = tree_digest(teapot_copy.parent)
    del after["teapot.looks.usda"]
    assert after == digest
    code, _, _ = run(capsys, "validate", str(out_path))
    assert code == 0


@pytest.mark.assets
def test_assign_car_kit_subsets(capsys: pytest.CaptureFixture[str], carkit_copy: Path) -> None:
    root = carkit_copy.parents[2]
    digest = tree_digest(root)
    out_path = carkit_copy.parent / "cars.looks.usda"
    mesh = "/vehicleVariant/tractorFullAsset/tractor/geo/tractor"
    code, out, err = run(
        capsys,
        "assign",
        str(carkit_copy),
        "--assign",
        f"{mesh}=glossy green car paint",
        "--assign",
        f"{mesh}/_4_windowMax=clear glass",
        "--override",
        "all",  # every part of the body takes the paint (the default keeps parts with looks of their own)
        "-o",
        str(out_path),
        "--json",
    )
    assert code == 0, err
    assert json.loads(out)["validation_errors"] == []
    stage = Usd.Stage.Open(str(out_path))
    paint, glass = "/vehicleVariant/Looks/Glossy_Green_Car_Paint", "/vehicleVariant/Looks/Clear_Glass"
    assert bound(stage, f"{mesh}/_2_redMax") == paint
    assert bound(stage, f"{mesh}/_4_windowMax") == glass
    after = tree_digest(root)
    del after[str(out_path.relative_to(root))]
    assert after == digest


@pytest.mark.parametrize(
    ("argv", "code", "needle"),
    [
        (["predict", ""], 4, "prompt is empty"),
        (["predict", "!!!"], 4, "no words"),
        (["predict", "oak", "--predictor", "nope"], 4, "unknown predictor"),
        (["material", "oak", "-o", "{tmp}/x.txt"], 6, "expected a file ending in"),
        (["material", "oak", "-o", "{tmp}/missing/x.usda"], 6, "does not exist"),
        (["material", "oak", "-o", "{file}/x.usda"], 6, "is a file"),
        (["assign", "{tmp}/none.usda", "--assign", "/A=oak", "-o", "{tmp}/o.usda"], 3, "does not exist"),
        (["assign", "{tmp}", "--assign", "/A=oak", "-o", "{tmp}/o.usda"], 3, "is a directory"),
        (["assign", "{corrupt}", "--assign", "/A=oak", "-o", "{tmp}/o.usda"], 4, "could not be parsed"),
        (["assign", "{empty}", "--assign", "/A=oak", "-o", "{tmp}/o.usda"], 4, "is empty"),
        (["assign", "{inst}", "--assign", "/World/Nope=oak", "-o", "{tmp}/o.usda"], 5, "not on the stage"),
        (["assign", "{inst}", "--assign", "nonsense", "-o", "{tmp}/o.usda"], 4, "expected PRIM_PATH=PROMPT"),
        (["assign", "{inst}", "--assign", "/World/Chair_0=oak", "-o", "{inst}"], 6, "same file as an input"),
        (["validate", "{tmp}/none.usda"], 3, "does not exist"),
        (["bogus"], 2, "invalid choice"),
    ],
)
def test_cli_errors(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, argv: list[str], code: int, needle: str
) -> None:
    (tmp_path / "afile").write_text("x")
    (tmp_path / "corrupt.usda").write_text('#usda 1.0\ndef Xform "A" {{{ nope')
    (tmp_path / "empty.usda").write_bytes(b"")
    inst = instanced_stage(tmp_path / "inst.usda")
    inst_bytes = inst.read_bytes()
    subs = {
        "{tmp}": str(tmp_path),
        "{file}": str(tmp_path / "afile"),
        "{corrupt}": str(tmp_path / "corrupt.usda"),
        "{empty}": str(tmp_path / "empty.usda"),
        "{inst}": str(inst),
    }
    args = []
    for a in argv:
        for k, v in subs.items():
            a = a.replace(k, v)
        args.append(a)
    got, out, err = run(capsys, *args)
    assert got == code, err
    lines = [ln for ln in err.splitlines() if ln.startswith("Error:")]
    assert len(lines) == 1 and needle in lines[0], err
    assert "Traceback" not in err
    assert not (tmp_path / "o.usda").exists() and not (tmp_path / "x.usda").exists()
    assert inst.read_bytes() == inst_bytes


# ------------------------------------------------------------------ production stage options (apply)
def _xform_looks_stage(path: Path) -> Path:
    from pxr import UsdGeom

    from ..helpers import cube_mesh

    stage = Usd.Stage.CreateNew(str(path))
    world = UsdGeom.Xform.Define(stage, "/World")
    stage.SetDefaultPrim(world.GetPrim())
    UsdGeom.Xform.Define(stage, "/World/Looks")  # an Xform named Looks: not ours to fill
    cube_mesh(stage, "/World/Chair")
    stage.GetRootLayer().Save()
    return path


def test_apply_picks_a_free_looks_scope_and_says_so(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    src = _xform_looks_stage(tmp_path / "s.usda")
    code, out, err = run(capsys, "apply", str(src), "--text", "The chair is oak.", "-o", str(tmp_path / "o.usda"),
                         "--predictor", "retrieval", "--json")  # fmt: skip
    assert code == 0, err
    assert json.loads(out)["bindings"][0]["material"] == "/World/Looks_2/Oak"
    assert "the looks went to /World/Looks_2" in err
    code, out, err = run(capsys, "apply", str(src), "--text", "The chair is oak.", "-o", str(tmp_path / "o.usda"),
                         "--predictor", "retrieval", "--json", "--looks", "/World/Materials/Generated")  # fmt: skip
    assert code == 0, err
    assert json.loads(out)["bindings"][0]["material"] == "/World/Materials/Generated/Oak"
    code, _, err = run(capsys, "apply", str(src), "--text", "The chair is oak.", "-o", str(tmp_path / "o.usda"),
                       "--looks", "/World/Looks")  # fmt: skip
    assert code != 0 and "--looks /World/Looks: that prim is a Xform" in err and "Traceback" not in err


def test_apply_load_none_says_payloads_are_needed(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    from pxr import UsdGeom

    from ..helpers import cube_mesh

    asset = Usd.Stage.CreateNew(str(tmp_path / "lamp.usda"))
    UsdGeom.Xform.Define(asset, "/Lamp")
    asset.SetDefaultPrim(asset.GetPrimAtPath("/Lamp"))
    cube_mesh(asset, "/Lamp/Shade")
    asset.GetRootLayer().Save()
    shot = Usd.Stage.CreateNew(str(tmp_path / "shot.usda"))
    UsdGeom.Xform.Define(shot, "/World")
    shot.SetDefaultPrim(shot.GetPrimAtPath("/World"))
    UsdGeom.Xform.Define(shot, "/World/Desk").GetPrim().GetPayloads().AddPayload("./lamp.usda")
    shot.GetRootLayer().Save()
    args = ["apply", str(tmp_path / "shot.usda"), "--text", "The shade is linen.", "-o", str(tmp_path / "o.usda")]
    code, out, err = run(capsys, *args, "--json", "--predictor", "retrieval")
    assert code == 0 and json.loads(out)["bindings"][0]["prim"] == "/World/Desk/Shade"
    code, out, err = run(capsys, *args, "--load", "none", "--dry-run", "--json")
    assert code == 7 and "nothing to bind" in err  # inside an unloaded payload nothing can match


def test_mdl_dir_never_replaces_earlier_modules_silently(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    args = ["material", "oak", "-o", str(tmp_path / "a.usda"), "--mdl-dir", str(tmp_path / "mdl"), "--predictor",
            "retrieval"]  # fmt: skip
    assert run(capsys, *args)[0] == 0
    first = (tmp_path / "mdl" / "Oak.mdl").read_bytes()
    (tmp_path / "mdl" / "Oak.mdl").write_bytes(first + b"// edited by a TD\n")
    code, _, err = run(capsys, *args)
    assert code == 6 and "already holds Oak.mdl" in err and "--overwrite" in err
    assert (tmp_path / "mdl" / "Oak.mdl").read_bytes().endswith(b"// edited by a TD\n")
    assert run(capsys, *args, "--overwrite")[0] == 0 and (tmp_path / "mdl" / "Oak.mdl").read_bytes() == first


def test_apply_summary_lists_what_bound_nothing(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    src = _xform_looks_stage(tmp_path / "s.usda")
    text = "The chair is oak. The benches are teak. It feels warm."
    code, out, err = run(capsys, "apply", str(src), "--text", text, "-o", str(tmp_path / "o.usda"), "--predictor",
                         "retrieval")  # fmt: skip
    assert code == 0, err
    assert "unmatched: 'benches' ('teak'): no prim named like 'benches'" in out
    assert "no binding: sentence 3 'It feels warm.'" in out


def test_exit_7_report_lists_every_unmatched_reason(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    """Issue 22: when nothing binds (exit 7) the report's unmatched still holds each sentence and mention with its
    reason, as docs/errors.md promises, and the one-line error names the first."""
    stage = Usd.Stage.CreateNew(str(tmp_path / "s.usda"))
    UsdGeom.Xform.Define(stage, "/World")
    cube_mesh(stage, "/World/Lamp")
    stage.GetRootLayer().Save()
    report = tmp_path / "r.json"
    text = "The room is quiet. The giraffes are velvet."
    code, _, err = run(capsys, "apply", str(tmp_path / "s.usda"), "--text", text, "-o", str(tmp_path / "o.usda"),
                       "--report", str(report), "--predictor", "retrieval")  # fmt: skip
    assert code == 7 and "first:" in err
    rows = json.loads(report.read_text())["unmatched"]
    assert [r.get("mention") for r in rows] == [None, "giraffes"] and all(r["reason"] for r in rows)
    assert not (tmp_path / "o.usda").exists()


def test_apply_summarises_a_look_bound_on_many_prims(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    """Issue 22: a layout's hundreds of prims with one look print as one line with a count (the report keeps
    every binding); a look on a few prims still lists each."""
    stage = Usd.Stage.CreateNew(str(tmp_path / "s.usda"))
    UsdGeom.Xform.Define(stage, "/World")
    for i in range(40):
        cube_mesh(stage, f"/World/Chair_{i}")
    cube_mesh(stage, "/World/Table")
    stage.GetRootLayer().Save()
    report = tmp_path / "r.json"
    code, out, _ = run(capsys, "apply", str(tmp_path / "s.usda"), "--text", "The chairs are oak. The table is walnut.",
                       "-o", str(tmp_path / "o.usda"), "--report", str(report), "--predictor", "retrieval")  # fmt: skip
    assert code == 0
    assert "and 39 more prims  chairs" in out and "/World/Table" in out and len(out.splitlines()) < 10
    assert len(json.loads(report.read_text())["bindings"]) == 41


def _stage_with_its_own_error(path: Path) -> Path:
    """A stage whose input is invalid on its own: a material:binding relationship without MaterialBindingAPI."""
    stage = Usd.Stage.CreateNew(str(path))
    world = UsdGeom.Xform.Define(stage, "/World")
    stage.SetDefaultPrim(world.GetPrim())
    cube_mesh(stage, "/World/Vase")
    cube_mesh(stage, "/World/Stool", offset=(3, 0, 0))
    stage.GetPrimAtPath("/World/Stool").CreateRelationship("material:binding").SetTargets(["/World/Nothing"])
    stage.GetRootLayer().Save()
    return path


def test_validate_layer_counts_only_what_the_layer_authors(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """Issue 30: validating an output fails on the input asset's own errors; --layer checks what our layer authors,
    and apply's report keeps the input's errors apart from ours."""
    src = _stage_with_its_own_error(tmp_path / "scene.usda")
    out, report = tmp_path / "scene.looks.usda", tmp_path / "r.json"
    argv = ["apply", str(src), "--text", "The vase is blue glass.", "-o", str(out), "--report", str(report)]
    assert main([*argv, "--predictor", "retrieval"]) == 0
    doc = json.loads(report.read_text())
    assert doc["validation_errors"] == [] and doc["input_errors"], doc.get("input_errors")
    capsys.readouterr()
    assert main(["validate", str(out), "--json"]) == 8, "the whole stage has the input's error"
    whole = json.loads(capsys.readouterr().out)
    assert main(["validate", str(out), "--layer", "--json"]) == 0
    only = json.loads(capsys.readouterr().out)
    assert only["layer"] == str(out) and only["ok"] and only["input_findings"]
    assert len(only["findings"]) + len(only["input_findings"]) == len(whole["findings"])
    assert main(["validate", str(out), "--layer", str(tmp_path / "elsewhere.usda")]) == 4
    assert "expected one of the layers the stage composes" in capsys.readouterr().err


def test_an_output_over_another_stages_looks_layer_or_a_forged_one_is_refused(tmp_path: Path) -> None:
    """Issue 32: an output over another stage's looks layer (one we wrote) was replaced without a word, and a
    hand-made layer carrying our provenance key was treated as ours."""
    a, b = tmp_path / "a.usda", tmp_path / "b.usda"
    for p in (a, b):
        stage = Usd.Stage.CreateNew(str(p))
        stage.SetDefaultPrim(UsdGeom.Xform.Define(stage, "/World").GetPrim())
        cube_mesh(stage, "/World/Vase")
        stage.GetRootLayer().Save()
    out = tmp_path / "looks.usda"
    run = ["--text", "The vase is blue glass.", "-o", str(out), "--predictor", "retrieval"]
    assert main(["apply", str(a), *run]) == 0
    assert main(["apply", str(a), *run]) == 0, "a re-run over its own looks layer"
    assert main(["apply", str(b), *run]) == 6, "another stage's looks layer"
    assert main(["apply", str(b), *run, "--overwrite"]) == 0
    forged = out.read_text().replace("Blue_Glass", "Red_Glass")  # hand-edited: our key, a stale digest
    out.write_text(forged)
    assert main(["apply", str(b), *run]) == 6
    assert out.read_text() == forged


def test_apply_root_confines_every_composed_file_and_output(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """Issue 32: one confinement check for the CLI's --root and the service - a clip, reference or output outside
    the root is refused before USD reads anything."""
    root, outside = tmp_path / "root", tmp_path / "outside"
    root.mkdir()
    outside.mkdir()
    (outside / "secret.usda").write_text('#usda 1.0\ndef Mesh "Leak" {}\n')
    stage = Usd.Stage.CreateNew(str(root / "scene.usda"))
    stage.SetDefaultPrim(UsdGeom.Xform.Define(stage, "/World").GetPrim())
    cube_mesh(stage, "/World/Vase")
    stage.GetRootLayer().Save()
    ok = ["apply", str(root / "scene.usda"), "--text", "The vase is glass.", "--predictor", "retrieval"]
    assert main([*ok, "-o", str(root / "looks.usda"), "--root", str(root)]) == 0
    assert main([*ok, "-o", str(outside / "looks.usda"), "--root", str(root)]) == 4
    assert "--output" in capsys.readouterr().err and not (outside / "looks.usda").exists()
    clips = '#usda 1.0\ndef "A" (clips = {dictionary default = {asset[] assetPaths = [@../outside/secret.usda@]}}) {}\n'
    (root / "clipped.usda").write_text(clips)
    argv = ["apply", str(root / "clipped.usda"), "--text", "The leak is oak.", "-o", str(root / "c.usda")]
    assert main([*argv, "--root", str(root)]) == 4
    err = capsys.readouterr().err
    assert "'../outside/secret.usda', which is outside the --root folders" in err and "Leak" not in err
