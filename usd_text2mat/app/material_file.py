"""``material`` on files: one look per prompt in a new layer - what ``usd-text2mat material`` and ``/v1/looks``
both call. The layer is written (``output``) or only returned as text, with MDL modules and MaterialX documents
written beside it or (``mtlx_inline``) returned; every output path is checked before any work."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from ..core.files import check_output_dir
from ..core.options import MdlShader
from ..predictors.registry import DEFAULT_PREDICTOR, predict
from ..usd.apply_report import LookRow
from ..usd.author import author_looks
from ..usd.layers import check_output_path, layer_text, new_stage, open_stage, save_layer
from ..usd.mtlx import available, validated_documents, write_mtlx
from .apply_file import mdl_dir_arg, new_errors, provenance, write_mdl_modules

__all__ = ["MaterialFileResult", "MaterialOptions", "material_file"]


@dataclass(frozen=True)
class MaterialOptions:
    prompts: tuple[str, ...]
    output: str | None  # None: the layer is only returned (as if written as looks.usda)
    predictor: str | None = None
    chroma_url: str | None = None
    mdl: str = MdlShader.OMNI_SURFACE.value
    mdl_dir: str | None = None  # also write one .mdl module per look here
    mtlx_dir: str | None = None  # also write each look's OpenPBR shader as <Look>.mtlx here
    mtlx_inline: bool = False  # return each look's MaterialX document
    overwrite: bool = False


@dataclass
class MaterialFileResult:
    looks: list[LookRow]
    layer_text: str | None  # None when the layer was written (binary or text) to ``output``
    output: Path | None
    mdl_dir: Path | None = None  # as checked (absolute)
    mtlx_dir: Path | None = None
    mdl_modules: list[str] = field(default_factory=list)
    mtlx_documents: list[str] = field(default_factory=list)  # files written
    mtlx: dict[str, str] | None = None  # look name -> MaterialX XML, with mtlx_inline
    validation_errors: list[str] = field(default_factory=list)  # of the written layer


def material_file(opts: MaterialOptions) -> MaterialFileResult:
    """Predict, author and write (or return) the looks layer. Raises ``Text2MatError`` subclasses on bad input."""

    out = check_output_path(opts.output) if opts.output is not None else None
    mdl_dir, mdl_rel = mdl_dir_arg(opts.mdl_dir, out) if out is not None else (None, None)
    mtlx_dir = check_output_dir(opts.mtlx_dir) if opts.mtlx_dir else None
    if mtlx_dir is not None or opts.mtlx_inline:
        available()
    preds = predict(list(opts.prompts), predictor=opts.predictor, chroma_url=opts.chroma_url)
    stage, layer = new_stage()
    materials = author_looks(stage, preds, mdl=opts.mdl, mdl_module_dir=mdl_rel)
    looks = [LookRow(str(materials[p.prompt].GetPath()), p) for p in preds]
    prov = provenance(opts.predictor or DEFAULT_PREDICTOR, [p.prompt for p in preds])
    res = MaterialFileResult(looks, None, out, mdl_dir, mtlx_dir)
    if mtlx_dir is not None:
        res.mtlx_documents = [str(p) for p in write_mtlx(materials, mtlx_dir, opts.overwrite)]
    if opts.mtlx_inline:
        res.mtlx = validated_documents(materials)
    if mdl_dir is not None:
        res.mdl_modules = write_mdl_modules(mdl_dir, {p.prompt: p for p in preds}, materials, opts.overwrite)
    if out is None:
        res.layer_text = layer_text(layer, Path("looks.usda"), prov)
        return res
    save_layer(layer, out, prov)
    res.validation_errors = new_errors(open_stage(out).stage, None)
    return res
