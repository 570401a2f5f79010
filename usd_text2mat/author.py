"""Author looks (UsdShade Materials) and bind them. Functions take a ``Usd.Stage``; only the CLI saves files.

Each look is one ``UsdShade.Material`` under ``/<defaultPrim>/Looks`` with three surface terminals:

* ``outputs:surface`` - ``UsdPreviewSurface`` (universal; Storm, usdview, every Hydra delegate);
* ``outputs:mdl:surface`` (+ ``mdl:displacement``/``mdl:volume``) - OmniSurface (default) or OmniPBR;
* ``outputs:mtlx:surface`` - MaterialX ``ND_open_pbr_surface_surfaceshader``.

The canonical parameters and prompt are kept on the Material as ``customData["usd_text2mat"]``.
``docs/parameters.md`` documents how each parameter maps to each target.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum
from typing import Any

from pxr import Gf, Sdf, Usd, UsdGeom, UsdShade

from .errors import AuthoringError, InputError, PrimNotFoundError
from .names import look_name, unique_name
from .params import MaterialParams, MaterialPrediction

__all__ = [
    "Binding",
    "MdlShader",
    "Purpose",
    "bind_material",
    "define_look",
    "looks_scope",
    "material_params",
]

LOOKS = "Looks"
CUSTOM_KEY = "usd_text2mat"


class MdlShader(StrEnum):
    OMNI_SURFACE = "OmniSurface"
    OMNI_PBR = "OmniPBR"


class Purpose(StrEnum):
    ALL = "all"
    FULL = "full"
    PREVIEW = "preview"

    @property
    def token(self) -> str:
        return {"all": UsdShade.Tokens.allPurpose, "full": UsdShade.Tokens.full, "preview": UsdShade.Tokens.preview}[
            self.value
        ]


def _color(c: tuple[float, float, float]) -> Gf.Vec3f:
    return Gf.Vec3f(float(c[0]), float(c[1]), float(c[2]))


F, C3, B = Sdf.ValueTypeNames.Float, Sdf.ValueTypeNames.Color3f, Sdf.ValueTypeNames.Bool


def _preview_inputs(p: MaterialParams) -> dict[str, tuple[Any, Any]]:
    return {
        "diffuseColor": (C3, _color(p.base_color)),
        "metallic": (F, p.base_metalness),
        "roughness": (F, p.specular_roughness),
        "clearcoat": (F, p.coat_weight),
        "clearcoatRoughness": (F, p.coat_roughness),
        "ior": (F, p.specular_ior),
        "opacity": (F, 1.0 - p.transmission_weight),
    }


def _omni_surface_inputs(p: MaterialParams) -> dict[str, tuple[Any, Any]]:
    col = _color(p.base_color)
    return {
        "diffuse_reflection_weight": (F, 1.0),
        "diffuse_reflection_color": (C3, col),
        "metalness": (F, p.base_metalness),
        "specular_reflection_weight": (F, p.specular_weight),
        "specular_reflection_roughness": (F, p.specular_roughness),
        "specular_reflection_ior": (F, p.specular_ior),
        "specular_reflection_anisotropy": (F, p.specular_roughness_anisotropy),
        "coat_weight": (F, p.coat_weight),
        "coat_roughness": (F, p.coat_roughness),
        "specular_retro_reflection_weight": (F, p.fuzz_weight),
        "enable_diffuse_transmission": (B, p.subsurface_weight > 0.0),
        "subsurface_weight": (F, p.subsurface_weight),
        "subsurface_scattering_color": (C3, col),
        "enable_specular_transmission": (B, p.transmission_weight > 0.0),
        "specular_transmission_weight": (F, p.transmission_weight),
        "specular_transmission_color": (C3, col),
    }


def _omni_pbr_inputs(p: MaterialParams) -> dict[str, tuple[Any, Any]]:
    d: dict[str, tuple[Any, Any]] = {
        "diffuse_color_constant": (C3, _color(p.base_color)),
        "metallic_constant": (F, p.base_metalness),
        "reflection_roughness_constant": (F, p.specular_roughness),
        "specular_level": (F, 0.5 * p.specular_weight),
    }
    if p.transmission_weight > 0.0:
        d["enable_opacity"] = (B, True)
        d["opacity_constant"] = (F, 1.0 - p.transmission_weight)
    return d


def _openpbr_inputs(p: MaterialParams) -> dict[str, tuple[Any, Any]]:
    col = _color(p.base_color)
    return {
        "base_color": (C3, col),
        "base_metalness": (F, p.base_metalness),
        "specular_weight": (F, p.specular_weight),
        "specular_roughness": (F, p.specular_roughness),
        "specular_roughness_anisotropy": (F, p.specular_roughness_anisotropy),
        "specular_ior": (F, p.specular_ior),
        "coat_weight": (F, p.coat_weight),
        "coat_roughness": (F, p.coat_roughness),
        "fuzz_weight": (F, p.fuzz_weight),
        "subsurface_weight": (F, p.subsurface_weight),
        "subsurface_color": (C3, col),
        "transmission_weight": (F, p.transmission_weight),
        "transmission_color": (C3, col),
    }


def _set_inputs(shader: UsdShade.Shader, inputs: dict[str, tuple[Any, Any]]) -> None:
    for name, (typ, value) in inputs.items():
        shader.CreateInput(name, typ).Set(float(value) if typ == F else value)


def looks_scope(stage: Usd.Stage) -> Sdf.Path:
    """``/<defaultPrim>/Looks`` (created as a Scope if missing); ``/Looks`` when the stage has no default prim."""
    root = stage.GetDefaultPrim()
    base = root.GetPath() if root and root.IsValid() else Sdf.Path.absoluteRootPath
    path = base.AppendChild(LOOKS)
    prim = stage.GetPrimAtPath(path)
    if not prim:
        UsdGeom.Scope.Define(stage, path)
    elif not prim.IsA(UsdGeom.Scope) and prim.GetTypeName() not in ("Scope", ""):
        raise AuthoringError(f"{path} exists as a {prim.GetTypeName()}; expected a Scope to hold the looks")
    return path


def define_look(
    stage: Usd.Stage,
    prediction: MaterialPrediction,
    mdl: MdlShader | str = MdlShader.OMNI_SURFACE,
    mdl_module_dir: str | None = None,
    scope: Sdf.Path | None = None,
) -> UsdShade.Material:
    """Define one Material holding the preview, MDL and OpenPBR shaders for ``prediction``.

    Args:
        stage: stage whose current edit target receives the opinions.
        prediction: prompt, name and parameters. The prim name is made unique within the scope.
        mdl: which Omniverse MDL material the MDL shader references (OmniSurface or OmniPBR).
        mdl_module_dir: when given, the MDL shader references the standalone module ``<dir>/<Name>.mdl``
            (a path relative to the output layer) and its exported material ``<Name>`` instead of an
            Omniverse template; the caller writes that module (:func:`usd_text2mat.mdl.mdl_module_text`).
        scope: parent prim path; default :func:`looks_scope`.
    """
    mdl = MdlShader(mdl)
    scope = scope or looks_scope(stage)
    parent = stage.GetPrimAtPath(scope)
    taken = {c.GetName() for c in parent.GetAllChildren()} if parent else set()
    name = unique_name(look_name(prediction.name), taken)
    p = prediction.params
    mat = UsdShade.Material.Define(stage, scope.AppendChild(name))
    mat_path = mat.GetPath()

    ps = UsdShade.Shader.Define(stage, mat_path.AppendChild("PreviewSurface"))
    ps.CreateIdAttr("UsdPreviewSurface")
    _set_inputs(ps, _preview_inputs(p))
    mat.CreateSurfaceOutput().ConnectToSource(ps.ConnectableAPI().CreateOutput("surface", Sdf.ValueTypeNames.Token))

    md = UsdShade.Shader.Define(stage, mat_path.AppendChild("MDLShader"))
    if mdl_module_dir:
        md.SetSourceAsset(Sdf.AssetPath(f"{mdl_module_dir.rstrip('/')}/{name}.mdl"), "mdl")
        md.SetSourceAssetSubIdentifier(name, "mdl")
    else:
        md.SetSourceAsset(Sdf.AssetPath(f"{mdl.value}.mdl"), "mdl")
        md.SetSourceAssetSubIdentifier(mdl.value, "mdl")
        _set_inputs(md, _omni_surface_inputs(p) if mdl is MdlShader.OMNI_SURFACE else _omni_pbr_inputs(p))
    md_out = md.ConnectableAPI().CreateOutput("out", Sdf.ValueTypeNames.Token)
    for out in (mat.CreateSurfaceOutput("mdl"), mat.CreateDisplacementOutput("mdl"), mat.CreateVolumeOutput("mdl")):
        out.ConnectToSource(md_out)

    ox = UsdShade.Shader.Define(stage, mat_path.AppendChild("OpenPBR"))
    ox.CreateIdAttr("ND_open_pbr_surface_surfaceshader")
    _set_inputs(ox, _openpbr_inputs(p))
    mat.CreateSurfaceOutput("mtlx").ConnectToSource(ox.ConnectableAPI().CreateOutput("out", Sdf.ValueTypeNames.Token))

    mat.GetPrim().SetCustomDataByKey(
        CUSTOM_KEY, {"prompt": prediction.prompt, "source": prediction.source, "params": _vt_params(p)}
    )
    return mat


def _vt_params(p: MaterialParams) -> dict[str, Any]:
    d = p.to_dict()
    d["base_color"] = Gf.Vec3d(*d["base_color"])
    return d


def material_params(material: UsdShade.Material) -> MaterialParams | None:
    """The canonical parameters stored on a Material by :func:`define_look`, if any."""
    data = material.GetPrim().GetCustomDataByKey(CUSTOM_KEY)
    if not isinstance(data, dict) or "params" not in data:
        return None
    d = dict(data["params"])
    d["base_color"] = list(d["base_color"])
    try:
        return MaterialParams.from_dict(d)
    except InputError:
        return None


@dataclass(frozen=True, slots=True)
class Binding:
    """What :func:`bind_material` did: the prim asked for, the prim that carries the binding, and why."""

    requested: str
    bound_on: str
    material: str
    purpose: str
    strength: str
    note: str = ""


def _bind_one(prim: Usd.Prim, mat: UsdShade.Material, purpose: Purpose, strength: str) -> None:
    api = UsdShade.MaterialBindingAPI.Apply(prim)
    api.Bind(mat, bindingStrength=strength, materialPurpose=purpose.token)


def bind_material(
    stage: Usd.Stage,
    prim_path: str | Sdf.Path,
    material: UsdShade.Material,
    purpose: Purpose | str = Purpose.ALL,
    strength: str | None = None,
) -> list[Binding]:
    """Bind ``material`` to the prim at ``prim_path`` (apply ``MaterialBindingAPI``, then bind).

    Rules:
        * A prim inside an instance (an instance proxy) cannot be edited: the binding goes on the enclosing
          instance root with ``strongerThanDescendants``, so every proxy below resolves to it and instancing
          is kept. The record's ``note`` says so.
        * A mesh whose faces are bound through ``materialBind`` GeomSubsets: the subsets' own bindings would
          override a mesh binding, so each of those subsets is bound too (a subset path binds just that subset).
        * Otherwise the prim is bound with the given strength (default ``weakerThanDescendants``).
    """
    purpose = Purpose(purpose)
    path = Sdf.Path(str(prim_path))
    if not path.IsAbsolutePath() or not path.IsPrimPath():
        raise InputError(f"prim path {str(prim_path)!r}: expected an absolute prim path such as /World/Chair")
    prim = stage.GetPrimAtPath(path)
    if not prim or not prim.IsValid():
        raise PrimNotFoundError(f"prim {path} is not on the stage")
    if prim.IsA(UsdShade.Material) or prim.IsA(UsdShade.Shader):
        raise InputError(f"prim {path} is a {prim.GetTypeName()}; expected a geometry prim or group to bind to")
    mat_path = str(material.GetPath())
    weak = UsdShade.Tokens.weakerThanDescendants
    strong = UsdShade.Tokens.strongerThanDescendants
    strength = strength or weak
    records: list[Binding] = []
    if prim.IsInstanceProxy():
        root = prim
        while root and not root.IsInstance():
            root = root.GetParent()
        if not root:
            raise AuthoringError(f"{path} is an instance proxy but no instance root was found above it")
        _bind_one(root, material, purpose, strong)
        note = f"{path} is inside instance {root.GetPath()}; bound the instance root (strongerThanDescendants)"
        return [Binding(str(path), str(root.GetPath()), mat_path, purpose.value, strong, note)]
    if prim.IsInstance():
        _bind_one(prim, material, purpose, strong)
        return [
            Binding(str(path), str(path), mat_path, purpose.value, strong, "instance root: strongerThanDescendants")
        ]
    _bind_one(prim, material, purpose, strength)
    records.append(Binding(str(path), str(path), mat_path, purpose.value, strength))
    if prim.IsA(UsdGeom.Imageable):
        for subset in UsdShade.MaterialBindingAPI(prim).GetMaterialBindSubsets():
            sp = subset.GetPrim()
            if sp.HasRelationship("material:binding") or any(
                r.GetName().startswith("material:binding") for r in sp.GetRelationships()
            ):
                _bind_one(sp, material, purpose, strength)
                records.append(
                    Binding(
                        str(path),
                        str(sp.GetPath()),
                        mat_path,
                        purpose.value,
                        strength,
                        "materialBind subset of the mesh",
                    )
                )
    return records
