"""Binding a look to a prim with ``MaterialBindingAPI``: the purpose, the edit target inside instances, and
the family type of GeomSubsets."""

from __future__ import annotations

from dataclasses import dataclass

from pxr import Sdf, Usd, UsdGeom, UsdShade

from ...core.errors import AuthoringError, InputError, PrimNotFoundError
from ...core.options import Purpose
from ..instancing import ClassRoute


def purpose_token(purpose: Purpose) -> str:
    """The UsdShade token of a binding purpose."""
    return {"all": UsdShade.Tokens.allPurpose, "full": UsdShade.Tokens.full, "preview": UsdShade.Tokens.preview}[
        purpose.value
    ]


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


def bind_one(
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
        on = bind_one(prim, material, purpose, strength, route)
        records.append(Binding(str(path), str(on.GetPath()), mat_path, purpose.value, strength, route.note))
        if prim.IsA(UsdGeom.Imageable):
            for subset in UsdShade.MaterialBindingAPI(prim).GetMaterialBindSubsets():
                if any(r.GetName().startswith("material:binding") for r in subset.GetPrim().GetRelationships()):
                    on = bind_one(subset.GetPrim(), material, purpose, strength, route)
                    records.append(Binding(str(path), str(on.GetPath()), mat_path, purpose.value, strength, route.note))
        return records
    if prim.IsInstanceProxy():
        root = prim
        while root and not root.IsInstance():
            root = root.GetParent()
        if not root:
            raise AuthoringError(f"{path} is an instance proxy but no instance root was found above it")
        bind_one(root, material, purpose, strong)
        note = f"{path} is inside instance {root.GetPath()}; bound the instance root (strongerThanDescendants)"
        return [Binding(str(path), str(root.GetPath()), mat_path, purpose.value, strong, note)]
    if prim.IsInstance():
        bind_one(prim, material, purpose, strong)
        return [
            Binding(str(path), str(path), mat_path, purpose.value, strong, "instance root: strongerThanDescendants")
        ]
    bind_one(prim, material, purpose, strength)
    records.append(Binding(str(path), str(path), mat_path, purpose.value, strength))
    if prim.IsA(UsdGeom.Imageable):
        for subset in UsdShade.MaterialBindingAPI(prim).GetMaterialBindSubsets():
            sp = subset.GetPrim()
            if sp.HasRelationship("material:binding") or any(
                r.GetName().startswith("material:binding") for r in sp.GetRelationships()
            ):
                bind_one(sp, material, purpose, strength)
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
