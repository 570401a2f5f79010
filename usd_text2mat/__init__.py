"""usd_text2mat: plain-language material descriptions -> physically based UsdShade materials.

The public API, by pipeline stage (heavy modules load on first use, so ``import usd_text2mat`` is cheap)::

    # parameters
    MaterialParams, MaterialPrediction
    # text -> material
    predict(prompts, predictor=None) -> list[MaterialPrediction]
    # authoring on a Usd.Stage you own
    define_look(stage, prediction) -> UsdShade.Material
    bind_material(stage, prim_path, material) -> list[Binding]
    assign(stage, {prim_path: prompt}) -> AssignResult
    apply_text(stage, "the fridge is brushed steel ...") -> ApplyResult
    # checking
    validate_stage(stage) -> list[Finding]
    check_physics(stage) -> list[PhysicsFinding]   # physically implausible values, with ranges and sources

No submodule shares a name with an exported function, so every name stays what it is on repeated access.
    # errors
    Text2MatError (and subclasses in usd_text2mat.core.errors)
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from .core.version import __version__

__all__ = [
    "__version__",
    # parameters
    "MaterialParams",
    "MaterialPrediction",
    # text -> material
    "predict",
    # authoring
    "define_look",
    "bind_material",
    "assign",
    "author_looks",
    "apply_text",
    "Binding",
    "AssignResult",
    "ApplyResult",
    # checking
    "validate_stage",
    "Finding",
    "check_physics",
    "PhysicsFinding",
    # errors
    "Text2MatError",
]

_LAZY = {
    "MaterialParams": "core.params",
    "MaterialPrediction": "core.params",
    "predict": "predictors.registry",
    "define_look": "usd.author",
    "bind_material": "usd.author",
    "Binding": "usd.author",
    "assign": "usd.pipeline",
    "author_looks": "usd.author",
    "apply_text": "usd.pipeline",
    "AssignResult": "usd.author",
    "ApplyResult": "usd.pipeline",
    "validate_stage": "usd.validate",
    "Finding": "usd.validate",
    "check_physics": "usd.plausibility",
    "PhysicsFinding": "usd.plausibility",
    "Text2MatError": "core.errors",
}

if TYPE_CHECKING:
    from .core.errors import Text2MatError
    from .core.params import MaterialParams, MaterialPrediction
    from .predictors.registry import predict
    from .usd.author import AssignResult, author_looks, bind_material, define_look
    from .usd.pipeline import ApplyResult, apply_text, assign
    from .usd.plausibility import PhysicsFinding, check_physics
    from .usd.validate import validate_stage


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        import importlib

        value = getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
        globals()[name] = value  # later lookups find it directly
        return value
    raise AttributeError(f"module 'usd_text2mat' has no attribute {name!r}")
