"""Looks on a stage: the Looks scope, one ``UsdShade.Material`` per look with its three surface terminals, and
the canonical parameters kept in its ``customData``."""

from __future__ import annotations

from typing import Any

from pxr import Gf, Sdf, Usd, UsdGeom, UsdShade

from ...core.errors import AuthoringError, InputError
from ...core.names import look_name, unique_name
from ...core.options import MdlShader
from ...core.params import PARAM_FIELDS, MaterialParams, MaterialPrediction
from .shader_inputs import omni_pbr_inputs, omni_surface_inputs, openpbr_inputs, preview_inputs, set_inputs

LOOKS = "Looks"


CUSTOM_KEY = "usd_text2mat"


def looks_scope(stage: Usd.Stage, path: str | Sdf.Path | None = None) -> Sdf.Path:
    """The scope that holds the looks, created as a Scope if missing.

    ``path`` given (``--looks``): that prim path, which must be absent or a Scope. Otherwise
    ``/<defaultPrim>/Looks`` (``/Looks`` without a default prim); when that prim exists as another type
    (an Xform, say), the first free ``Looks_2``, ``Looks_3``... is used - :func:`looks_scope_note` says so.
    """
    if path is not None:
        p = Sdf.Path(str(path))
        if not p.IsAbsolutePath() or not p.IsPrimPath():
            raise InputError(f"--looks {str(path)!r}: expected an absolute prim path such as /World/Looks")
        prim = stage.GetPrimAtPath(p)
        if prim and not _is_scope(prim):
            raise AuthoringError(f"--looks {p}: that prim is a {prim.GetTypeName()}; expected a Scope or a free path")
        if not prim:
            UsdGeom.Scope.Define(stage, p)
        return p
    root = stage.GetDefaultPrim()
    base = root.GetPath() if root and root.IsValid() else Sdf.Path.absoluteRootPath
    name = LOOKS
    taken = {
        c.GetName()
        for c in (root.GetAllChildren() if root and root.IsValid() else stage.GetPseudoRoot().GetAllChildren())
    }
    i = 2
    while name in taken and not _is_scope(stage.GetPrimAtPath(base.AppendChild(name))):
        name, i = f"{LOOKS}_{i}", i + 1
    scope = base.AppendChild(name)
    if not stage.GetPrimAtPath(scope):
        UsdGeom.Scope.Define(stage, scope)
    return scope


def looks_scope_note(scope: Sdf.Path) -> str:
    """A line for the user when :func:`looks_scope` had to pick another name than ``Looks``."""
    return (
        ""
        if scope.name == LOOKS
        else f"the looks went to {scope}: {scope.GetParentPath()}/{LOOKS} exists and is not a Scope"
    )


def _is_scope(prim: Usd.Prim) -> bool:
    return bool(prim) and (prim.IsA(UsdGeom.Scope) or prim.GetTypeName() in ("Scope", ""))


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
            Omniverse template; the caller writes that module (:func:`usd_text2mat.usd.mdl.mdl_module_text`).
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
    set_inputs(ps, preview_inputs(p))
    mat.CreateSurfaceOutput().ConnectToSource(ps.ConnectableAPI().CreateOutput("surface", Sdf.ValueTypeNames.Token))

    md = UsdShade.Shader.Define(stage, mat_path.AppendChild("MDLShader"))
    if mdl_module_dir:
        md.SetSourceAsset(Sdf.AssetPath(f"{mdl_module_dir.rstrip('/')}/{name}.mdl"), "mdl")
        md.SetSourceAssetSubIdentifier(name, "mdl")
    else:
        md.SetSourceAsset(Sdf.AssetPath(f"{mdl.value}.mdl"), "mdl")
        md.SetSourceAssetSubIdentifier(mdl.value, "mdl")
        mpu = UsdGeom.GetStageMetersPerUnit(stage)
        set_inputs(md, omni_surface_inputs(p, mpu) if mdl is MdlShader.OMNI_SURFACE else omni_pbr_inputs(p))
    md_out = md.ConnectableAPI().CreateOutput("out", Sdf.ValueTypeNames.Token)
    for out in (mat.CreateSurfaceOutput("mdl"), mat.CreateDisplacementOutput("mdl"), mat.CreateVolumeOutput("mdl")):
        out.ConnectToSource(md_out)

    ox = UsdShade.Shader.Define(stage, mat_path.AppendChild("OpenPBR"))
    ox.CreateIdAttr("ND_open_pbr_surface_surfaceshader")
    set_inputs(ox, openpbr_inputs(p, UsdGeom.GetStageMetersPerUnit(stage)))
    mat.CreateSurfaceOutput("mtlx").ConnectToSource(ox.ConnectableAPI().CreateOutput("out", Sdf.ValueTypeNames.Token))

    mat.GetPrim().SetCustomDataByKey(
        CUSTOM_KEY, {"prompt": prediction.prompt, "source": prediction.source, "params": _vt_params(p)}
    )
    return mat


def _vt_params(p: MaterialParams) -> dict[str, Any]:
    """customData form: colours as Vec3d, lobes only where they differ from their defaults (None is no VtValue)."""
    d = {k: v for k, v in p.to_dict().items() if k in PARAM_FIELDS}
    d.update(p.lobes())
    return {k: Gf.Vec3d(*v) if isinstance(v, list) else v for k, v in d.items()}


def material_params(material: UsdShade.Material) -> MaterialParams | None:
    """The canonical parameters stored on a Material by :func:`define_look`, if any."""
    data = material.GetPrim().GetCustomDataByKey(CUSTOM_KEY)
    if not isinstance(data, dict) or "params" not in data:
        return None
    d = {k: list(v) if isinstance(v, Gf.Vec3d | Gf.Vec3f) else v for k, v in dict(data["params"]).items()}
    try:
        return MaterialParams.from_dict(d)
    except InputError:
        return None
