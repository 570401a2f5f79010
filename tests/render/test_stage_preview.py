from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from usd_text2mat.app.cli import main
from usd_text2mat.core.params import MaterialParams, MaterialPrediction
from usd_text2mat.render.stage_preview import gl_available, render_stage
from usd_text2mat.usd.author import bind_material, define_look
from usd_text2mat.usd.layers import new_stage

from ..conftest import ROOT
from ..helpers import cube_mesh

OK, WHY = gl_available()
pytestmark = [pytest.mark.gl, pytest.mark.skipif(not OK, reason=WHY or "no GL")]
REFERENCE = ROOT / "tests" / "data" / "kitchen_preview_ref.png"


def _pred(name: str, **kw: object) -> MaterialPrediction:
    return MaterialPrediction(name, name, MaterialParams(**kw), "test")  # type: ignore[arg-type]


def test_red_region_renders_red_and_covers_frame() -> None:
    stage, _ = new_stage()
    cube_mesh(stage, "/World/Box", size=2.0)
    bind_material(
        stage, "/World/Box", define_look(stage, _pred("red", base_color=(0.9, 0.02, 0.02), specular_roughness=0.8))
    )
    img = render_stage(stage, 160, 120).color.astype(float)
    bg = np.array([0.92, 0.92, 0.94]) * 255
    fg = np.abs(img - bg).sum(-1) > 30
    assert 0.05 < fg.mean() < 0.95  # the object covers part of the frame
    r, g, b = img[fg].mean(0)
    assert r > 2 * g and r > 2 * b


def test_metal_and_matte_balls_differ(tmp_path: Path) -> None:
    from usd_text2mat.render.stage_preview import render_swatches

    preds = [
        _pred("metal", base_metalness=1.0, specular_roughness=0.05, base_color=(0.9, 0.9, 0.9)),
        _pred("matte", base_metalness=0.0, specular_roughness=1.0, base_color=(0.9, 0.9, 0.9)),
    ]
    out = tmp_path / "swatch_test.png"
    render_swatches(preds, out, cell=128, columns=2)
    sheet = np.asarray(Image.open(out).convert("L"), float)
    metal, matte = sheet[:128, :128], sheet[:128, 128:256]
    assert abs(metal.std() - matte.std()) > 3.0  # a sharp highlight vs a smooth diffuse falloff
    assert np.abs(metal - matte).mean() > 5.0


def test_before_after_differ_and_match_reference(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    kitchen = ROOT / "samples" / "kitchen"
    png = tmp_path / "k.png"
    code = main(
        [
            "apply",
            str(kitchen / "kitchen.usda"),
            "--text-file",
            str(kitchen / "description.txt"),
            "-o",
            str(tmp_path / "k.usda"),
            "--preview",
            str(png),
            "--before-after",
            "--size",
            "320x240",
        ]
    )
    assert code == 0, capsys.readouterr().err
    img = np.asarray(Image.open(png).convert("RGB"), float)
    before, after = img[:, :320], img[:, 328:]
    assert np.abs(before - after).mean() > 2.0
    if os.environ.get("TEXT2MAT_REGENERATE"):
        REFERENCE.parent.mkdir(exist_ok=True)
        Image.open(png).save(REFERENCE)
    ref = np.asarray(Image.open(REFERENCE).convert("RGB"), float)
    assert ref.shape == img.shape
    assert np.abs(ref - img).mean() < 6.0  # tolerance for rasteriser differences; TEXT2MAT_REGENERATE=1 rewrites


def test_preview_command_and_errors(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    kitchen = ROOT / "samples" / "kitchen" / "kitchen_instanced.usda"
    png = tmp_path / "p.png"
    assert main(["preview", str(kitchen), "-o", str(png), "--size", "200x150"]) == 0
    assert Image.open(png).size == (200, 150)
    assert main(["preview", str(kitchen), "-o", str(tmp_path / "p.jpg")]) == 6
    assert main(["preview", str(kitchen), "-o", str(png), "--size", "big"]) == 4
    capsys.readouterr()


def _coverage(img: np.ndarray) -> np.ndarray:
    bg = np.array([0.92, 0.92, 0.94]) * 255
    return np.abs(img.astype(float) - bg).sum(-1) > 30


def test_point_instancer_is_expanded() -> None:
    from pxr import Gf, UsdGeom, Vt

    def stage_with(n: int):  # type: ignore[no-untyped-def]
        stage, _ = new_stage()
        UsdGeom.Cube.Define(stage, "/World/Ground").GetSizeAttr().Set(0.1)  # fixes the framing across runs
        inst = UsdGeom.PointInstancer.Define(stage, "/World/Trees")
        cube_mesh(stage, "/World/Trees/Prototypes/Box", size=1.0)
        inst.CreatePrototypesRel().SetTargets(["/World/Trees/Prototypes/Box"])
        inst.CreatePositionsAttr(Vt.Vec3fArray([Gf.Vec3f(3.0 * i - 3.0, 0, 0) for i in range(n)]))
        inst.CreateProtoIndicesAttr(Vt.IntArray([0] * n))
        UsdGeom.Cube.Define(stage, "/World/FarLeft").GetSizeAttr().Set(0.1)
        UsdGeom.Xformable(stage.GetPrimAtPath("/World/FarLeft")).AddTranslateOp().Set(Gf.Vec3d(-6, 0, 0))
        UsdGeom.Xformable(stage.GetPrimAtPath("/World/Ground")).AddTranslateOp().Set(Gf.Vec3d(6, 0, 0))
        return stage

    one = render_stage(stage_with(1), 200, 100)
    three = render_stage(stage_with(3), 200, 100)
    assert three.triangles - one.triangles == 2 * 12  # two more instances of the 12-triangle box
    ratio = _coverage(three.color).mean() / _coverage(one.color).mean()
    assert 2.3 < ratio < 3.5, ratio  # three boxes drawn where the prototype alone drew one


def test_authored_normals_are_used() -> None:
    """A faceted cylinder with smooth (faceVarying) normals shades continuously; a polygonal one (subdivision
    scheme none) without them shows facets; a subdivision surface (USD's default scheme) without normals is
    shaded smooth, as its limit surface would be."""
    import trimesh
    from pxr import UsdGeom, Vt

    m = trimesh.creation.cylinder(radius=1.0, height=2.0, sections=8)

    def stage_with(normals: bool, scheme: str = "none"):  # type: ignore[no-untyped-def]
        stage, _ = new_stage()
        mesh = UsdGeom.Mesh.Define(stage, "/World/Can")
        mesh.CreateSubdivisionSchemeAttr(scheme)
        mesh.CreatePointsAttr(Vt.Vec3fArray.FromNumpy(np.asarray(m.vertices, np.float32)))
        mesh.CreateFaceVertexCountsAttr(Vt.IntArray([3] * len(m.faces)))
        mesh.CreateFaceVertexIndicesAttr(Vt.IntArray(np.asarray(m.faces).ravel().tolist()))
        if normals:
            fv = np.asarray(m.vertex_normals, np.float32)[np.asarray(m.faces).ravel()]
            mesh.CreateNormalsAttr(Vt.Vec3fArray.FromNumpy(fv))
            mesh.SetNormalsInterpolation(UsdGeom.Tokens.faceVarying)
        return stage

    flat = render_stage(stage_with(False), 200, 150).color.astype(float)
    smooth = render_stage(stage_with(True), 200, 150).color.astype(float)
    assert np.abs(flat - smooth).mean() > 1.0

    inside = _coverage(flat) & _coverage(smooth)
    for _ in range(3):  # erode: silhouette edges are not facet edges
        inside &= np.roll(inside, 1, 0) & np.roll(inside, -1, 0) & np.roll(inside, 1, 1) & np.roll(inside, -1, 1)

    def jumps(img: np.ndarray) -> float:  # big steps between neighbouring interior pixels = facet edges
        g = np.abs(np.diff(img.mean(-1), axis=1))
        return float((g[inside[:, 1:]] > 6).sum())

    assert jumps(smooth) < 0.5 * jumps(flat), (jumps(smooth), jumps(flat))
    subdiv = render_stage(stage_with(False, "catmullClark"), 200, 150).color.astype(float)
    assert jumps(subdiv) < 0.5 * jumps(flat), (jumps(subdiv), jumps(flat))


def test_framing_is_unit_independent() -> None:
    """The same box in centimetres (metersPerUnit 0.01) and in metres frames identically."""
    from pxr import UsdGeom

    images = []
    for size, mpu in ((200.0, 0.01), (2.0, 1.0)):
        stage, _ = new_stage()
        UsdGeom.SetStageMetersPerUnit(stage, mpu)
        cube_mesh(stage, "/World/Box", size=size)
        images.append(render_stage(stage, 160, 120).color.astype(float))
    assert np.abs(images[0] - images[1]).mean() < 1.0


def test_stage_camera_is_the_default_view() -> None:
    """A stage with a camera is seen through it (render settings' camera first); 'frame' frames the stage."""
    from pxr import Gf, UsdGeom, UsdRender

    stage, _ = new_stage()
    UsdGeom.Cube.Define(stage, "/World/Box")
    for name, z in (("Wide", 12.0), ("Close", 4.0)):
        cam = UsdGeom.Camera.Define(stage, f"/World/{name}")
        cam.AddTranslateOp().Set(Gf.Vec3d(0, -z, 0))
        cam.AddRotateXOp().Set(90.0)
    first = render_stage(stage, 160, 120)
    assert first.camera == "/World/Wide"
    settings = UsdRender.Settings.Define(stage, "/Render/Settings")
    settings.CreateCameraRel().SetTargets(["/World/Close"])
    stage.SetMetadata("renderSettingsPrimPath", "/Render/Settings")
    close = render_stage(stage, 160, 120)
    framed = render_stage(stage, 160, 120, camera="frame")
    assert close.camera == "/World/Close" and framed.camera is None
    covered = [float(_coverage(r.color.astype(float)).mean()) for r in (first, close)]
    assert covered[1] > 2 * covered[0], covered  # the close camera sees the box larger


def test_ball_swatch_of_an_emitter_keeps_its_hue() -> None:
    """A 1000-nit neon would clip to white through the renderer's tone curve; the swatch lays the glow over the
    ball in its own hue, and a look without emission is the renderer's image unchanged."""
    pytest.importorskip("torch")
    from usd_text2mat.core.params import MaterialParams, MaterialPrediction
    from usd_text2mat.render.ball import render_params
    from usd_text2mat.render.stage_preview import swatch_tiles

    neon = MaterialParams(base_color=(0.9, 0.9, 0.9), emission_luminance=1000.0, emission_color=(1.0, 0.15, 0.03))
    brass = MaterialParams(base_metalness=1.0, base_color=(0.91, 0.78, 0.42), specular_roughness=0.2)
    tiles = swatch_tiles(
        [MaterialPrediction(n, n, p, "test") for n, p in (("neon", neon), ("brass", brass))], 48, "ball"
    )
    r, g, b = tiles[0][20:28, 20:28].reshape(-1, 3).mean(0)
    assert r > 200 and r > g + 80 and g > b  # red-orange, not white
    assert abs(tiles[1].astype(int) - render_params([brass], 48)[0].astype(int)).max() <= 1


def test_gl_swatch_shows_a_medium_s_tint_and_a_glow() -> None:
    """The GL stand-in: a transmissive look is drawn in its transmission colour, emission as pyrender's emissive
    factor (capped at SDR white)."""
    from usd_text2mat.core.params import MaterialParams, MaterialPrediction
    from usd_text2mat.render.stage_preview import swatch_tiles

    clear = MaterialParams(transmission_weight=1.0, base_color=(0.9, 0.9, 0.9))
    looks = {
        "syrup": clear.with_(transmission_color=(0.86, 0.55, 0.1)),
        "glass": clear,
        "dark": MaterialParams(base_color=(0.05, 0.05, 0.05), specular_roughness=0.8),
        "neon": MaterialParams(base_color=(0.05, 0.05, 0.05), specular_roughness=0.8, emission_luminance=1000.0,
                               emission_color=(1.0, 0.15, 0.03)),
    }  # fmt: skip
    drawn = swatch_tiles([MaterialPrediction(k, k, p, "t") for k, p in looks.items()], 64, "gl")
    tiles = dict(zip(looks, drawn, strict=True))
    centre = (slice(28, 36), slice(28, 36))

    def mean(name: str) -> np.ndarray:
        return tiles[name][centre].reshape(-1, 3).mean(0)

    syrup, glass = mean("syrup"), mean("glass")
    assert syrup[0] - syrup[2] > glass[0] - glass[2] + 20  # amber, where clear glass is grey
    neon, dark = mean("neon"), mean("dark")
    assert neon[0] > dark[0] + 100 and neon[0] > neon[2] + 100


def _textured_quad(tmp_path: Path, with_st: bool) -> object:
    """A 2 m quad facing +Z bound to a UsdPreviewSurface whose diffuseColor reads a left-red / right-blue image."""
    from pxr import Gf, Sdf, UsdGeom, UsdShade, Vt

    img = np.zeros((8, 8, 3), np.uint8)
    img[:, :4] = (230, 10, 10)
    img[:, 4:] = (10, 10, 230)
    Image.fromarray(img).save(tmp_path / "halves.png")
    from pxr import Usd

    stage = Usd.Stage.CreateNew(str(tmp_path / "q.usda"))  # a file: the texture path resolves beside it
    UsdGeom.SetStageUpAxis(stage, "Z")
    mesh = UsdGeom.Mesh.Define(stage, "/World/Quad")
    mesh.CreatePointsAttr([Gf.Vec3f(-1, -1, 0), Gf.Vec3f(1, -1, 0), Gf.Vec3f(1, 1, 0), Gf.Vec3f(-1, 1, 0)])
    mesh.CreateFaceVertexCountsAttr([4])
    mesh.CreateFaceVertexIndicesAttr([0, 1, 2, 3])
    mesh.CreateSubdivisionSchemeAttr("none")
    if with_st:
        st = UsdGeom.PrimvarsAPI(mesh).CreatePrimvar("st", Sdf.ValueTypeNames.TexCoord2fArray, UsdGeom.Tokens.vertex)
        st.Set(Vt.Vec2fArray([(0, 0), (1, 0), (1, 1), (0, 1)]))
    mat = UsdShade.Material.Define(stage, "/World/Looks/Halves")
    ps = UsdShade.Shader.Define(stage, "/World/Looks/Halves/PS")
    ps.CreateIdAttr("UsdPreviewSurface")
    tex = UsdShade.Shader.Define(stage, "/World/Looks/Halves/Tex")
    tex.CreateIdAttr("UsdUVTexture")
    tex.CreateInput("file", Sdf.ValueTypeNames.Asset).Set("./halves.png")
    reader = UsdShade.Shader.Define(stage, "/World/Looks/Halves/St")
    reader.CreateIdAttr("UsdPrimvarReader_float2")
    reader.CreateInput("varname", Sdf.ValueTypeNames.String).Set("st")
    tex.CreateInput("st", Sdf.ValueTypeNames.Float2).ConnectToSource(
        reader.ConnectableAPI(), "result", UsdShade.AttributeType.Output, Sdf.ValueTypeNames.Float2
    )
    ps.CreateInput("diffuseColor", Sdf.ValueTypeNames.Color3f).ConnectToSource(
        tex.ConnectableAPI(), "rgb", UsdShade.AttributeType.Output, Sdf.ValueTypeNames.Float3
    )
    mat.CreateSurfaceOutput().ConnectToSource(ps.ConnectableAPI(), "surface")
    UsdShade.MaterialBindingAPI.Apply(mesh.GetPrim()).Bind(mat)
    cam = UsdGeom.Camera.Define(stage, "/World/Cam")
    cam.AddTranslateOp().Set(Gf.Vec3d(0, 0, 6))
    return stage


def test_the_assets_own_texture_is_drawn_through_its_uvs(tmp_path: Path) -> None:
    """Issue 22: previews read UsdUVTexture - the quad shows red on its left and blue on its right."""
    img = render_stage(_textured_quad(tmp_path, with_st=True), 120, 120, camera="/World/Cam").color.astype(float)
    row = img[60]
    left, right = row[30:50].mean(0), row[70:90].mean(0)
    assert left[0] > 2 * left[2] and right[2] > 2 * right[0]


def test_a_texture_without_uvs_draws_its_mean_colour(tmp_path: Path) -> None:
    """Without the primvar the texture's mean (linear) colour is the look: purple, not the 18 % grey fallback."""
    img = render_stage(_textured_quad(tmp_path, with_st=False), 120, 120, camera="/World/Cam").color.astype(float)
    r, g, b = img[50:70, 50:70].reshape(-1, 3).mean(0)
    assert r > 2 * g and b > 2 * g and abs(r - b) < 25


@pytest.mark.assets
def test_carkit_sedan_previews_its_red_body(shared_assets: Path) -> None:
    """The Car Kit's looks are UsdUVTexture colour swatches: the sedan previews red, not 18 % grey."""
    from pxr import Usd

    stage = Usd.Stage.Open(str(shared_assets / "USD_Mini_Car_Kit/assets/vehicles/sedan/asset/sedanFullAsset.usda"))
    img = render_stage(stage, 160, 120).color.astype(float)
    red = (img[..., 0] > 1.6 * img[..., 1]) & (img[..., 0] > 1.6 * img[..., 2])
    assert red.mean() > 0.1


def test_instances_are_drawn_once_per_prototype_and_look(tmp_path: Path) -> None:
    """Instance proxies and PointInstancer instances are drawn as GL instances of one prototype batch."""
    from pxr import Usd

    from usd_text2mat.render.stage_preview.scene import collect

    from ..helpers import instanced_stage

    stage = Usd.Stage.Open(str(instanced_stage(tmp_path / "inst.usda")))
    shared = [b for b in collect(stage, "") if b.poses is not None]
    assert shared and all(len(b.poses) == 2 for b in shared)  # Chair_0 and Chair_1 share each prototype batch
    img = render_stage(stage, 160, 120).color.astype(float)
    assert (np.abs(img - np.array([0.92, 0.92, 0.94]) * 255).sum(-1) > 30).mean() > 0.02  # both drawn
