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
    Text2MatError (and subclasses in usd_text2mat.errors)
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

__version__ = "0.1.0"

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
    "MaterialParams": "params",
    "MaterialPrediction": "params",
    "predict": "registry",
    "define_look": "author",
    "bind_material": "author",
    "Binding": "author",
    "assign": "pipeline",
    "author_looks": "pipeline",
    "apply_text": "pipeline",
    "AssignResult": "pipeline",
    "ApplyResult": "pipeline",
    "validate_stage": "validate",
    "Finding": "validate",
    "check_physics": "physics",
    "PhysicsFinding": "physics",
    "Text2MatError": "errors",
}

if TYPE_CHECKING:
    from .author import bind_material, define_look
    from .errors import Text2MatError
    from .params import MaterialParams, MaterialPrediction
    from .physics import PhysicsFinding, check_physics
    from .pipeline import assign, author_looks
    from .registry import predict
    from .validate import validate_stage


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        import importlib

        value = getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
        globals()[name] = value  # later lookups find it directly
        return value
    raise AttributeError(f"module 'usd_text2mat' has no attribute {name!r}")
