"""The commands that read stages: ``assign``, ``validate``, ``apply``, ``preview`` and ``batch``."""

from __future__ import annotations

import argparse
import sys
from dataclasses import asdict
from typing import Any

from ...core.errors import BatchFailedError, InputError, ValidationFailedError
from ...core.files import check_input_file
from ..apply_file import parse_assign_items
from .output import emit_json, print_apply, warn


def cmd_assign(args: argparse.Namespace) -> int:
    from ..assign_file import AssignOptions, assign_file

    opts = AssignOptions(
        stage=args.stage,
        output=args.output,
        pairs=tuple(parse_assign_items(args.assign)),
        predictor=args.predictor,
        purpose=args.purpose,
        mdl=args.mdl,
        mdl_dir=args.mdl_dir,
        overwrite=args.overwrite,
        override=args.override,
        looks=args.looks,
    )
    res = assign_file(opts)
    for w in res.warnings:
        warn(w)
    for problem in res.validation_errors:
        warn(f"validation: {problem}")
    assigned = res.assigned
    if args.json:
        emit_json(
            {
                "output": str(res.output),
                "materials": [
                    dict(p.to_json_dict(), path=str(assigned.materials[k].GetPath()))
                    for k, p in assigned.predictions.items()
                ],
                "bindings": [asdict(b) for b in assigned.bindings],
                "mdl_modules": res.mdl_modules,
                "warnings": res.warnings,
                "validation_errors": res.validation_errors,
            }
        )
    else:
        for b in assigned.bindings:
            extra = f"  ({b.note})" if b.note else ""
            print(f"{b.bound_on} -> {b.material}{extra}")
        print(f"wrote {res.output}")
    return 0


def cmd_validate(args: argparse.Namespace) -> int:
    from ...usd.layers import open_stage
    from ...usd.validate import by_layer, validate_stage

    src = open_stage(args.stage)
    findings = validate_stage(src.stage)
    layer = _validated_layer(src.stage, args.layer)
    theirs: list[Any] = []
    if layer is not None:
        findings, theirs = by_layer(findings, layer)
    real = [f for f in findings if not f.ignored and (f.level == "error" or args.strict)]
    physics = []
    if args.physics:
        from ...usd.plausibility import check_physics

        physics = check_physics(src.stage)
    bad_physics = [f for f in physics if f.severity == "implausible" or args.strict]
    if args.json:
        doc: dict[str, Any] = {
            "stage": str(src.path),
            "ok": not real and not bad_physics,
            "findings": [f.to_json_dict() for f in findings],
            "composition_warnings": src.warnings,
        }
        if layer is not None:
            doc.update(layer=layer.identifier, input_findings=[f.to_json_dict() for f in theirs])
        if args.physics:
            doc["physics"] = [f.to_json_dict() for f in physics]
        emit_json(doc)
    else:
        for w in src.warnings:
            warn(w)
        for f in findings + theirs:
            tag = f"ignored ({f.ignored})" if f.ignored else f.level if f in findings else f"not counted: {f.level}"
            sites = ", ".join(f.sites[:3])
            print(f"[{tag}] {f.rule}: {f.message}" + (f"  @ {sites}" if sites else ""))
        for pf in physics:
            where = f"{pf.shader}.inputs:{pf.input} = {pf.value}"
            print(f"[{pf.severity}] physics {pf.rule}: {where}: {pf.message}; expected {pf.expected} ({pf.source})")
        ignored = sum(1 for f in findings if f.ignored)
        print(f"{len(real)} problem(s), {ignored} known usd-core false positive(s) ignored")
        if layer is not None:
            n_input = sum(1 for f in theirs if f.level == "error" and not f.ignored)
            print(f"only what {layer.identifier} authors is counted; {n_input} error(s) elsewhere in the stage are not")
        if args.physics:
            n_check = sum(1 for f in physics if f.severity == "check")
            print(f"physics: {len(physics) - n_check} implausible value(s), {n_check} to check")
    if real or bad_physics:
        return ValidationFailedError.exit_code
    return 0


def _validated_layer(stage: Any, name: str | None) -> Any:
    """The layer ``validate --layer`` checks: None without the option, the stage's root layer for a bare
    ``--layer``, else the named layer, which must be one the stage composes."""
    if name is None:
        return None
    if not name:
        return stage.GetRootLayer()
    from pxr import Sdf

    layer = Sdf.Layer.Find(name) or Sdf.Layer.FindOrOpen(name)
    if layer is None or layer not in stage.GetUsedLayers():
        used = ", ".join(lyr.identifier for lyr in stage.GetUsedLayers() if not lyr.anonymous)
        raise InputError(f"--layer {name!r}: expected one of the layers the stage composes ({used})")
    return layer


def cmd_apply(args: argparse.Namespace) -> int:
    from ..apply_file import ApplyOptions, apply_file, read_text_file

    text = str(args.text) if args.text is not None else read_text_file(args.text_file)
    opts = ApplyOptions(
        stage=args.stage,
        output=args.output,
        text=text,
        extra=tuple(parse_assign_items(args.assign or [])),
        report=args.report,
        preview=args.preview,
        before_after=args.before_after,
        size=parse_size(args.size),
        predictor=args.predictor,
        purpose=args.purpose,
        mdl=args.mdl,
        mdl_dir=args.mdl_dir,
        overwrite=args.overwrite,
        dry_run=args.dry_run,
        variants=args.variants,
        override=args.override,
        looks=args.looks,
        load=args.load,
        html=args.html,
        roots=tuple(args.root),
    )
    res = apply_file(opts)
    for w in res.warnings:
        warn(w)
    if args.json:
        emit_json(res.report.to_json_dict())
    else:
        print_apply(res.report, args.dry_run)
    return 0


def parse_size(text: str) -> tuple[int, int]:
    try:
        w, h = (int(x) for x in text.lower().split("x"))
    except ValueError:
        raise InputError(f"--size {text!r}: expected WIDTHxHEIGHT such as 1024x768") from None
    if not (16 <= w <= 8192 and 16 <= h <= 8192):
        raise InputError(f"--size {text!r}: each side must be in [16, 8192]")
    return w, h


def cmd_preview(args: argparse.Namespace) -> int:
    from ...render.stage_preview import render_to_png
    from ...usd.layers import check_output_path

    stage = check_input_file(args.stage, "stage")
    png = check_output_path(args.output, [stage], exts={".png"})
    w, h = parse_size(args.size)
    purpose = {"all": "", "full": "full", "preview": "preview"}[args.purpose]
    res = render_to_png(stage, png, w, h, purpose=purpose, camera=args.camera)
    if args.json:
        emit_json({"output": str(png), "triangles": res.triangles, "batches": res.meshes, "camera": res.camera})
    else:
        seen = f"camera {res.camera}" if res.camera else "framed automatically (the stage has no camera)"
        print(f"wrote {png} ({res.triangles:,} triangles; {seen})")
    return 0


def cmd_batch(args: argparse.Namespace) -> int:
    from ..batch import load_manifest, run_jobs, summary

    jobs = load_manifest(args.manifest)
    if args.jobs is not None and not 1 <= args.jobs <= 256:
        raise InputError(f"--jobs {args.jobs}: expected 1..256 worker processes")
    results = run_jobs(jobs, workers=args.jobs, dask=args.dask, progress=not args.json)
    doc = summary(results)
    if args.json:
        emit_json(doc.to_json_dict())
    else:
        for r in results:
            status = (
                f"ok ({r.bindings} bindings, {r.unmatched} unmatched)" if r.ok else f"FAILED [{r.exit_code}] {r.error}"
            )
            print(f"job {r.index}: {r.stage} -> {r.output}: {status}")
        print(f"{doc.succeeded} succeeded, {doc.failed} failed")
    if doc.failed:
        sys.stderr.write(f"Error: {doc.failed} of {len(results)} batch job(s) failed (see above)\n")
        return BatchFailedError.exit_code
    return 0
