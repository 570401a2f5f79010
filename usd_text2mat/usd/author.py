"""Author looks (UsdShade Materials) and bind them. Functions take a ``Usd.Stage``; only the CLI saves files.

Each look is one ``UsdShade.Material`` under ``/<defaultPrim>/Looks`` with three surface terminals:

* ``outputs:surface`` - ``UsdPreviewSurface`` (universal; Storm, usdview, every Hydra delegate);
* ``outputs:mdl:surface`` (+ ``mdl:displacement``/``mdl:volume``) - OmniSurface (default) or OmniPBR;
* ``outputs:mtlx:surface`` - MaterialX ``ND_open_pbr_surface_surfaceshader``.

The canonical parameters and prompt are kept on the Material as ``customData["usd_text2mat"]``.
``docs/parameters.md`` documents how each parameter maps to each target.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

from pxr import Gf, Sdf, Usd, UsdGeom, UsdShade

from ..core.errors import AuthoringError, InputError, PrimNotFoundError
from ..core.names import look_name, unique_name
from ..core.options import MdlShader, Override, Purpose
from ..core.params import KIND_THRESHOLD, PARAM_FIELDS, MaterialParams, MaterialPrediction
from .geometry import triangle_area, world_triangles
from .instancing import ClassRoute
from .naming import name_words
from .visibility import visible_shares

__all__ = [
    "AssignResult",
    "Binding",
    "KeptPart",
    "ObjectBinding",
    "author_looks",
    "bind_material",
    "bind_object",
    "define_look",
    "looks_scope",
    "material_params",
    "openpbr_values",
    "preview_opacity",
    "purpose_token",
]

LOOKS = "Looks"
CUSTOM_KEY = "usd_text2mat"


def purpose_token(purpose: Purpose) -> str:
    """The UsdShade token of a binding purpose."""
    return {"all": UsdShade.Tokens.allPurpose, "full": UsdShade.Tokens.full, "preview": UsdShade.Tokens.preview}[
        purpose.value
    ]


def _color(c: tuple[float, float, float]) -> Gf.Vec3f:
    return Gf.Vec3f(float(c[0]), float(c[1]), float(c[2]))


F, C3, B = Sdf.ValueTypeNames.Float, Sdf.ValueTypeNames.Color3f, Sdf.ValueTypeNames.Bool


#: UsdPreviewSurface's emissiveColor has no unit: emission_luminance / this gives it, so SDR reference white
#: (100 nits, ITU-R BT.2035) is 1.0.
PREVIEW_WHITE_NITS = 100.0


def _emitted(p: MaterialParams, per_nit: float) -> Gf.Vec3f:
    e = p.emission_luminance * per_nit
    return _color(tuple(c * e for c in p.emission_color))  # type: ignore[arg-type]


def preview_opacity(p: MaterialParams) -> float:
    """A rasteriser's opacity for a look: 1 - transmission, plus half of the light a tinted medium absorbs
    (``1 - T + T * (1 - mean(transmission_color)) / 2``; clear glass 1 - T, amber syrup about 0.25)."""
    t = p.transmission_weight
    absorbed = 1.0 - sum(p.resolved_transmission_color) / 3.0
    return 1.0 - t + t * 0.5 * absorbed


def _preview_inputs(p: MaterialParams) -> dict[str, tuple[Any, Any]]:
    """UsdPreviewSurface approximations (docs/parameters.md): a transmissive look shows its tint as diffuseColor
    and keeps as opacity half of the light its tint absorbs (a rasteriser's stand-in for absorption); emission as
    emissiveColor in SDR-white units; no subsurface, fuzz, thin film or coat colour."""
    t = p.transmission_weight
    return {
        "diffuseColor": (C3, _color(p.resolved_transmission_color if t >= KIND_THRESHOLD else p.base_color)),
        "metallic": (F, p.base_metalness),
        "roughness": (F, p.specular_roughness),
        "clearcoat": (F, p.coat_weight),
        "clearcoatRoughness": (F, p.coat_roughness),
        "ior": (F, p.specular_ior),
        "opacity": (F, preview_opacity(p)),
        "emissiveColor": (C3, _emitted(p, 1.0 / PREVIEW_WHITE_NITS)),
    }


def _omni_surface_inputs(p: MaterialParams, meters_per_unit: float = 1.0) -> dict[str, tuple[Any, Any]]:
    """OmniSurface (Autodesk Standard Surface names): subsurface colour as its transmission colour, the radius
    scale as its scattering colour, the radius as its scale; fuzz as retro-reflection (OmniSurface has no sheen);
    emission in its default lux mode (a Lambertian emitter of luminance L has exitance pi L)."""
    d: dict[str, tuple[Any, Any]] = {
        "diffuse_reflection_weight": (F, 1.0),
        "diffuse_reflection_color": (C3, _color(p.base_color)),
        "metalness": (F, p.base_metalness),
        "specular_reflection_weight": (F, p.specular_weight),
        "specular_reflection_roughness": (F, p.specular_roughness),
        "specular_reflection_ior": (F, p.specular_ior),
        "specular_reflection_anisotropy": (F, p.specular_roughness_anisotropy),
        "coat_weight": (F, p.coat_weight),
        "coat_roughness": (F, p.coat_roughness),
        "coat_color": (C3, _color(p.coat_color)),
        "coat_ior": (F, p.coat_ior),
        "specular_retro_reflection_weight": (F, p.fuzz_weight),
        "specular_retro_reflection_color": (C3, _color(p.resolved_fuzz_color)),
        "specular_retro_reflection_roughness": (F, p.fuzz_roughness),
        "enable_diffuse_transmission": (B, p.subsurface_weight > 0.0),
        "subsurface_weight": (F, p.subsurface_weight),
        "subsurface_transmission_color": (C3, _color(p.resolved_subsurface_color)),
        "subsurface_scattering_color": (C3, _color(p.subsurface_radius_scale)),
        "subsurface_scale": (F, p.subsurface_radius / meters_per_unit),
        "enable_specular_transmission": (B, p.transmission_weight > 0.0),
        "specular_transmission_weight": (F, p.transmission_weight),
        "specular_transmission_color": (C3, _color(p.resolved_transmission_color)),
        "specular_transmission_scattering_depth": (F, p.transmission_depth / meters_per_unit),
        "enable_thin_film": (B, p.thin_film_weight > 0.0),
        "thin_film_thickness": (F, p.thin_film_thickness * 1000.0),  # nanometres
        "thin_film_ior": (F, p.thin_film_ior),
        "emission_weight": (F, 1.0 if p.emission_luminance > 0 else 0.0),
        "emission_color": (C3, _color(p.emission_color)),
        "emission_intensity": (F, math.pi * p.emission_luminance),
        "thin_walled": (B, p.geometry_thin_walled),
    }
    return d


def _omni_pbr_inputs(p: MaterialParams) -> dict[str, tuple[Any, Any]]:
    """OmniPBR has no IOR, coat, transmission, subsurface or thin film: base, roughness, opacity, emission."""
    d: dict[str, tuple[Any, Any]] = {
        "diffuse_color_constant": (C3, _color(p.base_color)),
        "metallic_constant": (F, p.base_metalness),
        "reflection_roughness_constant": (F, p.specular_roughness),
        "specular_level": (F, 0.5 * p.specular_weight),
    }
    if p.transmission_weight > 0.0:
        d["enable_opacity"] = (B, True)
        d["opacity_constant"] = (F, 1.0 - p.transmission_weight)
    if p.emission_luminance > 0.0:
        d["enable_emission"] = (B, True)
        d["emissive_color"] = (C3, _color(p.emission_color))
        d["emissive_intensity"] = (F, p.emission_luminance)
    return d


def openpbr_values(p: MaterialParams, meters_per_unit: float = 1.0) -> dict[str, Any]:
    """The OpenPBR inputs a look gets (input name -> value; lengths in scene units)."""
    return {
        "base_color": p.base_color,
        "base_metalness": p.base_metalness,
        "specular_weight": p.specular_weight,
        "specular_roughness": p.specular_roughness,
        "specular_roughness_anisotropy": p.specular_roughness_anisotropy,
        "specular_ior": p.specular_ior,
        "coat_weight": p.coat_weight,
        "coat_roughness": p.coat_roughness,
        "coat_color": p.coat_color,
        "coat_ior": p.coat_ior,
        "fuzz_weight": p.fuzz_weight,
        "fuzz_color": p.resolved_fuzz_color,
        "fuzz_roughness": p.fuzz_roughness,
        "subsurface_weight": p.subsurface_weight,
        "subsurface_color": p.resolved_subsurface_color,
        "subsurface_radius": p.subsurface_radius / meters_per_unit,
        "subsurface_radius_scale": p.subsurface_radius_scale,
        "transmission_weight": p.transmission_weight,
        "transmission_color": p.resolved_transmission_color,
        "transmission_depth": p.transmission_depth / meters_per_unit,
        "thin_film_weight": p.thin_film_weight,
        "thin_film_thickness": p.thin_film_thickness,
        "thin_film_ior": p.thin_film_ior,
        "emission_luminance": p.emission_luminance,
        "emission_color": p.emission_color,
        "geometry_thin_walled": p.geometry_thin_walled,
    }


def _openpbr_inputs(p: MaterialParams, meters_per_unit: float = 1.0) -> dict[str, tuple[Any, Any]]:
    out: dict[str, tuple[Any, Any]] = {}
    for name, v in openpbr_values(p, meters_per_unit).items():
        if isinstance(v, bool):
            out[name] = (B, v)
        elif isinstance(v, tuple):
            out[name] = (C3, _color(v))
        else:
            out[name] = (F, v)
    return out


def _set_inputs(shader: UsdShade.Shader, inputs: dict[str, tuple[Any, Any]]) -> None:
    for name, (typ, value) in inputs.items():
        shader.CreateInput(name, typ).Set(float(value) if typ == F else value)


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
    _set_inputs(ps, _preview_inputs(p))
    mat.CreateSurfaceOutput().ConnectToSource(ps.ConnectableAPI().CreateOutput("surface", Sdf.ValueTypeNames.Token))

    md = UsdShade.Shader.Define(stage, mat_path.AppendChild("MDLShader"))
    if mdl_module_dir:
        md.SetSourceAsset(Sdf.AssetPath(f"{mdl_module_dir.rstrip('/')}/{name}.mdl"), "mdl")
        md.SetSourceAssetSubIdentifier(name, "mdl")
    else:
        md.SetSourceAsset(Sdf.AssetPath(f"{mdl.value}.mdl"), "mdl")
        md.SetSourceAssetSubIdentifier(mdl.value, "mdl")
        mpu = UsdGeom.GetStageMetersPerUnit(stage)
        _set_inputs(md, _omni_surface_inputs(p, mpu) if mdl is MdlShader.OMNI_SURFACE else _omni_pbr_inputs(p))
    md_out = md.ConnectableAPI().CreateOutput("out", Sdf.ValueTypeNames.Token)
    for out in (mat.CreateSurfaceOutput("mdl"), mat.CreateDisplacementOutput("mdl"), mat.CreateVolumeOutput("mdl")):
        out.ConnectToSource(md_out)

    ox = UsdShade.Shader.Define(stage, mat_path.AppendChild("OpenPBR"))
    ox.CreateIdAttr("ND_open_pbr_surface_surfaceshader")
    _set_inputs(ox, _openpbr_inputs(p, UsdGeom.GetStageMetersPerUnit(stage)))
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


@dataclass(frozen=True, slots=True)
class Binding:
    """What :func:`bind_material` did: the prim asked for, the prim that carries the binding, and why."""

    requested: str
    bound_on: str
    material: str
    purpose: str
    strength: str
    note: str = ""


def _family_type(gprim: Usd.Prim, on: Usd.Prim) -> None:
    """Declare the materialBind family ``nonOverlapping`` (on ``on``: the gprim or its class path) when it is unset
    and its subsets really do not overlap (UsdShade requires nonOverlapping or partition for that family)."""
    api = UsdShade.MaterialBindingAPI(on)
    imageable = UsdGeom.Imageable(gprim)
    attr = gprim.GetAttribute(f"subsetFamily:{UsdShade.Tokens.materialBind}:familyType")
    if attr and attr.HasAuthoredValue() and attr.Get() != UsdGeom.Tokens.unrestricted:
        return
    subsets = UsdGeom.Subset.GetGeomSubsets(imageable, UsdGeom.Tokens.face, UsdShade.Tokens.materialBind)
    counts = UsdGeom.Mesh(gprim).GetFaceVertexCountsAttr().Get() if gprim.IsA(UsdGeom.Mesh) else None
    if counts is None:
        return
    ok, _ = UsdGeom.Subset.ValidateSubsets(subsets, len(counts), UsdGeom.Tokens.nonOverlapping)
    if ok:
        api.SetMaterialBindSubsetsFamilyType(UsdGeom.Tokens.nonOverlapping)


def _edit_prim(prim: Usd.Prim, route: ClassRoute | None) -> Usd.Prim:
    """The prim an edit for ``prim`` is authored on: itself, or its path under the route's class."""
    return prim if route is None else prim.GetStage().OverridePrim(route.target(str(prim.GetPath())))


def _bind_one(
    prim: Usd.Prim, mat: UsdShade.Material, purpose: Purpose, strength: str, route: ClassRoute | None = None
) -> Usd.Prim:
    """Bind ``prim`` (read composed; written on it or, with ``route``, on its class path); returns the bound prim."""
    on = _edit_prim(prim, route)
    if prim.IsA(UsdGeom.Subset):
        family = UsdGeom.Subset(prim).GetFamilyNameAttr()
        if not family.HasAuthoredValue():  # a bound subset must be in the materialBind family (UsdShade rule)
            UsdGeom.Subset(on).CreateFamilyNameAttr(UsdShade.Tokens.materialBind)
            _family_type(prim.GetParent(), _edit_prim(prim.GetParent(), route))
    api = UsdShade.MaterialBindingAPI.Apply(on)
    api.Bind(mat, bindingStrength=strength, materialPurpose=purpose_token(purpose))
    return on


def bind_material(
    stage: Usd.Stage,
    prim_path: str | Sdf.Path,
    material: UsdShade.Material,
    purpose: Purpose | str = Purpose.ALL,
    strength: str | None = None,
    route: ClassRoute | None = None,
) -> list[Binding]:
    """Bind ``material`` to the prim at ``prim_path`` (apply ``MaterialBindingAPI``, then bind).

    Rules:
        * With ``route`` (a prim at or inside instances, see :mod:`usd_text2mat.usd.instancing`) the binding is
          authored on the prim's path under the route's class, so every instance inheriting it takes the look
          and instancing is kept.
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
    if route is not None:
        on = _bind_one(prim, material, purpose, strength, route)
        records.append(Binding(str(path), str(on.GetPath()), mat_path, purpose.value, strength, route.note))
        if prim.IsA(UsdGeom.Imageable):
            for subset in UsdShade.MaterialBindingAPI(prim).GetMaterialBindSubsets():
                if any(r.GetName().startswith("material:binding") for r in subset.GetPrim().GetRelationships()):
                    on = _bind_one(subset.GetPrim(), material, purpose, strength, route)
                    records.append(Binding(str(path), str(on.GetPath()), mat_path, purpose.value, strength, route.note))
        return records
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


@dataclass(frozen=True, slots=True)
class KeptPart:
    """A part of a restyled object that keeps its own look (``override=main``)."""

    object: str
    part: str
    material: str
    area: float


@dataclass(frozen=True, slots=True)
class MainSurface:
    """Which look of a restyled object's parts was taken for its main surface, and the runner-up: shares of the
    object's visible surface (:func:`usd_text2mat.usd.visibility.visible_shares`)."""

    object: str
    look: str
    share: float
    runner_up: str
    runner_up_share: float


@dataclass
class ObjectBinding:
    bindings: list[Binding]
    kept: list[KeptPart]
    main: MainSurface | None = None


#: Words of a child's name that make it the object's own body rather than a sub-part ("geo", "body", "shell").
BODY_WORDS = frozenset({"body", "shell", "hull", "chassis", "main"})


def _body_parts(root: Usd.Prim, parts: Sequence[Usd.Prim]) -> list[Usd.Prim]:
    """The parts of ``root``'s own body: those under children named like the object itself or only by tags
    (``/tractor/tractor``, ``/sedanAsset/Sedan``, ``geo``), not under sub-assets with names of their own
    (``wheel1``). All parts when no child is such a body, or when the object is one gprim."""
    own = set(name_words(root.GetName()))
    bodies = []
    for child in root.GetChildren():
        words = set(name_words(child.GetName()))
        if not words or words & own or words & BODY_WORDS:
            bodies.append(str(child.GetPath()) + "/")
    inside = [p for p in parts if any(str(p.GetPath()).startswith(b) for b in bodies)]
    return inside or list(parts)


def _area(prim: Usd.Prim, cache: UsdGeom.XformCache) -> float:
    """World-space surface area of a gprim or GeomSubset: meshes exactly (their world triangles), other gprims
    by their extent box scaled along the axes (the rotation is not applied: the figure kept parts report)."""
    import numpy as np

    gprim = prim.GetParent() if prim.IsA(UsdGeom.Subset) else prim
    if gprim.IsA(UsdGeom.Mesh) or not gprim.IsA(UsdGeom.Boundable):
        return triangle_area(world_triangles(prim, cache))
    ext = UsdGeom.Boundable(gprim).ComputeExtent(Usd.TimeCode.Default())
    if not ext or len(ext) != 2:
        return 0.0
    xf = np.array(cache.GetLocalToWorldTransform(gprim), dtype=np.float64)
    d = np.abs(np.array(ext[1]) - np.array(ext[0])) * np.abs(np.diag(xf)[:3])
    return float(2 * (d[0] * d[1] + d[1] * d[2] + d[0] * d[2]))


def _parts(root: Usd.Prim) -> list[Usd.Prim]:
    """Renderable leaves under ``root``: gprims (not guide/proxy), or their bound GeomSubsets."""
    out = []
    for prim in Usd.PrimRange(root, Usd.TraverseInstanceProxies(Usd.PrimDefaultPredicate)):
        if prim.IsA(UsdGeom.Imageable) and UsdGeom.Imageable(prim).GetPurposeAttr().Get() in (
            UsdGeom.Tokens.guide,
            UsdGeom.Tokens.proxy,
        ):
            continue
        if not prim.IsA(UsdGeom.Gprim):
            continue
        subsets = [
            s.GetPrim()
            for s in UsdShade.MaterialBindingAPI(prim).GetMaterialBindSubsets()
            if any(r.GetName().startswith("material:binding") for r in s.GetPrim().GetRelationships())
        ]
        out.extend(subsets or [prim])
    return out


def _below(path: str, targets: frozenset[str] | Sequence[str]) -> list[str]:
    """The paths of ``targets`` strictly below ``path`` (``targets`` sorted: binary search)."""
    import bisect

    ordered = targets if isinstance(targets, list) else sorted(targets)
    prefix = path + "/"
    i = bisect.bisect_left(ordered, prefix)
    out = []
    while i < len(ordered) and ordered[i].startswith(prefix):
        out.append(ordered[i])
        i += 1
    return out


def bind_object(
    stage: Usd.Stage,
    prim_path: str,
    material: UsdShade.Material,
    purpose: Purpose | str = Purpose.ALL,
    override: Override | str = Override.MAIN,
    keep_below: frozenset[str] | Sequence[str] = frozenset(),
    route: ClassRoute | None = None,
) -> ObjectBinding:
    """Give a whole object (a group or model) or a part (a gprim or subset) a look.

    A part is bound directly. For a whole object with ``override=main``, its renderable parts are grouped by
    the look they resolve to now: when they share one look (or none), the object is bound
    ``strongerThanDescendants`` and every part takes the new look; otherwise the object is bound
    ``weakerThanDescendants`` (parts without a look take it), the parts of the look covering the most surface
    area are bound directly, and the other parts keep their looks (returned in ``kept``). ``override=all``
    binds the object ``strongerThanDescendants``. Paths in ``keep_below`` (other targets of the same run) are
    never overridden. Instances cannot be split: without ``route`` a prim in or at an instance binds the
    instance root; with one, every edit goes on the prim's path under the route's class (same rules inside).
    """
    override = Override(override)
    purpose = Purpose(purpose)
    prim = stage.GetPrimAtPath(prim_path)
    if not prim:
        raise PrimNotFoundError(f"prim {prim_path} is not on the stage")
    below = _below(prim_path, keep_below)
    leaf = prim.IsA(UsdGeom.Subset) or (prim.IsA(UsdGeom.Gprim) and _parts(prim) == [prim])
    if leaf or (route is None and (prim.IsInstanceProxy() or prim.IsInstance())):
        strength = None if below or prim.IsA(UsdGeom.Subset) else UsdShade.Tokens.strongerThanDescendants
        return ObjectBinding(bind_material(stage, prim_path, material, purpose, strength, route), [])
    strong, weak = UsdShade.Tokens.strongerThanDescendants, UsdShade.Tokens.weakerThanDescendants
    if override is Override.ALL and not below:
        return ObjectBinding(bind_material(stage, prim_path, material, purpose, strong, route), [])
    by_look: dict[str, list[Usd.Prim]] = {}
    for part in _parts(prim):
        path = str(part.GetPath())
        if any(path == b or path.startswith(b + "/") for b in below):
            continue
        bound, _ = UsdShade.MaterialBindingAPI(part).ComputeBoundMaterial(purpose_token(purpose))
        by_look.setdefault(str(bound.GetPath()) if bound else "", []).append(part)
    if len(by_look) <= 1 and not below:
        return ObjectBinding(bind_material(stage, prim_path, material, purpose, strong, route), [])
    cache = UsdGeom.XformCache()  # areas only when the parts differ
    looks = {k: [(p, _area(p, cache)) for p in parts] for k, parts in by_look.items()}
    on = _bind_one(prim, material, purpose, weak, route)  # the object itself, without bind_material's subset rule
    note = "object: main surface" + (f"; {route.note}" if route else "")
    records = [Binding(prim_path, str(on.GetPath()), str(material.GetPath()), purpose.value, weak, note)]
    main, chosen = _main_look(prim, by_look) if len(by_look) > 1 else (next(iter(by_look), ""), None)
    kept: list[KeptPart] = []
    for look, parts in sorted(looks.items()):
        for part, area in parts:
            if look and (look == main or override is Override.ALL):
                if part.IsInstanceProxy() and route is None:
                    continue  # cannot be edited; the object binding above reaches it only if it has no look
                records += bind_material(stage, part.GetPath(), material, purpose, weak, route)
            elif look:
                kept.append(KeptPart(prim_path, str(part.GetPath()), look, round(area, 6)))
    return ObjectBinding(records, kept, chosen)


def _main_look(prim: Usd.Prim, by_look: dict[str, list[Usd.Prim]]) -> tuple[str, MainSurface]:
    """The look covering most of the object's visible surface, among the looks of its own body's parts."""
    shares = visible_shares(prim.GetStage(), by_look)
    body = {p.GetPath() for p in _body_parts(prim, [p for ps in by_look.values() for p in ps])}
    allowed = [k for k, ps in by_look.items() if any(p.GetPath() in body for p in ps)]
    ranked = sorted(allowed, key=lambda k: (-shares[k], k != "", k))
    main = ranked[0]
    runner = ranked[1] if len(ranked) > 1 else ""
    return main, MainSurface(
        str(prim.GetPath()), main, round(shares[main], 4), runner, round(shares.get(runner, 0.0), 4) if runner else 0.0
    )


@dataclass
class AssignResult:
    """Looks authored (prompt -> prediction, prompt -> Material), bindings made, and parts that kept theirs."""

    predictions: dict[str, MaterialPrediction] = field(default_factory=dict)
    materials: dict[str, UsdShade.Material] = field(default_factory=dict)
    bindings: list[Binding] = field(default_factory=list)
    kept: list[KeptPart] = field(default_factory=list)
    main_surfaces: list[MainSurface] = field(default_factory=list)


def author_looks(
    stage: Usd.Stage,
    predictions: Sequence[MaterialPrediction],
    mdl: MdlShader | str = MdlShader.OMNI_SURFACE,
    mdl_module_dir: str | None = None,
    scope: Any = None,
) -> dict[str, UsdShade.Material]:
    """One Material per distinct prompt; returns prompt -> Material.

    ``mdl_module_dir`` (relative to the output layer) makes each MDL shader reference a standalone module
    there (see :func:`usd_text2mat.usd.author.define_look`).
    """
    out: dict[str, UsdShade.Material] = {}
    for pred in predictions:
        if pred.prompt not in out:
            out[pred.prompt] = define_look(stage, pred, mdl=mdl, mdl_module_dir=mdl_module_dir, scope=scope)
    return out
