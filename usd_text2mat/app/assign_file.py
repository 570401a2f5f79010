"""``assign`` on files: bind a look per prompt to named prims of a stage, in a new layer that sublayers it (what
``usd-text2mat assign`` calls). The input is composed once, the output path checked against every layer it
composes before any work, and the written layer validated against the input."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from ..core.options import LookOptions, MdlShader, Override, Purpose
from ..predictors.registry import DEFAULT_PREDICTOR
from ..usd.author import AssignResult
from ..usd.layers import check_output_path, composed_inputs, open_override_stage, save_layer
from ..usd.pipeline import assign_looks
from .apply_file import mdl_dir_arg, new_errors, provenance, write_mdl_modules

__all__ = ["AssignFileResult", "AssignOptions", "assign_file"]


@dataclass(frozen=True)
class AssignOptions:
    stage: str
    output: str
    pairs: tuple[tuple[str, str], ...]  # (prim path, prompt)
    predictor: str | None = None
    purpose: str = Purpose.ALL.value
    mdl: str = MdlShader.OMNI_SURFACE.value
    mdl_dir: str | None = None
    overwrite: bool = False
    override: str = Override.MAIN.value
    looks: str | None = None
    #: the folders the layer must land in, checked on the folder as opened (the service's roots)
    output_within: tuple[str, ...] = ()


@dataclass
class AssignFileResult:
    assigned: AssignResult
    output: Path
    mdl_modules: list[str] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)  # composing the input
    validation_errors: list[str] = field(default_factory=list)  # the written layer's, beyond the input's


def assign_file(opts: AssignOptions) -> AssignFileResult:
    """Raises ``Text2MatError`` subclasses on bad input; writes nothing then."""

    opened = open_override_stage(opts.stage)  # the input composed once, as in apply
    inputs = [opened.source_path, *composed_inputs(opened.source_path)]
    out = check_output_path(opts.output, inputs, stage=opened.source_path, overwrite=opts.overwrite)
    mdl_dir, mdl_rel = mdl_dir_arg(opts.mdl_dir, out)
    look = LookOptions.of(opts.predictor, opts.purpose, opts.mdl, mdl_rel, opts.override, opts.looks)
    res = assign_looks(opened.stage, list(opts.pairs), look)
    modules = write_mdl_modules(mdl_dir, res.predictions, res.materials, opts.overwrite) if mdl_dir else []
    prov = provenance(opts.predictor or DEFAULT_PREDICTOR, list(res.predictions))
    save_layer(opened.layer, out, prov, tuple(Path(r) for r in opts.output_within))
    problems = new_errors(opened.stage, opened.validate_input)
    return AssignFileResult(res, out, modules, list(opened.warnings), problems)
