"""The physical-plausibility linter (``validate --physics``): each rule on its own, on stages, on the CLI."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from pxr import Gf, Sdf, UsdGeom, UsdShade

from usd_text2mat.app.cli import main
from usd_text2mat.usd.layers import new_stage
from usd_text2mat.usd.plausibility import RULES, SurfaceValues, check_physics, check_surface


def rules(v: SurfaceValues, mpu: float = 1.0) -> set[str]:
    return {f.rule for f in check_surface(v, mpu)}


PLAUSIBLE = [
    SurfaceValues(base_color=(0.18, 0.18, 0.18), specular_roughness=0.4),  # grey plastic
    SurfaceValues(base_color=(0.955, 0.638, 0.538), base_metalness=1.0, specular_roughness=0.1),  # copper
    SurfaceValues(base_color=(0.944, 0.776, 0.373), base_metalness=1.0, specular_roughness=0.2),  # gold
    SurfaceValues(base_color=(0.53, 0.51, 0.49), base_metalness=1.0, specular_roughness=0.5),  # iron
    SurfaceValues(transmission_weight=1.0, transmission_color=(0.9, 0.95, 0.9), specular_roughness=0.0),  # glass
    SurfaceValues(base_color=(0.02, 0.02, 0.02), specular_roughness=0.6),  # charcoal
    SurfaceValues(base_color=(0.83, 0.83, 0.8), specular_roughness=0.8),  # paper
    SurfaceValues(base_color=(0.6, 0.1, 0.08), specular_roughness=0.3, coat_weight=1.0, coat_ior=1.5),  # red paint
    SurfaceValues(base_color=(0.8, 0.5, 0.4), subsurface_weight=1.0, subsurface_radius=0.2),  # skin in cm (mpu .01)
]


@pytest.mark.parametrize("v", PLAUSIBLE)
def test_real_materials_pass(v: SurfaceValues) -> None:
    assert rules(v, 0.01 if v.subsurface_weight else 1.0) == set()


@pytest.mark.parametrize(
    ("v", "rule"),
    [
        (SurfaceValues(base_color=(1.0, 1.0, 1.0)), "albedo-range"),  # "white plastic" as a display colour
        (SurfaceValues(base_color=(0.0, 0.0, 0.0)), "albedo-range"),  # "black rubber"
        (SurfaceValues(base_color=(0.006, 0.006, 0.006)), "albedo-everyday"),  # Musou black: real, but check it
        (SurfaceValues(base_color=(0.97, 0.97, 0.97)), "albedo-everyday"),
        (SurfaceValues(base_color=(1.0, 0.0, 0.0)), "surface-gamut"),  # "red car paint"
        (SurfaceValues(base_color=(0.0, 0.0, 0.0), base_metalness=1.0), "metal-dark-f0"),  # "black cast iron"
        (SurfaceValues(base_color=(1.0, 0.53, 0.6), base_metalness=1.0), "metal-f0-colour"),  # "pink gold"
        (SurfaceValues(base_color=(0.3, 0.5, 0.9), base_metalness=1.0), "metal-f0-colour"),  # a blue "metal"
        (SurfaceValues(specular_ior=4.0), "dielectric-ior"),
        (SurfaceValues(specular_ior=0.8), "dielectric-ior"),
        (SurfaceValues(specular_roughness=0.0), "smooth-dielectric"),
        (SurfaceValues(base_color=(0.9, 0.9, 0.9), base_metalness=1.0, transmission_weight=1.0), "transmissive-metal"),
        (SurfaceValues(transmission_weight=1.0, transmission_color=(0.0, 0.0, 0.0)), "black-transmission"),
        (SurfaceValues(subsurface_weight=1.0, subsurface_radius=1.0), "subsurface-radius"),  # 1 m at mpu 1
        (SurfaceValues(coat_weight=1.0, coat_ior=2.5), "coat-ior"),
        (SurfaceValues(emission_luminance=-1.0), "negative-emission"),
        (SurfaceValues(base_metalness=1.5, base_color=(0.9, 0.9, 0.9)), "value-range"),
        (SurfaceValues(base_color=(1.2, 0.5, 0.5)), "value-range"),
    ],
)
def test_each_rule_fires_with_value_range_and_source(v: SurfaceValues, rule: str) -> None:
    found = [f for f in check_surface(v, 1.0, "/M", "/M/S") if f.rule == rule]
    assert found, check_surface(v)
    f = found[0]
    assert f.expected == RULES[rule].expected and f.source == RULES[rule].source and f.source
    assert f.material == "/M" and f.shader == "/M/S" and f.message and f.value is not None


def test_subsurface_radius_honours_meters_per_unit() -> None:
    skin = SurfaceValues(subsurface_weight=1.0, subsurface_radius=0.3)
    assert "subsurface-radius" not in rules(skin, 0.01)  # 3 mm in a centimetre scene
    assert "subsurface-radius" in rules(skin, 1.0)  # 30 cm in a metre scene: the wrong unit


def _stage_with_shaders() -> tuple[object, Path | None]:
    stage, _ = new_stage(meters_per_unit=1.0)
    looks = {}
    for name in ("Good", "White", "TexturedBlack"):
        mat = UsdShade.Material.Define(stage, f"/World/Looks/{name}")
        prev = UsdShade.Shader.Define(stage, f"/World/Looks/{name}/Preview")
        prev.CreateIdAttr("UsdPreviewSurface")
        pbr = UsdShade.Shader.Define(stage, f"/World/Looks/{name}/OpenPBR")
        pbr.CreateIdAttr("ND_open_pbr_surface_surfaceshader")
        mat.CreateSurfaceOutput().ConnectToSource(prev.ConnectableAPI(), "surface")
        mat.CreateSurfaceOutput("mtlx").ConnectToSource(pbr.ConnectableAPI(), "out")
        looks[name] = (prev, pbr)
    c3 = Sdf.ValueTypeNames.Color3f
    prev, pbr = looks["Good"]
    prev.CreateInput("diffuseColor", c3).Set(Gf.Vec3f(0.4, 0.3, 0.2))
    pbr.CreateInput("base_color", c3).Set(Gf.Vec3f(0.4, 0.3, 0.2))
    prev, pbr = looks["White"]
    prev.CreateInput("diffuseColor", c3).Set(Gf.Vec3f(1, 1, 1))
    pbr.CreateInput("base_color", c3).Set(Gf.Vec3f(1, 1, 1))
    prev, pbr = looks["TexturedBlack"]  # black, but from a texture: a network, not judged
    tex = UsdShade.Shader.Define(stage, "/World/Looks/TexturedBlack/Tex")
    tex.CreateIdAttr("UsdUVTexture")
    prev.CreateInput("diffuseColor", c3).ConnectToSource(tex.ConnectableAPI(), "rgb")
    pbr.CreateInput("base_color", c3).ConnectToSource(tex.ConnectableAPI(), "rgb")
    UsdGeom.Mesh.Define(stage, "/World/Box")
    return stage, None


def test_check_physics_reads_both_shader_kinds_and_skips_connections() -> None:
    stage, _ = _stage_with_shaders()
    found = check_physics(stage)
    where = {(f.shader, f.rule) for f in found}
    assert where == {
        ("/World/Looks/White/Preview", "albedo-range"),
        ("/World/Looks/White/OpenPBR", "albedo-range"),
        # the unauthored OpenPBR defaults are judged too: specular_roughness 0.3, base_color 0.8 - plausible;
        # UsdPreviewSurface's fallback diffuseColor 0.18 - plausible
    }, found


def test_cli_validate_physics(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    stage, _ = _stage_with_shaders()
    path = tmp_path / "s.usda"
    stage.GetRootLayer().Export(str(path))  # type: ignore[attr-defined]
    assert main(["validate", str(path)]) == 0  # without --physics only UsdValidation judges
    capsys.readouterr()
    assert main(["validate", str(path), "--physics", "--json"]) == 8
    doc = json.loads(capsys.readouterr().out)
    assert doc["ok"] is False and {f["rule"] for f in doc["physics"]} == {"albedo-range"}
    assert all(f["expected"] == "0.005-0.99" and "Spectralon" in f["source"] for f in doc["physics"])
    assert main(["validate", str(path), "--physics"]) == 8
    out = capsys.readouterr().out
    assert "physics: 2 implausible value(s), 0 to check" in out and "White/OpenPBR.inputs:base_color" in out


@pytest.mark.assets
def test_third_party_openpbr_materials(shared_assets: Path) -> None:
    """StandardShaderBall's own materials (usd-wg): nothing implausible; its neutral OpenPBR material has
    specular_roughness 0 on an opaque dielectric, which the linter asks to check."""
    from pxr import Usd

    stage = Usd.Stage.Open(str(shared_assets / "StandardShaderBall" / "standard_shader_ball_scene.usda"))
    found = check_physics(stage)
    assert not [f for f in found if f.severity == "implausible"], found
    assert {f.rule for f in found} <= {"smooth-dielectric"}


def test_check_physics_on_named_materials_only() -> None:
    """What apply uses on its own looks: only the Materials named (no traversal of a large stage)."""
    stage, _ = _stage_with_shaders()
    assert check_physics(stage, materials=["/World/Looks/Good"]) == []
    only_white = check_physics(stage, materials=["/World/Looks/White", "/World/Box", "/World/Missing"])
    assert {f.material for f in only_white} == {"/World/Looks/White"} and len(only_white) == 2


def test_pointer_gamut_volume_agrees_with_colour_science() -> None:
    """The once-built triangulation answers as colour-science's own (per-call) is_within_pointer_gamut."""
    colour = pytest.importorskip("colour")
    import numpy as np

    from usd_text2mat.materials.colour import in_pointer_gamut

    rng = np.random.default_rng(0)
    for rgb in rng.random((200, 3)):
        xyz = colour.RGB_to_XYZ(rgb, colour.RGB_COLOURSPACES["sRGB"], apply_cctf_decoding=False)
        assert in_pointer_gamut(tuple(rgb)) == bool(colour.is_within_pointer_gamut(xyz)), rgb


def test_a_dielectric_with_a_metals_ior_is_flagged_unless_its_name_is_high_index() -> None:
    """Issue 21: IOR > 2.0 on a non-metal is a metal's IOR left behind, unless the look names a high-index medium;
    a metal with a dielectric's F0 (0.04) is flagged too."""

    enamel = SurfaceValues(specular_ior=2.9, base_color=(0.5, 0.1, 0.1))
    assert [f.rule for f in check_surface(enamel, 1.0, "/World/Looks/Glossy_Red_Enamel")] == ["dielectric-metal-ior"]
    for name in ("/World/Looks/Cubic_Zirconia_Ring", "/World/Looks/diamond", "/World/Looks/RutileCrystal"):
        assert check_surface(enamel, 1.0, name) == [], name
    assert check_surface(SurfaceValues(specular_ior=1.9), 1.0, "/World/Looks/Flint_Glass") == []
    metal = SurfaceValues(base_metalness=1.0, base_color=(0.04, 0.04, 0.04))
    assert [f.rule for f in check_surface(metal, 1.0, "/World/Looks/M")] == ["metal-dark-f0"]


def _written(x: float) -> set[str]:
    """How a bound may be written in a rule's ``expected`` text: 0.005, 0.3 / 0.30, 2, 1e5."""
    return {f"{x:g}", f"{x:.2f}", f"{x:.0e}".replace("e+0", "e"), f"{x:.1f}"}


def test_every_rule_says_in_words_the_bounds_it_checks() -> None:
    """Issue 25: the numbers the checks compare with live on the rules; the words shown to users name the same."""
    bounded = [r for r in RULES.values() if r.low is not None or r.high is not None]
    assert len(bounded) >= 12
    for r in bounded:
        for bound in (r.low, r.high):
            if bound is not None:
                assert any(w in r.expected for w in _written(bound)), (r.name, bound, r.expected)


def test_the_docs_table_is_the_rules() -> None:
    """docs/physics.md's rule table says what RULES holds, word for word (so docs and code share the numbers)."""
    doc = (Path(__file__).resolve().parents[2] / "docs" / "physics.md").read_text(encoding="utf-8")
    rows = {}
    for line in doc.splitlines():
        if line.startswith("| `"):
            cells = [c.strip() for c in line.strip("|").split(" | ")]
            rows[cells[0].strip("`")] = cells[1:]
    assert set(rows) == set(RULES)
    for name, r in RULES.items():
        assert rows[name] == [r.severity, r.what, r.expected, r.source], name
