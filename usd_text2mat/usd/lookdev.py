"""Lookdev variants (``apply --variants K``): the K best candidate looks per bound object, offered through a
variant set of our own on a switch material, so instancing and an asset's own variant sets stay as they are."""

from __future__ import annotations

from typing import Any

from pxr import Sdf, Usd, UsdGeom, UsdShade

from ..core.errors import InputError
from ..core.names import look_name, unique_name
from ..core.options import LookOptions, Purpose
from ..predictors.candidates import candidate_prompts
from ..predictors.registry import predict
from .author import AssignResult, author_looks, looks_scope, purpose_token

__all__ = ["LOOKDEV_SET", "add_lookdev_variants", "candidate_prompts"]

#: Name of the variant set ``--variants`` authors: our own, so an asset's own ``lookdev`` set is never touched.
LOOKDEV_SET = "usd_text2mat_look"


def add_lookdev_variants(
    stage: Usd.Stage, result: AssignResult, k: int, look: LookOptions, scope: Any = None
) -> dict[str, list[str]]:
    """Offer the ``k`` best candidate looks per bound prim through a variant set of our own.

    Each bound prim's binding is re-pointed at a *switch* material ``<Looks>/Lookdev/<Prim>`` that holds the
    variant set :data:`LOOKDEV_SET`; each variant internally references one candidate look, the first (the
    chosen look) is selected. The variant set lives on the switch material, not on the bound prim, so
    instance roots keep sharing their prototypes and an asset's own variant sets are never touched.
    Returns bound prim path -> variant names, in rank order.
    """
    if not 1 <= k <= 16:
        raise InputError(f"--variants {k}: expected a number of looks between 1 and 16")
    by_prompt: dict[str, list[str]] = {p: candidate_prompts(p, k, look.predictor) for p in result.predictions}
    extra = list(dict.fromkeys(c for cs in by_prompt.values() for c in cs if c not in result.predictions))
    base = Sdf.Path(str(scope)) if scope is not None else looks_scope(stage)
    if extra:
        preds = predict(extra, predictor=look.predictor)
        result.predictions.update({p.prompt: p for p in preds})
        result.materials.update(
            author_looks(stage, preds, mdl=look.mdl, mdl_module_dir=look.mdl_module_dir, scope=base)
        )
    mat_prompt = {str(m.GetPath()): p for p, m in result.materials.items()}
    switches = base.AppendChild("Lookdev")
    out: dict[str, list[str]] = {}
    for b in result.bindings:
        prompt = mat_prompt.get(b.material)
        if prompt is None or b.bound_on in out:
            continue
        parent = stage.GetPrimAtPath(switches)
        taken = {c.GetName() for c in parent.GetAllChildren()} if parent else set()
        name = unique_name(look_name(b.bound_on.rsplit("/", 1)[-1]), taken)
        if not parent:
            UsdGeom.Scope.Define(stage, switches)
        switch = UsdShade.Material.Define(stage, switches.AppendChild(name))
        vset = switch.GetPrim().GetVariantSets().AddVariantSet(LOOKDEV_SET)
        names: list[str] = []
        for cand in by_prompt[prompt]:
            mat = result.materials[cand]
            vname = unique_name(mat.GetPath().name, set(names))
            vset.AddVariant(vname)
            vset.SetVariantSelection(vname)
            with vset.GetVariantEditContext():
                switch.GetPrim().GetReferences().AddInternalReference(mat.GetPath())
            names.append(vname)
        vset.SetVariantSelection(names[0])
        purpose = Purpose(b.purpose) if b.purpose in ("full", "preview") else Purpose.ALL
        UsdShade.MaterialBindingAPI.Apply(stage.GetPrimAtPath(b.bound_on)).Bind(
            switch, bindingStrength=b.strength, materialPurpose=purpose_token(purpose)
        )
        out[b.bound_on] = names
    return out
