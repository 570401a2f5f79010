"""``apply`` on files: open a stage, apply a paragraph, validate, write the layer, report, preview.

:func:`apply_file` is what ``usd-text2mat apply`` and every ``batch`` worker call; it returns an
:class:`ApplyFileResult` (the typed report and the warnings) and prints nothing. Every output path is
checked before any work, the stage is composed once, outputs are written atomically, inputs never change.

The CLI imports this module when it starts, so the USD side (pxr, the parser, the matcher, the predictors) is
imported inside the functions that run it: ``--help`` stays free of them.
"""

from __future__ import annotations

import json
import os
import stat
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..core.errors import InputError, NoMaterialPhraseError, OutputError, Text2MatError
from ..core.files import atomic_write_bytes, check_input_file
from ..core.options import Load, LookOptions

if TYPE_CHECKING:  # the USD side loads on first apply, not when the CLI starts (pxr, the matcher: ~0.5 s)
    from ..usd.apply_report import ApplyFileReport
    from ..usd.layers import OverrideStage
    from ..usd.pipeline import ApplyResult

__all__ = ["ApplyFileResult", "ApplyOptions", "apply_file", "mdl_dir_arg", "parse_assign_items", "read_text_file"]

MAX_TEXT_BYTES = 2 * 1024 * 1024


@dataclass(frozen=True)
class ApplyOptions:
    """One ``apply`` run. Paths as the user gave them; ``text`` already read (see :func:`read_text_file`).

    ``output=None`` writes no layer: the result carries its text (``layer_text``), as if written beside the
    stage as ``<stage>.looks.usda`` (the service's apply without an output)."""

    stage: str
    output: str | None
    text: str
    extra: tuple[tuple[str, str], ...] = ()
    report: str | None = None
    preview: str | None = None
    before_after: bool = False
    size: tuple[int, int] = (1024, 768)
    predictor: str | None = None
    purpose: str = "all"
    mdl: str = "OmniSurface"
    mdl_dir: str | None = None
    overwrite: bool = False
    dry_run: bool = False
    variants: int = 0
    override: str = "main"
    looks: str | None = None
    load: str = "all"
    #: write the HTML review report here (:mod:`usd_text2mat.render.report`); ``html_inline``: return its text too
    html: str | None = None
    html_inline: bool = False
    #: the folders the layer must land in, checked on the folder as opened (the service's roots: a folder swapped
    #: for a symlink between its check and the write is refused)
    output_within: tuple[str, ...] = ()
    #: ``--root``: every file the stage composes, and every output, must lie inside these folders
    roots: tuple[str, ...] = ()

    def look(self, mdl_module_dir: str | None) -> LookOptions:
        """The options that make and bind the looks (``mdl_module_dir``: ``mdl_dir`` relative to the layer)."""
        return LookOptions.of(self.predictor, self.purpose, self.mdl, mdl_module_dir, self.override, self.looks)


@dataclass
class ApplyFileResult:
    report: ApplyFileReport
    warnings: list[str] = field(default_factory=list)
    #: the looks layer as ``.usda`` text (``None`` for a dry run or a binary output)
    layer_text: str | None = None
    #: the HTML report's text when ``html_inline`` was asked
    html: str | None = None


def parse_assign_items(items: Sequence[str]) -> list[tuple[str, str]]:
    """``PRIM_PATH=PROMPT`` strings -> pairs."""
    pairs = []
    for item in items:
        path, sep, prompt = item.partition("=")
        if not sep or not path.strip() or not prompt.strip():
            raise InputError(f"--assign {item!r}: expected PRIM_PATH=PROMPT, e.g. /World/Chair='worn oak'")
        pairs.append((path.strip(), prompt.strip()))
    return pairs


def read_text_file(path: str) -> str:

    p = check_input_file(path, "text file")
    if not stat.S_ISREG(p.stat().st_mode):  # a device or FIFO reports size 0 and never ends (/dev/zero)
        raise InputError(f"text file {path!r} is not a regular file; expected a UTF-8 text file")
    limit = MAX_TEXT_BYTES + 1024
    with p.open("rb") as fh:
        data = fh.read(limit + 1)  # never more than the limit, whatever the file claims
    if len(data) > limit:
        raise InputError(f"text file {path!r} is over {limit:,} bytes; expected at most 2 MiB")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise InputError(f"text file {path!r} is not UTF-8 (byte {e.start}: {e.reason})") from e


def mdl_dir_arg(mdl_dir: str | None, out: Path) -> tuple[Path | None, str | None]:
    """The absolute ``--mdl-dir`` and its path relative to the output layer (it must be inside its folder)."""
    if not mdl_dir:
        return None, None
    d = Path(mdl_dir)
    if d.exists() and not d.is_dir():
        raise OutputError(f"--mdl-dir {str(d)!r} is a file; expected a folder")
    rel = os.path.relpath(d.resolve(), out.parent)
    if rel == ".." or rel.startswith(".." + os.sep) or os.path.isabs(rel):
        raise OutputError(
            f"--mdl-dir {str(d)!r} is outside the output layer's folder {str(out.parent)!r}; asset paths written "
            + "into the layer stay relative and inside it"
        )
    return d.resolve(), f"./{rel}"


def write_mdl_modules(
    mdl_dir: Path, preds: dict[str, Any], materials: dict[str, Any], overwrite: bool = False
) -> list[str]:
    """One ``<Look>.mdl`` per look. Existing modules are never replaced unless ``overwrite``: checked for all
    modules before any is written."""
    from ..usd.mdl import mdl_module_text

    paths = {prompt: mdl_dir / f"{mat.GetPath().name}.mdl" for prompt, mat in materials.items()}
    clash = sorted(p.name for p in paths.values() if p.exists())
    if clash and not overwrite:
        more = f" and {len(clash) - 3} more" if len(clash) > 3 else ""
        raise OutputError(
            f"--mdl-dir {str(mdl_dir)!r} already holds {', '.join(clash[:3])}{more} (an earlier run?); "
            + "pass --overwrite to replace them, or choose another folder"
        )
    mdl_dir.mkdir(parents=True, exist_ok=True)
    for prompt, path in paths.items():
        atomic_write_bytes(path, mdl_module_text(preds[prompt], materials[prompt].GetPath().name).encode("utf-8"))
    return [str(p) for p in paths.values()]


def provenance(predictor: str, prompts: Sequence[str]) -> dict[str, Any]:
    from ..core.version import __version__
    from ..text.encode import default_encoder

    return {
        "tool": f"usd_text2mat {__version__}",
        "predictor": predictor,
        "text_encoder": default_encoder().name,
        "prompts": list(prompts),
    }


def new_errors(stage: Any, baseline: Callable[[], list[Any]] | None) -> list[str]:
    """Validation errors of ``stage`` that ``baseline()`` (the input, validated only when needed) lacks."""
    return split_errors(stage, baseline)[0]


def split_errors(stage: Any, baseline: Callable[[], list[Any]] | None) -> tuple[list[str], list[str]]:
    """(errors of ``stage`` that ``baseline()`` lacks - ours, errors that it has - the input's). The input is
    validated only when the stage has errors at all."""
    from ..usd.validate import real_errors, validate_stage

    findings = real_errors(validate_stage(stage))
    if not findings:
        return [], []
    seen = {(f.rule, f.message) for f in (baseline() if baseline else [])}
    text = [(f"{f.rule}: {f.message}", (f.rule, f.message) in seen) for f in findings]
    return [t for t, old in text if not old], [t for t, old in text if old]


@dataclass(frozen=True)
class _Outputs:
    """Every path one run writes, checked against the inputs (and each other) before any work."""

    layer: Path
    write: bool  # False: a dry run, or no output (the service returns the layer's text instead)
    report: Path | None
    preview: Path | None
    html: Path | None
    mdl_dir: Path | None
    mdl_rel: str | None  # ``mdl_dir`` relative to the layer, as the MDL shaders reference it


def _check_options(opts: ApplyOptions) -> None:
    if opts.variants and not 2 <= opts.variants <= 16:
        raise InputError(f"--variants {opts.variants}: expected a number of candidate looks between 2 and 16")
    if opts.load not in {x.value for x in Load}:
        raise InputError(f"--load {opts.load!r}: expected 'all' or 'none'")
    if not opts.text.strip() and not opts.extra:
        raise InputError("text is empty; expected a scene description such as 'worn oak cabinets and copper pots'")


def _outputs(opts: ApplyOptions, src: Path) -> _Outputs:
    from ..usd.layers import check_output_path, composed_inputs

    inputs = [src, *composed_inputs(src)]
    out = (
        check_output_path(opts.output, inputs, stage=src, overwrite=opts.overwrite)
        if opts.output is not None
        else src.with_suffix(".looks.usda")
    )
    mdl_dir, mdl_rel = mdl_dir_arg(opts.mdl_dir, out)
    return _Outputs(
        layer=out,
        write=opts.output is not None and not opts.dry_run,
        report=check_output_path(opts.report, [*inputs, out], exts={".json"}) if opts.report else None,
        preview=check_output_path(opts.preview, [*inputs, out], exts={".png"}) if opts.preview else None,
        html=check_output_path(opts.html, [*inputs, out], exts={".html", ".htm"}) if opts.html else None,
        mdl_dir=mdl_dir,
        mdl_rel=mdl_rel,
    )


def _confine(opts: ApplyOptions) -> None:
    """``--root``: the stage and every file it composes (the pre-pass of :mod:`usd_text2mat.usd.prescan`, the
    service's check), and every output path, inside the roots - before anything is opened by USD or written."""
    from ..core.errors import OutsideRootsError
    from ..usd.prescan import inside, prescan  # pxr: the USD side loads on first apply (module docstring)

    roots = [Path(r) for r in opts.roots]
    for r in roots:
        if not r.is_dir():
            raise InputError(f"--root {str(r)!r}: expected an existing folder")
    prescan(Path(opts.stage).resolve(), inside(roots), str)
    check = inside(roots)
    for what, p in (("output", opts.output), ("report", opts.report), ("preview", opts.preview), ("html", opts.html)):
        if p is not None:
            try:
                check(Path(p).parent.resolve() / Path(p).name, "", "")
            except OutsideRootsError:
                raise OutsideRootsError(f"--{what} {p!r} is outside the --root folders") from None


def apply_file(opts: ApplyOptions) -> ApplyFileResult:
    """Run ``apply`` on files. Raises :class:`~usd_text2mat.core.errors.Text2MatError` subclasses on bad input."""
    from ..usd.apply_report import ApplyFileReport
    from ..usd.layers import open_override_stage
    from ..usd.pipeline import apply_looks

    _check_options(opts)
    if opts.roots:
        _confine(opts)
    opened = open_override_stage(opts.stage, load_payloads=opts.load == Load.ALL)
    outs = _outputs(opts, opened.source_path)
    warnings = list(opened.warnings)
    try:
        look = opts.look(outs.mdl_rel)
        res = apply_looks(opened.stage, opts.text, opts.extra, look, dry_run=opts.dry_run, variants=opts.variants)
    except Text2MatError as e:
        if outs.report is not None and e.exit_code == 7:
            unmatched = e.unmatched if isinstance(e, NoMaterialPhraseError) else []
            failed: dict[str, Any] = {"bindings": [], "unmatched": unmatched, "error": str(e)}
            failed["composition_errors"] = opened.composition_errors
            atomic_write_bytes(outs.report, json.dumps(failed, indent=2).encode())
        raise
    report = ApplyFileReport(
        res.decisions(),
        stage=str(opened.source_path),
        output=str(outs.layer) if outs.write else None,
        warnings=warnings,  # the same list: every warning the run gives is in the report
        composition_errors=opened.composition_errors,
    )
    text = None if opts.dry_run else _write_looks(opts, opened, res, outs, report)
    warnings += res.notes
    html = None
    if outs.html is not None or opts.html_inline:
        html = _html_report(report, opened, outs.preview if outs.write else None, opts.dry_run)
        if outs.html is not None:
            atomic_write_bytes(outs.html, html.encode("utf-8"))
            report.html = str(outs.html)
    if outs.report is not None:
        atomic_write_bytes(outs.report, (json.dumps(report.to_json_dict(), indent=2, sort_keys=True) + "\n").encode())
    return ApplyFileResult(report, warnings, text, html if opts.html_inline else None)


def _write_looks(
    opts: ApplyOptions, opened: OverrideStage, res: ApplyResult, outs: _Outputs, report: ApplyFileReport
) -> str | None:
    """Write the layer (and MDL modules, preview), validate it and lint the new looks; fills ``report``'s
    written-side fields and returns the layer's ``.usda`` text (``None`` for a binary layer)."""
    from ..predictors.registry import DEFAULT_PREDICTOR
    from ..usd.layers import layer_text, save_layer
    from ..usd.plausibility import check_physics

    write, out = outs.write, outs.layer
    modules = (
        write_mdl_modules(outs.mdl_dir, res.assigned.predictions, res.assigned.materials, opts.overwrite)
        if outs.mdl_dir and write
        else []
    )
    prov = provenance(opts.predictor or DEFAULT_PREDICTOR, list(res.assigned.predictions))
    text = None
    if not write or out.suffix.lower() == ".usda":
        text = layer_text(opened.layer, out, prov)
    within = tuple(Path(r) for r in (*opts.output_within, *opts.roots))
    if write and text is not None:
        atomic_write_bytes(out, text.encode("utf-8"), within)
    elif write:
        save_layer(opened.layer, out, prov, within)  # .usd / .usdc: binary
    report.validation_errors, report.input_errors = split_errors(opened.stage, opened.validate_input)
    report.mdl_modules = modules
    report.warnings += [f"validation: {p}" for p in report.validation_errors]
    # the looks this run authored, not the input's
    report.physics = check_physics(opened.stage, materials=[str(m.GetPath()) for m in res.assigned.materials.values()])
    implausible = report.implausible()
    if implausible:
        looks = sorted({f.material.rsplit("/", 1)[-1] for f in implausible})
        more = f" and {len(looks) - 4} more" if len(looks) > 4 else ""
        report.warnings.append(
            f"physics: {len(implausible)} implausible value(s) in the new looks ({', '.join(looks[:4])}{more});"
            + " usd-text2mat validate --physics OUT shows each with its expected range and source"
        )
    if outs.preview is not None and write:
        from ..render.stage_preview import render_to_png

        w, h = opts.size
        shot = render_to_png(
            out, outs.preview, width=w, height=h, before=opened.source_path if opts.before_after else None
        )
        report.preview = str(outs.preview)
        report.preview_camera = shot.camera  # None: framed automatically
    return text


def _html_report(report: ApplyFileReport, opened: OverrideStage, preview_png: Path | None, dry_run: bool) -> str:
    """The report page: the --preview image when one was written, else a before/after render of the stage
    in memory (no file is read again but the input, for "before")."""
    from pxr import Usd

    from ..render.report import report_html, report_images
    from ..usd.scene_buffers import SceneBuffers, scene_buffers

    try:  # the 3D view is a view: a stage it cannot draw costs the view, never the run
        scene: SceneBuffers | str = scene_buffers(opened.stage)
    except Exception as e:  # noqa: BLE001 - USD and numpy raise many kinds; the note names it
        scene = f"the stage's geometry could not be read for it ({type(e).__name__}: {e})"
    if preview_png is not None and preview_png.is_file():
        images = report_images(report)
        images.preview = preview_png.read_bytes()
    elif dry_run:
        images = report_images(report)
        images.notes.append("no preview: a dry run authors nothing")
    else:
        before = Usd.Stage.Open(str(opened.source_path), Usd.Stage.LoadAll)
        images = report_images(report, before=before, after=opened.stage)
    return report_html(report, images, scene=scene)
