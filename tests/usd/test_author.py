from __future__ import annotations

from pathlib import Path

import pytest
from pxr import Usd, UsdGeom, UsdShade

from usd_text2mat.core.errors import InputError, PrimNotFoundError
from usd_text2mat.core.params import MaterialParams, MaterialPrediction
from usd_text2mat.usd.author import bind_material, define_look, material_params
from usd_text2mat.usd.layers import new_stage, open_stage, override_stage
from usd_text2mat.usd.validate import real_errors, validate_stage

from ..helpers import bound, cube_mesh, instanced_stage, new_errors

GLASS = MaterialPrediction(
    "clear glass",
    "Clear_Glass",
    MaterialParams(transmission_weight=0.95, specular_ior=1.52, specular_roughness=0.02),
    "test",
)
BRASS = MaterialPrediction(
    "polished brass",
    "Polished_Brass",
    MaterialParams(base_metalness=1.0, specular_roughness=0.1, base_color=(0.9, 0.78, 0.42)),
    "test",
)


def attr(stage: Usd.Stage, path: str) -> object:
    return stage.GetAttributeAtPath(path).Get()


def test_look_has_three_render_contexts_with_expected_values() -> None:
    stage, _ = new_stage()
    mat = define_look(stage, GLASS)
    assert str(mat.GetPath()) == "/World/Looks/Clear_Glass"
    for ctx, shader_name in [("", "PreviewSurface"), ("mdl", "MDLShader"), ("mtlx", "OpenPBR")]:
        src = mat.ComputeSurfaceSource(ctx)[0]
        assert src.GetPath().name == shader_name, ctx
    p = "/World/Looks/Clear_Glass"
    assert attr(stage, f"{p}/PreviewSurface.info:id") == "UsdPreviewSurface"
    # opacity keeps half of the light the (0.8 grey) tint absorbs: 1 - 0.95 + 0.95 * 0.5 * 0.2
    assert abs(attr(stage, f"{p}/PreviewSurface.inputs:opacity") - 0.145) < 1e-6  # type: ignore[operator]
    assert attr(stage, f"{p}/OpenPBR.info:id") == "ND_open_pbr_surface_surfaceshader"
    assert abs(attr(stage, f"{p}/OpenPBR.inputs:transmission_weight") - 0.95) < 1e-6  # type: ignore[operator]
    assert abs(attr(stage, f"{p}/OpenPBR.inputs:specular_ior") - 1.52) < 1e-6  # type: ignore[operator]
    assert attr(stage, f"{p}/MDLShader.info:mdl:sourceAsset").path == "OmniSurface.mdl"  # type: ignore[attr-defined]
    assert attr(stage, f"{p}/MDLShader.info:mdl:sourceAsset:subIdentifier") == "OmniSurface"
    assert attr(stage, f"{p}/MDLShader.inputs:enable_specular_transmission") is True
    for out in ("outputs:mdl:surface", "outputs:mdl:displacement", "outputs:mdl:volume"):
        assert stage.GetAttributeAtPath(f"{p}.{out}").HasAuthoredConnections()
    # input types follow the Sdr definitions exactly (color3f, float)
    assert str(stage.GetAttributeAtPath(f"{p}/PreviewSurface.inputs:diffuseColor").GetTypeName()) == "color3f"
    assert str(stage.GetAttributeAtPath(f"{p}/PreviewSurface.inputs:roughness").GetTypeName()) == "float"
    assert material_params(mat) == GLASS.params
    assert not real_errors(validate_stage(stage))


def test_omnipbr_variant_and_unique_names() -> None:
    stage, _ = new_stage()
    a = define_look(stage, BRASS, mdl="OmniPBR")
    b = define_look(stage, BRASS, mdl="OmniPBR")
    assert a.GetPath().name == "Polished_Brass" and b.GetPath().name == "Polished_Brass_2"
    p = str(a.GetPath())
    assert attr(stage, f"{p}/MDLShader.info:mdl:sourceAsset:subIdentifier") == "OmniPBR"
    assert attr(stage, f"{p}/MDLShader.inputs:metallic_constant") == 1.0
    assert abs(attr(stage, f"{p}/MDLShader.inputs:reflection_roughness_constant") - 0.1) < 1e-6  # type: ignore[operator]


def test_bind_purposes_and_errors() -> None:
    stage, _ = new_stage()
    cube_mesh(stage, "/World/Box")
    mat = define_look(stage, BRASS)
    rec = bind_material(stage, "/World/Box", mat, purpose="preview")
    assert rec[0].purpose == "preview"
    assert bound(stage, "/World/Box", UsdShade.Tokens.preview) == str(mat.GetPath())
    assert UsdShade.MaterialBindingAPI(stage.GetPrimAtPath("/World/Box")).GetDirectBindingRel("preview")
    assert stage.GetPrimAtPath("/World/Box").HasAPI(UsdShade.MaterialBindingAPI)
    with pytest.raises(PrimNotFoundError):
        bind_material(stage, "/World/Nope", mat)
    with pytest.raises(InputError):
        bind_material(stage, "World/Box", mat)
    with pytest.raises(InputError):
        bind_material(stage, str(mat.GetPath()), mat)


def test_instance_proxy_binds_instance_root_and_keeps_instancing(tmp_path: Path) -> None:
    src = open_stage(instanced_stage(tmp_path / "inst.usda"))
    before = src.stage.GetPrototypes()
    stage, _ = override_stage(src)
    mat = define_look(stage, BRASS)
    recs = bind_material(stage, "/World/Chair_0/Seat", mat)
    assert recs[0].bound_on == "/World/Chair_0" and recs[0].strength == "strongerThanDescendants"
    assert "instance" in recs[0].note
    assert bound(stage, "/World/Chair_0/Seat") == str(mat.GetPath())
    assert bound(stage, "/World/Chair_0/Legs") == str(mat.GetPath())
    assert bound(stage, "/World/Chair_1/Seat") == "/World/Chair_1/Looks/Old"  # the other instance is untouched
    assert len(stage.GetPrototypes()) == len(before) == 1
    assert not new_errors(src.stage, stage)


def test_geomsubset_bindings_are_respected() -> None:
    stage, _ = new_stage()
    mesh = cube_mesh(stage, "/World/Box")
    api = UsdShade.MaterialBindingAPI.Apply(mesh.GetPrim())
    top = api.CreateMaterialBindSubset("Top", [0, 1], UsdGeom.Tokens.face)
    rest = api.CreateMaterialBindSubset("Rest", [2, 3, 4, 5], UsdGeom.Tokens.face)
    old = define_look(stage, GLASS)
    UsdShade.MaterialBindingAPI.Apply(top.GetPrim()).Bind(old)
    new = define_look(stage, BRASS)
    recs = bind_material(stage, "/World/Box", new)
    assert {r.bound_on for r in recs} == {"/World/Box", "/World/Box/Top"}
    assert bound(stage, "/World/Box/Top") == str(new.GetPath())
    # binding one subset only changes that subset
    third = define_look(stage, GLASS)
    bind_material(stage, "/World/Box/Rest", third)
    assert bound(stage, "/World/Box/Rest") == str(third.GetPath())
    assert bound(stage, "/World/Box/Top") == str(new.GetPath())
    assert rest.GetPrim().IsValid()
    assert not real_errors(validate_stage(stage))


def test_lobes_reach_every_context_in_scene_units() -> None:
    """A tinted, scattering, coated, glowing, filmed, thin-walled look: each lobe lands on the OpenPBR input of
    its name, the OmniSurface input it maps to and, where UsdPreviewSurface has one, its approximation; lengths
    follow metersPerUnit (a centimetre stage)."""
    stage, _ = new_stage()
    UsdGeom.SetStageMetersPerUnit(stage, 0.01)
    params = MaterialParams(
        base_color=(0.5, 0.4, 0.3),
        transmission_weight=1.0,
        transmission_color=(0.8, 0.4, 0.05),
        transmission_depth=0.01,
        subsurface_weight=0.5,
        subsurface_color=(0.7, 0.4, 0.3),
        subsurface_radius=0.004,
        coat_weight=1.0,
        coat_color=(0.9, 0.2, 0.2),
        coat_ior=1.6,
        thin_film_weight=1.0,
        thin_film_thickness=0.4,
        emission_luminance=250.0,
        emission_color=(1.0, 0.5, 0.1),
        geometry_thin_walled=True,
    )
    mat = define_look(stage, MaterialPrediction("amber", "Amber", params, "test"))
    p = str(mat.GetPath())

    def near(name: str, want: object) -> None:
        got = attr(stage, f"{p}/{name}")
        if isinstance(want, tuple):
            assert all(abs(a - b) < 1e-5 for a, b in zip(got, want, strict=True)), (name, got)  # type: ignore[arg-type]
        else:
            assert abs(got - want) < 1e-4, (name, got)  # type: ignore[operator]

    near("OpenPBR.inputs:transmission_color", (0.8, 0.4, 0.05))
    near("OpenPBR.inputs:transmission_depth", 1.0)  # 0.01 m = 1 cm
    near("OpenPBR.inputs:subsurface_color", (0.7, 0.4, 0.3))
    near("OpenPBR.inputs:subsurface_radius", 0.4)  # 4 mm in centimetres
    near("OpenPBR.inputs:coat_color", (0.9, 0.2, 0.2))
    near("OpenPBR.inputs:coat_ior", 1.6)
    near("OpenPBR.inputs:thin_film_thickness", 0.4)  # micrometres, as OpenPBR
    near("OpenPBR.inputs:emission_luminance", 250.0)
    assert attr(stage, f"{p}/OpenPBR.inputs:geometry_thin_walled") is True
    near("MDLShader.inputs:specular_transmission_color", (0.8, 0.4, 0.05))
    near("MDLShader.inputs:subsurface_transmission_color", (0.7, 0.4, 0.3))
    near("MDLShader.inputs:subsurface_scale", 0.4)
    near("MDLShader.inputs:thin_film_thickness", 400.0)  # nanometres, as OmniSurface
    near("MDLShader.inputs:emission_intensity", 250.0 * 3.14159265)  # lux mode: exitance = pi L
    assert attr(stage, f"{p}/MDLShader.inputs:thin_walled") is True
    near("PreviewSurface.inputs:diffuseColor", (0.8, 0.4, 0.05))  # a transmissive look shows its tint
    near("PreviewSurface.inputs:emissiveColor", (2.5, 1.25, 0.25))  # 250 nits / 100-nit SDR white
    assert material_params(mat) == params  # the lobes survive customData
    assert not real_errors(validate_stage(stage))
