"""`apply` as a user runs it on stages nobody here built: the usd-wg assets (integration tier) and a generated
multi-material asset with instances, lights and a camera (always)."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest
from pxr import Gf, Sdf, Usd, UsdGeom, UsdLux, UsdShade

from usd_text2mat.app.cli import main

from ..conftest import tree_digest
from ..helpers import bound, cube_mesh, new_errors


def _material(stage: Usd.Stage, path: str) -> UsdShade.Material:
    mat = UsdShade.Material.Define(stage, path)
    ps = UsdShade.Shader.Define(stage, f"{path}/PS")
    ps.CreateIdAttr("UsdPreviewSurface")
    mat.CreateSurfaceOutput().ConnectToSource(ps.ConnectableAPI().CreateOutput("surface", Sdf.ValueTypeNames.Token))
    return mat


def _subset(mesh: UsdGeom.Mesh, name: str, faces: list[int], mat: UsdShade.Material) -> None:
    sub = UsdGeom.Subset.Define(mesh.GetPrim().GetStage(), mesh.GetPath().AppendChild(name))
    sub.CreateElementTypeAttr("face")
    sub.CreateIndicesAttr(faces)
    sub.CreateFamilyNameAttr("materialBind")
    UsdShade.MaterialBindingAPI.Apply(sub.GetPrim()).Bind(mat)


def make_car_scene(path: Path) -> Path:
    """/World/Garage: a car component (body mesh: 5 faces paint, 1 face glass; tyres; chrome trim), an instanced
    pair of cones, a camera and a light; /World/Looks holds the asset's own materials."""
    stage = Usd.Stage.CreateNew(str(path))
    UsdGeom.SetStageUpAxis(stage, "Z")
    UsdGeom.SetStageMetersPerUnit(stage, 1.0)
    world = UsdGeom.Xform.Define(stage, "/World")
    stage.SetDefaultPrim(world.GetPrim())
    paint, glass, rubber, chrome = (
        _material(stage, f"/World/Looks/{n}") for n in ("Paint", "Glass", "Rubber", "Chrome")
    )
    car = UsdGeom.Xform.Define(stage, "/World/Garage/Car")
    Usd.ModelAPI(car.GetPrim()).SetKind("component")
    body = cube_mesh(stage, "/World/Garage/Car/Geom/Body", 2.0)
    UsdShade.MaterialBindingAPI.Apply(body.GetPrim()).Bind(paint)
    _subset(body, "paint", [0, 1, 2, 3, 4], paint)
    _subset(body, "window", [5], glass)
    tyres = cube_mesh(stage, "/World/Garage/Car/Geom/Tyres", 0.5, (0, 0, -1))
    UsdShade.MaterialBindingAPI.Apply(tyres.GetPrim()).Bind(rubber)
    trim = cube_mesh(stage, "/World/Garage/Car/Geom/Trim", 0.2, (1, 0, 0))
    UsdShade.MaterialBindingAPI.Apply(trim.GetPrim()).Bind(chrome)
    proxy = cube_mesh(stage, "/World/Garage/Car/Geom/Body_proxy", 2.0)
    proxy.CreatePurposeAttr(UsdGeom.Tokens.proxy)
    proto = UsdGeom.Xform.Define(stage, "/ConeProto")
    proto.GetPrim().SetSpecifier(Sdf.SpecifierClass)
    cube_mesh(stage, "/ConeProto/Cone", 0.3)
    for i in range(2):
        inst = UsdGeom.Xform.Define(stage, f"/World/Garage/TrafficCone_{i}")
        inst.AddTranslateOp().Set(Gf.Vec3d(4 + i, 0, 0))
        inst.GetPrim().GetInherits().AddInherit("/ConeProto")
        inst.GetPrim().SetInstanceable(True)
    UsdGeom.Camera.Define(stage, "/World/Garage/CarCamera")
    UsdLux.RectLight.Define(stage, "/World/Garage/CarLight")
    stage.GetRootLayer().Save()
    return path


@pytest.fixture()
def car_scene(tmp_path: Path) -> Path:
    return make_car_scene(tmp_path / "garage.usda")


def _apply(capsys: pytest.CaptureFixture[str], stage: Path, text: str, *extra: str) -> tuple[dict, Usd.Stage, Path]:
    out = stage.parent / "out.looks.usda"
    code = main(["apply", str(stage), "--text", text, "-o", str(out), "--json", "--predictor", "retrieval", *extra])
    stdout, err = capsys.readouterr()
    assert code == 0, err
    return json.loads(stdout), Usd.Stage.Open(str(out)), out


def test_whole_object_keeps_parts_with_their_own_looks(capsys: pytest.CaptureFixture[str], car_scene: Path) -> None:
    digest = tree_digest(car_scene.parent)
    doc, stage, out = _apply(capsys, car_scene, "The car is glossy red paint. The car camera is chrome.")
    red = "/World/Looks/Glossy_Red_Paint"
    assert bound(stage, "/World/Garage/Car/Geom/Body/paint") == red  # the main surface
    assert bound(stage, "/World/Garage/Car/Geom/Body/window") == "/World/Looks/Glass"  # kept
    assert bound(stage, "/World/Garage/Car/Geom/Tyres") == "/World/Looks/Rubber"
    assert bound(stage, "/World/Garage/Car/Geom/Trim") == "/World/Looks/Chrome"
    kept = {k["part"].rsplit("/", 1)[-1]: k["material"] for k in doc["kept_parts"]}
    assert kept == {"window": "/World/Looks/Glass", "Tyres": "/World/Looks/Rubber", "Trim": "/World/Looks/Chrome"}
    # the camera (and the light) take no material: the mention is reported, not bound
    assert not UsdShade.MaterialBindingAPI(stage.GetPrimAtPath("/World/Garage/CarCamera")).GetDirectBindingRel()
    assert [u["mention"] for u in doc["unmatched"] if "mention" in u] == ["car camera"]
    assert new_errors(Usd.Stage.Open(str(car_scene)), stage) == []
    after = tree_digest(car_scene.parent)
    del after[out.name]
    assert after == digest  # the input is byte-identical


def test_part_mentions_bind_parts(capsys: pytest.CaptureFixture[str], car_scene: Path) -> None:
    doc, stage, _ = _apply(capsys, car_scene, "The tyres are matte black rubber, and the car window is smoked glass.")
    assert bound(stage, "/World/Garage/Car/Geom/Tyres") == "/World/Looks/Matte_Black_Rubber"
    assert bound(stage, "/World/Garage/Car/Geom/Body/window") == "/World/Looks/Smoked_Glass"
    assert bound(stage, "/World/Garage/Car/Geom/Body/paint") == "/World/Looks/Paint"
    assert bound(stage, "/World/Garage/Car/Geom/Trim") == "/World/Looks/Chrome"
    assert {r["prim"].rsplit("/", 1)[-1] for r in doc["bindings"]} == {"Tyres", "window"}


def test_override_all_flattens(capsys: pytest.CaptureFixture[str], car_scene: Path) -> None:
    doc, stage, _ = _apply(capsys, car_scene, "The car is glossy red paint.", "--override", "all")
    for part in ("Body/paint", "Body/window", "Tyres", "Trim"):
        assert bound(stage, f"/World/Garage/Car/Geom/{part}") == "/World/Looks/Glossy_Red_Paint", part
    assert doc["kept_parts"] == [] and doc["bindings"][0]["strength"] == "strongerThanDescendants"


@pytest.mark.parametrize("variants", [[], ["--variants", "2"]])
def test_instancing_counts_unchanged(capsys: pytest.CaptureFixture[str], car_scene: Path, variants: list[str]) -> None:
    before = Usd.Stage.Open(str(car_scene))
    n_instances = sum(1 for p in before.Traverse() if p.IsInstance())
    doc, stage, _ = _apply(capsys, car_scene, "The traffic cones are orange plastic.", *variants)
    assert len(stage.GetPrototypes()) == len(before.GetPrototypes()) == 1
    assert sum(1 for p in stage.Traverse() if p.IsInstance()) == n_instances == 2
    looks = [stage.GetPrimAtPath(bound(stage, f"/World/Garage/TrafficCone_{i}/Cone") or "/") for i in range(2)]
    prompts = {m.GetCustomDataByKey("usd_text2mat")["prompt"] for m in looks}
    assert prompts == {"orange plastic"}  # with variants: each cone's switch material composes the chosen look
    assert bool(doc["variants"]) == bool(variants)


def test_lights_and_cameras_are_never_candidates(car_scene: Path) -> None:
    from usd_text2mat.usd.match import candidate_prims

    stage = Usd.Stage.Open(str(car_scene))
    names = {p.GetName() for p in candidate_prims(stage)}
    assert {"Body", "paint", "window", "Tyres", "Car", "Garage"} <= names
    assert not names & {"CarCamera", "CarLight", "Looks", "Paint", "Body_proxy"}


# ---------------------------------------------------------------- the usd-wg assets (integration tier)
@pytest.fixture()
def shaderball_copy(shared_assets: Path, tmp_path: Path) -> Path:
    dst = tmp_path / "StandardShaderBall"
    shutil.copytree(shared_assets / "StandardShaderBall", dst)
    return dst / "standard_shader_ball_scene.usda"


@pytest.mark.assets
def test_shaderball_restyles_the_ball_only(capsys: pytest.CaptureFixture[str], shaderball_copy: Path) -> None:
    digest = tree_digest(shaderball_copy.parent)
    root = "/standard_shader_ball_scene"
    text = "The shader ball is polished copper. The lights are white. The camera is gold."
    out = shaderball_copy.parent / "ball.looks.usda"
    code = main(["apply", str(shaderball_copy), "--text", text, "-o", str(out), "--json", "--predictor", "retrieval"])
    stdout, err = capsys.readouterr()
    assert code == 0, err
    doc = json.loads(stdout)
    stage = Usd.Stage.Open(str(out))
    assert bound(stage, f"{root}/shader_ball/material_surface") == f"{root}/Looks/Polished_Copper"
    for kept in ("core", "base"):
        assert bound(stage, f"{root}/shader_ball/neutral_objects/{kept}") == f"{root}/materials/neutral"
    assert bound(stage, f"{root}/box/back", UsdShade.Tokens.full) == f"{root}/materials/back"  # unmentioned
    assert {r["prim"] for r in doc["bindings"]} == {f"{root}/shader_ball"}
    assert {u["mention"] for u in doc["unmatched"]} == {"lights", "camera"}  # lighting and cameras: no looks
    assert doc["validation_errors"] == []
    # one summary line for the four .mtlx references, the full list in the report
    assert sum("MaterialX reference" in w for w in doc["warnings"]) == 1
    assert sum(".mtlx" in e for e in doc["composition_errors"]) == 4
    assert sum("MaterialX reference" in line for line in err.splitlines()) == 1 and err.count(".mtlx@") == 0
    after = tree_digest(shaderball_copy.parent)
    del after[out.name]
    assert after == digest


@pytest.mark.assets
def test_teapot_lid_is_a_part(capsys: pytest.CaptureFixture[str], teapot_copy: Path) -> None:
    out = teapot_copy.parent / "t.looks.usda"
    code = main(["apply", str(teapot_copy), "--text", "The teapot lid is polished gold.", "-o", str(out), "--json"])
    stdout, err = capsys.readouterr()
    assert code == 0, err
    assert json.loads(stdout)["validation_errors"] == []
    stage = Usd.Stage.Open(str(out))
    assert bound(stage, "/Teapot/Geometry/Lid") == "/Teapot/Looks/Polished_Gold"
    assert bound(stage, "/Teapot/Geometry/Body") == "/Teapot/Materials/Ceramic"  # the rest keeps its look


@pytest.mark.assets
def test_teapot_whole_object_and_its_parts_in_one_sentence(
    capsys: pytest.CaptureFixture[str], teapot_copy: Path
) -> None:
    out = teapot_copy.parent / "t.looks.usda"
    text = "The teapot is glossy cobalt blue porcelain, and its lid and handle are polished gold."
    code = main(["apply", str(teapot_copy), "--text", text, "-o", str(out), "--json", "--predictor", "retrieval"])
    stdout, err = capsys.readouterr()
    assert code == 0, err
    assert json.loads(stdout)["validation_errors"] == []
    stage = Usd.Stage.Open(str(out))
    looks = {p: bound(stage, f"/Teapot/Geometry/{p}") for p in ("Body", "Spout", "Lid", "Handle")}
    blue, gold = "/Teapot/Looks/Glossy_Cobalt_Blue_Porcelain", "/Teapot/Looks/Polished_Gold"
    assert looks == {"Body": blue, "Spout": blue, "Lid": gold, "Handle": gold}


@pytest.mark.assets
def test_carkit_tractor_main_surface_and_wheels(capsys: pytest.CaptureFixture[str], carkit_copy: Path) -> None:
    src = Usd.Stage.Open(str(carkit_copy))
    out = carkit_copy.parent / "c.looks.usda"
    text = "The tractor is glossy green paint. The tractor's wheels are black rubber."
    code = main(["apply", str(carkit_copy), "--text", text, "-o", str(out), "--json", "--predictor", "retrieval"])
    stdout, err = capsys.readouterr()
    assert code == 0, err
    doc = json.loads(stdout)
    stage = Usd.Stage.Open(str(out))
    body = "/vehicleVariant/tractorFullAsset/tractor/geo/tractor"
    looks = {p.GetName(): bound(stage, str(p.GetPath())) for p in stage.GetPrimAtPath(body).GetChildren()}
    # the main surface is the look covering most of the *visible* surface: the red body, not the larger grey
    # (146,446 cm^2 of the mesh against red's 112,581) that is mostly the hidden underside
    assert looks["_2_redMax"] == "/vehicleVariant/Looks/Glossy_Green_Paint"
    assert looks["_3_greyMediumMax"].endswith("/greyMediumMaterial")  # the other looks stay: grey, glass, lights
    assert looks["_4_windowMax"].endswith("/windowMaterial")
    assert looks["_5_frontLightMax"].endswith("/frontLightMaterial")
    chosen = next(m for m in doc["main_surfaces"] if m["object"] == body)  # the choice and runner-up are reported
    assert chosen["look"].endswith("/redMaterial") and chosen["runner_up"].endswith("/greyMediumMaterial")
    assert chosen["share"] > chosen["runner_up_share"] > 0
    wheels = [r for r in doc["bindings"] if "wheel" in r["prim"]]
    assert len(wheels) == 4 and all(r["prompt"] == "black rubber" for r in wheels)
    assert new_errors(src, stage) == []


@pytest.mark.assets
def test_carkit_sedan_front_lights_and_windows(capsys: pytest.CaptureFixture[str], carkit_copy: Path) -> None:
    """Written the way a user describes a car: "the front lights" are the sedan's frontLight mesh only - not the
    back lights, not the grey-light trim of the body and the wheels (a material name, "light grey")."""
    sedan = carkit_copy.parent / "sedan" / "asset" / "sedanFullAsset.usda"
    src = Usd.Stage.Open(str(sedan))
    out = sedan.parent / "s.looks.usda"
    text = (
        "The sedan is metallic blue car paint. Its windows are green bottle glass, the front lights are glowing"
        + " warm glass and the wheels are black rubber."
    )
    code = main(["apply", str(sedan), "--text", text, "-o", str(out), "--json", "--predictor", "retrieval"])
    stdout, err = capsys.readouterr()
    assert code == 0, err
    lights = [r["prim"].rsplit("/", 1)[-1] for r in json.loads(stdout)["bindings"] if r["mention"] == "front lights"]
    assert lights == ["_4_frontLightMax"]
    stage = Usd.Stage.Open(str(out))
    # the paint goes on the red body everyone sees, not on the larger grey-light trim that is mostly underneath
    assert bound(stage, "/sedanAsset/Sedan/geo/_7_redMax") == "/sedanAsset/Looks/Metallic_Blue_Car_Paint"
    assert bound(stage, "/sedanAsset/Sedan/geo/_9_greyLightMax").endswith("/greyLightMaterial")
    assert bound(stage, "/sedanAsset/Sedan/geo/_4_frontLightMax") == "/sedanAsset/Looks/Glowing_Warm_Glass"
    assert bound(stage, "/sedanAsset/Sedan/geo/_5_backLightMax").endswith("/backLightMaterial")
    assert bound(stage, "/sedanAsset/Sedan/geo/_8_windowMax") == "/sedanAsset/Looks/Green_Bottle_Glass"
    assert new_errors(src, stage) == []


@pytest.mark.assets
def test_carkit_catalogue_lines_bind_the_parts_people_mean(carkit_copy: Path) -> None:
    """Catalogue wording on Car Kit vehicles: a tyre is the wheel's darkest *neutral* part (not the formula
    wheel's red), and a label the look-named parts share ("Ambulance:") does not keep "the blue lights" on the
    front light."""
    from usd_text2mat import apply_text

    vehicles = carkit_copy.parent
    cases = [
        ("formula", "Race car tyres: soft black rubber.", "_1_greyMediumMax", "tyres"),
        ("ambulance", "Ambulance: the blue lights are glowing blue glass.", "_6_blueMax", "lights"),
    ]
    for name, text, part, word in cases:
        stage = Usd.Stage.Open(str(vehicles / name / "asset" / f"{name}FullAsset.usda"))
        stage.SetEditTarget(stage.GetSessionLayer())
        res = apply_text(stage, text, predictor="retrieval")
        got = {r.prim.rsplit("/", 1)[-1] for r in res.rows if word in str(r.mention)}
        assert got == {part}, (name, got)
