"""Compose the stages: predictions -> looks on a stage -> bindings. Takes and returns in-memory objects."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

from pxr import Usd, UsdShade

from .author import Binding, MdlShader, Purpose, bind_material, define_look
from .errors import InputError
from .params import MaterialPrediction
from .predict import predict

__all__ = ["AssignResult", "assign", "author_looks"]


@dataclass
class AssignResult:
    predictions: dict[str, MaterialPrediction] = field(default_factory=dict)
    materials: dict[str, UsdShade.Material] = field(default_factory=dict)
    bindings: list[Binding] = field(default_factory=list)


def author_looks(
    stage: Usd.Stage,
    predictions: Sequence[MaterialPrediction],
    mdl: MdlShader | str = MdlShader.OMNI_SURFACE,
    mdl_module_dir: str | None = None,
) -> dict[str, UsdShade.Material]:
    """One Material per distinct prompt; returns prompt -> Material.

    ``mdl_module_dir`` (relative to the output layer) makes each MDL shader reference a standalone module
    there (see :func:`usd_text2mat.author.define_look`).
    """
    out: dict[str, UsdShade.Material] = {}
    for pred in predictions:
        if pred.prompt not in out:
            out[pred.prompt] = define_look(stage, pred, mdl=mdl, mdl_module_dir=mdl_module_dir)
    return out


def assign(
    stage: Usd.Stage,
    assignments: Mapping[str, str] | Sequence[tuple[str, str]],
    predictor: str | None = None,
    purpose: Purpose | str = Purpose.ALL,
    mdl: MdlShader | str = MdlShader.OMNI_SURFACE,
    mdl_module_dir: str | None = None,
) -> AssignResult:
    """Predict a look per distinct prompt, author it, and bind it to each prim path.

    Every prim path is checked before anything is authored, so a bad path leaves the stage untouched.
    """
    from .author import looks_scope
    from .errors import PrimNotFoundError

    pairs = list(assignments.items()) if isinstance(assignments, Mapping) else list(assignments)
    if not pairs:
        raise InputError("no assignments given; expected PRIM_PATH=PROMPT")
    for path, _ in pairs:
        if not str(path).startswith("/"):
            raise InputError(f"prim path {path!r}: expected an absolute path such as /World/Chair")
        if not stage.GetPrimAtPath(str(path)):
            raise PrimNotFoundError(f"prim {path} is not on the stage")
    prompts = list(dict.fromkeys(p for _, p in pairs))
    preds = predict(prompts, predictor=predictor)
    result = AssignResult(predictions={p.prompt: p for p in preds})
    looks_scope(stage)
    result.materials = author_looks(stage, preds, mdl=mdl, mdl_module_dir=mdl_module_dir)
    for path, prompt in pairs:
        mat = result.materials[" ".join(prompt.split())]
        result.bindings.extend(bind_material(stage, path, mat, purpose=purpose))
    return result
