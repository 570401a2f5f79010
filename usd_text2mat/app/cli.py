"""``usd-text2mat`` command line. Thin: parse arguments, call the API, print, map errors to exit codes.

Data goes to stdout (``--json`` for pipelines), diagnostics to stderr. Errors print one line,
``Error: ...``, and exit with the code documented in ``docs/errors.md`` (``--debug`` shows tracebacks).

Each command imports what it runs inside its function (the one place in the package that does so as a rule):
``--help`` and ``--version`` load none of pxr, onnxruntime, chromadb, torch or fastapi, and ``predict`` no pxr.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import re
import resource
import sys
import traceback
from collections.abc import Callable, Iterator, Sequence
from dataclasses import asdict
from pathlib import Path
from typing import TYPE_CHECKING, Any, NoReturn

from ..core.errors import EXIT_CODES, InputError, Text2MatError
from ..core.files import atomic_write_bytes, check_input_file, check_output_dir
from ..core.options import Load, MdlShader, Override, Purpose
from ..core.version import __version__
from .apply_file import parse_assign_items

if TYPE_CHECKING:  # the USD side loads with the command that needs it (pxr and the matcher: ~0.5 s)
    from ..usd.apply_report import ApplyFileReport, BindingRow

__all__ = ["main"]

Handler = Callable[[argparse.Namespace], int]


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:
        sys.stderr.write(f"Error: {message} (try '{self.prog} --help')\n")
        raise SystemExit(2)


def _emit_json(obj: Any) -> None:
    sys.stdout.write(json.dumps(obj, indent=2, sort_keys=True) + "\n")


_WARNED: list[str] = []


def _warn(msg: str) -> None:
    _WARNED.append(msg)
    sys.stderr.write(f"Warning: {msg}\n")


@contextlib.contextmanager
def _python_warnings(debug: bool) -> Iterator[None]:
    """Python warnings (ours: an unwritable cache folder, a rebuilt corrupt cache) as one ``Warning:`` line
    each, without the source line; with ``--debug`` as Python prints them."""
    import warnings

    if debug:
        yield
        return
    with warnings.catch_warnings():

        def show(message: Any, category: Any, filename: str, lineno: int, file: Any = None, line: Any = None) -> None:
            text = " ".join(str(message).split())
            if text not in _WARNED:
                _warn(text)

        warnings.showwarning = show
        yield


_VALIDATOR_PATH_NOISE = re.compile(r"^Ill-formed SdfPath <[^>]*\.[A-Za-z0-9]+> at character \d+")
_USD_NOISE = re.compile(r"^In <[^>]*>: |\s*\(instantiating stage on stage @[^@]*@ <0x[0-9a-f]+>\)$")


@contextlib.contextmanager
def _usd_warnings() -> Iterator[None]:
    """USD's own warnings (a missing reference, say), once each as our ``Warning:`` lines, instead of one
    raw ``Warning: in _ReportErrors at line ... of stage.cpp`` line per stage USD composes. Warnings that
    repeat one we printed already (composition errors) are dropped; on failure only the error is shown."""
    from pxr import Tf

    ours = {f"{m.value}.mdl" for m in MdlShader}  # Omniverse's MDL library: resolves there, not here
    trap_type = getattr(Tf, "DiagnosticTrap", None)
    if trap_type is None:  # an older USD: its warnings print as they always did
        yield
        return
    with trap_type() as trap:
        ok = False
        try:
            yield
            ok = True
        finally:
            for w in trap.GetWarnings() if ok else []:
                text = _USD_NOISE.sub("", " ".join(str(w.commentary).split()))
                assets = set(re.findall(r"@([^@]+)@|<([^>]+)>", text))
                assets = {a or b for a, b in assets}
                if not text or assets & ours or any(a.split(":SDF_FORMAT_ARGS")[0].endswith(".mtlx") for a in assets):
                    continue  # Omniverse's MDL library, and .mtlx references (summarised in one line already)
                if _VALIDATOR_PATH_NOISE.match(text):
                    continue  # UsdValidation's missing-reference check parsing an asset path as a prim path
                told = " ".join(_WARNED)
                if text in told or any(a.startswith("/") and f"@{a}@" in told for a in assets):
                    continue  # said already: a composition error names the same missing asset (which USD's
                    # missing-reference validator also turns into an "Ill-formed SdfPath </that/file>" warning)
                _warn(f"USD: {text}")
            trap.ClearWarnings()


def _params_table(preds: Sequence[Any]) -> str:
    cols = [
        ("metal", "base_metalness"),
        ("rough", "specular_roughness"),
        ("spec", "specular_weight"),
        ("aniso", "specular_roughness_anisotropy"),
        ("coat", "coat_weight"),
        ("fuzz", "fuzz_weight"),
        ("sss", "subsurface_weight"),
        ("trans", "transmission_weight"),
        ("ior", "specular_ior"),
    ]
    w = max([len(p.prompt) for p in preds] + [6])
    lines = [f"{'prompt':<{w}}  {'base_color (linear)':<20} " + " ".join(f"{c:>5}" for c, _ in cols)]
    for p in preds:
        d = p.params.to_dict()
        rgb = "(" + ", ".join(f"{c:.2f}" for c in d["base_color"]) + ")"
        lines.append(f"{p.prompt:<{w}}  {rgb:<20} " + " ".join(f"{d[k]:5.2f}" for _, k in cols))
        lobes = p.params.lobes()
        if lobes:
            lines.append(f"{'':<{w}}  + " + ", ".join(f"{k} {_short(v)}" for k, v in lobes.items()))
    return "\n".join(lines)


def _short(v: Any) -> str:
    if isinstance(v, list):
        return "(" + ", ".join(f"{c:.2f}" for c in v) + ")"
    if isinstance(v, bool):
        return "on" if v else "off"
    return f"{v:.4g}"


# --------------------------------------------------------------------------------------------- commands
def cmd_predict(args: argparse.Namespace) -> int:
    from ..predictors.registry import predict

    preds = predict(args.prompts, predictor=args.predictor, chroma_url=args.chroma_url)
    if args.json:
        out = []
        for p in preds:
            d = p.to_json_dict()
            if args.explain:
                d["explain"] = p.explain
            out.append(d)
        _emit_json(out)
    else:
        print(_params_table(preds))
        if args.explain:
            for p in preds:
                print(f"\n{p.prompt}: {p.source}")
                for w in p.explain.get("reading", []):
                    print(f"  {w['words']!r:24} {w['role']:10} {w['why']}")
                rest = {k: v for k, v in p.explain.items() if k != "reading"}
                print(json.dumps(rest, indent=2, sort_keys=True))
    return 0


def cmd_material(args: argparse.Namespace) -> int:
    from .material_file import MaterialOptions, material_file

    opts = MaterialOptions(
        prompts=tuple(args.prompts),
        output=args.output,
        predictor=args.predictor,
        chroma_url=args.chroma_url,
        mdl=args.mdl,
        mdl_dir=args.mdl_dir,
        mtlx_dir=args.mtlx,
        overwrite=args.overwrite,
    )
    res = material_file(opts)
    for problem in res.validation_errors:
        _warn(f"validation: {problem}")
    if args.json:
        _emit_json(
            {
                "output": str(res.output),
                "materials": [look.to_json_dict() for look in res.looks],
                "mdl_modules": res.mdl_modules,
                "mtlx_documents": res.mtlx_documents,
                "validation_errors": res.validation_errors,
            }
        )
    else:
        for look in res.looks:
            print(f"{look.path}  <- {look.prediction.prompt!r}  [{look.prediction.source}]")
        extra = [f"{len(res.mdl_modules)} MDL modules in {res.mdl_dir}"] if res.mdl_modules else []
        extra += [f"{len(res.mtlx_documents)} MaterialX documents in {res.mtlx_dir}"] if res.mtlx_documents else []
        print(f"wrote {res.output}" + (" and " + ", ".join(extra) if extra else ""))
    return 0


def cmd_assign(args: argparse.Namespace) -> int:
    from .assign_file import AssignOptions, assign_file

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
        _warn(w)
    for problem in res.validation_errors:
        _warn(f"validation: {problem}")
    assigned = res.assigned
    if args.json:
        _emit_json(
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
    from ..usd.layers import open_stage
    from ..usd.validate import by_layer, validate_stage

    src = open_stage(args.stage)
    findings = validate_stage(src.stage)
    layer = _validated_layer(src.stage, args.layer)
    theirs: list[Any] = []
    if layer is not None:
        findings, theirs = by_layer(findings, layer)
    real = [f for f in findings if not f.ignored and (f.level == "error" or args.strict)]
    physics = []
    if args.physics:
        from ..usd.plausibility import check_physics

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
        _emit_json(doc)
    else:
        for w in src.warnings:
            _warn(w)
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
        from ..core.errors import ValidationFailedError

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

    from ..core.errors import InputError

    layer = Sdf.Layer.Find(name) or Sdf.Layer.FindOrOpen(name)
    if layer is None or layer not in stage.GetUsedLayers():
        used = ", ".join(lyr.identifier for lyr in stage.GetUsedLayers() if not lyr.anonymous)
        raise InputError(f"--layer {name!r}: expected one of the layers the stage composes ({used})")
    return layer


def cmd_apply(args: argparse.Namespace) -> int:
    from .apply_file import ApplyOptions, apply_file, read_text_file

    text = str(args.text) if args.text is not None else read_text_file(args.text_file)
    opts = ApplyOptions(
        stage=args.stage,
        output=args.output,
        text=text,
        extra=tuple(parse_assign_items(args.assign or [])),
        report=args.report,
        preview=args.preview,
        before_after=args.before_after,
        size=_size(args.size),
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
        _warn(w)
    if args.json:
        _emit_json(res.report.to_json_dict())
    else:
        _print_apply(res.report, args.dry_run)
    return 0


def _size(text: str) -> tuple[int, int]:
    try:
        w, h = (int(x) for x in text.lower().split("x"))
    except ValueError:
        raise InputError(f"--size {text!r}: expected WIDTHxHEIGHT such as 1024x768") from None
    if not (16 <= w <= 8192 and 16 <= h <= 8192):
        raise InputError(f"--size {text!r}: each side must be in [16, 8192]")
    return w, h


#: Prims listed one per line for one look; past this the look is one line with a count (the report has them all).
MAX_PRIMS_PER_LINE = 12


def _print_apply(report: ApplyFileReport, dry_run: bool) -> None:
    d = report.decisions
    _print_bindings(d.bindings)
    for u in d.unmatched:
        if u.mention is None:
            print(f"no binding: sentence {(u.sentence or 0) + 1} {u.text!r}: {u.reason}")
            continue
        near = ", ".join(f"{n.prim} ({n.score:.2f})" for n in u.nearest)
        print(f"unmatched: {u.mention!r} ({u.prompt!r}): {u.reason}" + (f"; nearest: {near}" if near else ""))
    if d.kept_parts:
        objs = sorted({k.object for k in d.kept_parts})
        print(
            f"kept {len(d.kept_parts)} part(s) with their own looks on {', '.join(objs)} (--override all restyles them)"
        )
    for m in d.main_surfaces:
        runner = f"; runner-up {m.runner_up or '(no look)'} {m.runner_up_share:.0%}" if m.runner_up else ""
        print(
            f"main surface of {m.object}: {m.look or '(parts without a look)'}"
            + f" ({m.share:.0%} of the visible surface{runner}; name a part to restyle another)"
        )
    for c in d.conflicts:
        print(f"conflict: {c}")
    if d.repeated_mentions:
        print(f"{d.repeated_mentions} repeated mention(s) (same object and material as an earlier one) merged")
    for prim, names in d.variants.items():
        print(f"lookdev variants on {prim}: {', '.join(names)} (selected: {names[0]})")
    before, after = d.prototypes
    if before:
        on = {
            r.bound_on
            for r in d.bindings
            if r.bound_on and r.bound_on != r.prim and not r.prim.startswith(r.bound_on + "/")
        }  # a binding away from its prim and its ancestors went on a class the instances inherit
        classes = sorted(c for c in on if not any(c.startswith(o + "/") for o in on))
        via = f"; looks inside instances authored on {', '.join(classes)}" if classes else ""
        kept = "kept" if before == after or dry_run else "CHANGED"
        print(f"instancing {kept}: {before} prototype(s) before, {after} after{via}")
    if not dry_run:
        seen = f"camera {report.preview_camera}" if report.preview_camera else "framed automatically"
        print(f"wrote {report.output}" + (f" and {report.preview} ({seen})" if report.preview else ""))


def _print_bindings(rows: Sequence[BindingRow]) -> None:
    """One line per binding; a look bound on many prims (a layout's 494 teapots) is one line with a count (the
    report lists every prim)."""
    groups: dict[tuple[str, str, str], list[BindingRow]] = {}
    for r in rows:
        groups.setdefault((str(r.mention), r.prompt, str(r.material)), []).append(r)
    lines: list[tuple[str, BindingRow]] = []
    for g in groups.values():
        if len(g) <= MAX_PRIMS_PER_LINE:
            lines += [(r.prim + (f" (in {r.instances} instances)" if r.instances else ""), r) for r in g]
        else:
            lines.append((f"{g[0].prim} and {len(g) - 1} more prims", g[0]))
    if lines:
        wp = max(len(p) for p, _ in lines)
        wm = max(len(str(r.mention)) for _, r in lines)
        print(f"{'prim':<{wp}}  {'mention':<{wm}}  {'score':>5}  prompt -> material")
        for p, r in lines:
            mat = r.material or "(dry run)"
            print(f"{p:<{wp}}  {str(r.mention):<{wm}}  {r.score:5.2f}  {r.prompt!r} -> {mat}")


def cmd_preview(args: argparse.Namespace) -> int:
    from ..render.stage_preview import render_to_png
    from ..usd.layers import check_output_path

    stage = check_input_file(args.stage, "stage")
    png = check_output_path(args.output, [stage], exts={".png"})
    w, h = _size(args.size)
    purpose = {"all": "", "full": "full", "preview": "preview"}[args.purpose]
    res = render_to_png(stage, png, w, h, purpose=purpose, camera=args.camera)
    if args.json:
        _emit_json({"output": str(png), "triangles": res.triangles, "batches": res.meshes, "camera": res.camera})
    else:
        seen = f"camera {res.camera}" if res.camera else "framed automatically (the stage has no camera)"
        print(f"wrote {png} ({res.triangles:,} triangles; {seen})")
    return 0


def cmd_swatch(args: argparse.Namespace) -> int:
    from ..predictors.registry import predict
    from ..render.stage_preview import render_swatches
    from ..usd.layers import check_output_path

    png = check_output_path(args.output, exts={".png"})
    preds = predict(args.prompts, predictor=args.predictor, chroma_url=args.chroma_url)
    if not 1 <= args.columns <= 64:
        raise InputError(f"--columns {args.columns}: expected 1..64")
    used = render_swatches(preds, png, columns=args.columns, renderer=args.renderer)
    if args.json:
        _emit_json({"output": str(png), "renderer": used, "materials": [p.to_json_dict() for p in preds]})
    else:
        print(f"wrote {png} ({len(preds)} swatches, {used} renderer)")
    return 0


def cmd_finishes(args: argparse.Namespace) -> int:
    from ..materials.finishes import FINISHES

    if args.markdown:
        print("| finish | synonyms | edits | why |\n|---|---|---|---|")
        for f in FINISHES:
            edits = "; ".join(f"`{k}` " + ", ".join(str(op) for op in ops) for k, ops in f.edits.items())
            print(f"| {f.word} | {', '.join(f.synonyms)} | {edits} | {f.why} |")
    elif args.json:
        _emit_json(
            [
                {
                    "word": f.word,
                    "synonyms": list(f.synonyms),
                    "edits": {k: [list(o) for o in v] for k, v in f.edits.items()},
                    "why": f.why,
                }
                for f in FINISHES
            ]
        )
    else:
        for f in FINISHES:
            print(f"{f.word:<16} {f.why}")
    return 0


def cmd_batch(args: argparse.Namespace) -> int:
    from ..core.errors import BatchFailedError
    from .batch import load_manifest, run_jobs, summary

    jobs = load_manifest(args.manifest)
    if args.jobs is not None and not 1 <= args.jobs <= 256:
        raise InputError(f"--jobs {args.jobs}: expected 1..256 worker processes")
    results = run_jobs(jobs, workers=args.jobs, dask=args.dask, progress=not args.json)
    doc = summary(results)
    if args.json:
        _emit_json(doc)
    else:
        for r in results:
            status = (
                f"ok ({r.bindings} bindings, {r.unmatched} unmatched)" if r.ok else f"FAILED [{r.exit_code}] {r.error}"
            )
            print(f"job {r.index}: {r.stage} -> {r.output}: {status}")
        print(f"{doc['succeeded']} succeeded, {doc['failed']} failed")
    if doc["failed"]:
        sys.stderr.write(f"Error: {doc['failed']} of {len(results)} batch job(s) failed (see above)\n")
        return BatchFailedError.exit_code
    return 0


def _need_torch(what: str) -> None:
    import importlib.util

    if importlib.util.find_spec("torch") is None:
        raise InputError(f"{what} needs torch: pip install torch==2.13.0 'usd_text2mat[train]'")


def cmd_train(args: argparse.Namespace) -> int:
    _need_torch("train")
    from ..text.encode import get_encoder

    out = check_output_dir(args.output)
    encoder = get_encoder(args.encoder) if args.encoder else None
    if args.config == "tower":
        return _train_tower(args, out, encoder)
    from ..training.train import train

    model = train(out, config=args.config, seed=args.seed, scale=args.scale, encoder=encoder, progress=not args.json)
    cfg = model.config
    if args.json:
        _emit_json({"output": str(out), "config": cfg})
    else:
        print(
            f"wrote {out}/model.safetensors and config.json ({cfg['name']}, seed {cfg['seed']}, "
            + f"{cfg['n_prompts']} prompts, data {cfg['data_hash']}, {cfg['train_seconds']} s)"
        )
    return 0


def _train_tower(args: argparse.Namespace, out: Path, encoder: Any) -> int:
    from ..training.tower import CONFIG, WEIGHTS, train_tower

    train_tower(out, seed=args.seed, scale=args.scale, encoder=encoder, progress=not args.json)
    meta = json.loads((out / CONFIG).read_text(encoding="utf-8"))
    if args.json:
        _emit_json({"output": str(out), "config": meta})
    else:
        v = meta["validation"]
        print(
            f"wrote {out}/{WEIGHTS} and {CONFIG} (seed {meta['seed']}, {meta['n_pairs']} pairs, "
            + f"{meta['train_seconds']} s); validation: zero-shot top-1 {v['top1']:.3f}, top-5 {v['top5']:.3f} "
            + f"of {v['n_names']} names, metal probe AUC {v['metal_auc']:.3f}, roughness probe Spearman "
            + f"{v['roughness_spearman']:.3f}"
        )
    return 0


def cmd_eval(args: argparse.Namespace) -> int:
    if args.tower:
        return _eval_tower(args)
    from ..training import wording
    from ..training.evaluate import evaluate, per_value_table, summary_table

    report = evaluate(models=args.models, part=args.part)
    report["wording"] = wording.report(models=args.models, part=args.part)
    if args.output:
        from ..usd.layers import check_output_path

        atomic_write_bytes(
            check_output_path(args.output, exts={".json"}),
            (json.dumps(report, indent=2, sort_keys=True) + "\n").encode(),
        )
    if args.json:
        _emit_json(report)
    else:
        print(f"{args.part} words\n")
        print(summary_table(report))
        print("\nper value, every prompt of the part (MAE):\n")
        print(per_value_table(report))
        print(f"\nwording set ({args.part} part): identity-flip rate / share of checks held, per modifier class\n")
        print(wording.table(report["wording"]))
        print(
            "\nMAE = mean absolute error of the 8 learned values; metal AUC = chance a metal ranks above a dielectric"
            + " on predicted metalness (0.5 = chance); dE00 = CIEDE2000. Full numbers: --json."
        )
    return 0


def _eval_tower(args: argparse.Namespace) -> int:
    _need_torch("eval --tower")
    from dataclasses import asdict

    from ..training.tower import load_tower, score_tower

    scores = score_tower(load_tower(None if args.tower == "shipped" else args.tower), args.part)
    if args.output:
        from ..usd.layers import check_output_path

        doc = json.dumps(asdict(scores), indent=2, sort_keys=True) + "\n"
        atomic_write_bytes(check_output_path(args.output, exts={".json"}), doc.encode())
    if args.json:
        _emit_json(asdict(scores))
    else:
        print(
            f"material tower, {scores.part} materials ({scores.n_names} names): zero-shot top-1 {scores.top1:.3f}, "
            + f"top-5 {scores.top5:.3f}; metal probe AUC {scores.metal_auc:.3f}; roughness probe Spearman "
            + f"{scores.roughness_spearman:.3f}"
        )
    return 0


# ------------------------------------------------------------------------------------------- the parser
def _common(p: argparse.ArgumentParser, predictor: bool = True) -> None:
    p.add_argument("--json", action="store_true", help="print machine-readable JSON on stdout")
    if predictor:
        p.add_argument(
            "--predictor",
            default=None,
            help="text->material predictor: learned (default), paper, retrieval, or learned:MODEL_DIR",
        )
        p.add_argument(
            "--chroma-url",
            default=None,
            metavar="URL",
            help="use a Chroma server (http://HOST:PORT) instead of the embedded cache (env USD_TEXT2MAT_CHROMA_URL)",
        )


def _authoring(p: argparse.ArgumentParser) -> None:
    p.add_argument("-o", "--output", required=True, metavar="OUT.usda", help="layer to write (never an input)")
    p.add_argument(
        "--mdl",
        choices=[m.value for m in MdlShader],
        default=MdlShader.OMNI_SURFACE.value,
        help="Omniverse MDL material for outputs:mdl:surface (default OmniSurface)",
    )
    p.add_argument(
        "--mdl-dir",
        metavar="DIR",
        help="also write one standalone .mdl module per look into DIR and point the MDL shaders at them",
    )
    p.add_argument(
        "--overwrite",
        action="store_true",
        help="replace MDL modules already in --mdl-dir, and an output that is another stage's looks layer",
    )


def _purpose_option(p: argparse.ArgumentParser, text: str = "binding purpose (default all)") -> None:
    p.add_argument("--purpose", choices=[x.value for x in Purpose], default=Purpose.ALL.value, help=text)


def _override_option(p: argparse.ArgumentParser, text: str) -> None:
    p.add_argument("--override", choices=[x.value for x in Override], default=Override.MAIN.value, help=text)


def _looks_option(p: argparse.ArgumentParser) -> None:
    p.add_argument("--looks", metavar="PRIM_PATH", help="scope for the new materials (default /<defaultPrim>/Looks)")


def _size_option(p: argparse.ArgumentParser, what: str) -> None:
    p.add_argument("--size", default="1024x768", metavar="WxH", help=f"{what} size (default 1024x768)")


Subparsers = Any  # argparse's _SubParsersAction is private: typed loosely on purpose


def _add_predict(sub: Subparsers) -> None:
    p = sub.add_parser(
        "predict",
        help="print material parameters for prompts",
        description="Predict physically based parameters for each PROMPT.",
    )
    p.add_argument("prompts", nargs="+", metavar="PROMPT")
    p.add_argument("--explain", action="store_true", help="show which knowledge entries produced each value")
    _common(p)
    p.set_defaults(func=cmd_predict)


def _add_material(sub: Subparsers) -> None:
    p = sub.add_parser(
        "material",
        help="write a stage of looks, one per prompt",
        description="Write a new stage holding one UsdShade Material per PROMPT under /World/Looks.",
    )
    p.add_argument("prompts", nargs="+", metavar="PROMPT")
    p.add_argument(
        "--mtlx",
        metavar="DIR",
        help="also write each look's OpenPBR shader as DIR/<Look>.mtlx (validated by MaterialX; needs materialx)",
    )
    _authoring(p)
    _common(p)
    p.set_defaults(func=cmd_material)


def _add_assign(sub: Subparsers) -> None:
    p = sub.add_parser(
        "assign",
        help="bind looks to named prims (non-destructive layer)",
        description="Bind a look per PROMPT to each PRIM_PATH, in a new layer that sublayers STAGE.",
    )
    p.add_argument("stage", metavar="STAGE")
    p.add_argument(
        "--assign",
        action="append",
        required=True,
        metavar="PRIM_PATH=PROMPT",
        help="bind PROMPT's look to PRIM_PATH (repeatable)",
    )
    _purpose_option(p)
    _override_option(
        p, "a look for a whole object: its main surface, keeping parts with their own looks (main), or all parts"
    )
    _looks_option(p)
    _authoring(p)
    _common(p)
    p.set_defaults(func=cmd_assign)


def _add_validate(sub: Subparsers) -> None:
    p = sub.add_parser(
        "validate",
        help="run UsdValidation, ignoring known usd-core noise",
        description="Validate STAGE with UsdValidation; exit 8 when it has real errors.",
    )
    p.add_argument("stage", metavar="STAGE")
    p.add_argument("--strict", action="store_true", help="treat warnings (and physics 'check' findings) as problems")
    p.add_argument(
        "--layer",
        nargs="?",
        const="",
        metavar="LAYER",
        help="count only findings at prims and properties LAYER authors (bare --layer: STAGE's own root layer, "
        + "e.g. the looks layer apply wrote); the rest of the stage's findings are listed, not counted",
    )
    p.add_argument(
        "--physics",
        action="store_true",
        help="also lint every UsdPreviewSurface / OpenPBR material for physically implausible values (albedo, "
        + "metal F0, IOR, transmission, subsurface units...), each with the expected range and its source",
    )
    _common(p, predictor=False)
    p.set_defaults(func=cmd_validate)


def _add_apply(sub: Subparsers) -> None:
    p = sub.add_parser(
        "apply",
        help="describe a scene in prose; bind looks to the objects it names",
        description="Parse a scene paragraph, match each described object to prims of STAGE, and "
        + "bind one look per distinct material, in a new layer that sublayers STAGE.",
    )
    p.add_argument("stage", metavar="STAGE")
    src = p.add_mutually_exclusive_group(required=True)
    src.add_argument("--text", metavar="TEXT", help="the scene description")
    src.add_argument("--text-file", metavar="FILE", help="read the description from a UTF-8 file (at most 2 MiB)")
    p.add_argument("--assign", action="append", metavar="PRIM_PATH=PROMPT", help="explicit extra binding (repeatable)")
    p.add_argument("--report", metavar="REPORT.json", help="write every decision as JSON")
    p.add_argument("--dry-run", action="store_true", help="decide and report, write no layer")
    p.add_argument(
        "--variants",
        type=int,
        default=0,
        metavar="K",
        help="offer the K best candidate looks per bound object (2-16) in a 'usd_text2mat_look' variant set "
        + "on a switch material (instancing is kept)",
    )
    _override_option(
        p,
        "a look for a whole object: restyle its main surface and keep parts with their own looks (main, "
        + "default), or restyle every part (all)",
    )
    _looks_option(p)
    p.add_argument(
        "--load",
        choices=[x.value for x in Load],
        default=Load.ALL.value,
        help="load payloads (default all); none matches outside them",
    )
    _purpose_option(p)
    p.add_argument(
        "--root",
        action="append",
        default=[],
        metavar="DIR",
        help="confine the run to DIR (repeatable): every file the stage composes and every output must lie inside "
        + "(the service's --root check), else exit 4 before USD reads anything",
    )
    p.add_argument("--preview", metavar="OUT.png", help="render the result to a PNG (needs EGL)")
    p.add_argument("--before-after", action="store_true", help="with --preview: unshaded and shaded side by side")
    _size_option(p, "preview")
    p.add_argument(
        "--html",
        metavar="REPORT.html",
        help="write a self-contained HTML review page (before/after preview, bindings with swatches, unmatched "
        + "mentions and reasons; opens offline)",
    )
    _authoring(p)
    _common(p)
    p.set_defaults(func=cmd_apply)


def _add_preview(sub: Subparsers) -> None:
    p = sub.add_parser(
        "preview",
        help="render a stage to a PNG (pyrender, headless EGL)",
        description="Render STAGE (payloads loaded, instances expanded) to OUT.png.",
    )
    p.add_argument("stage", metavar="STAGE")
    p.add_argument("-o", "--output", required=True, metavar="OUT.png")
    _size_option(p, "image")
    p.add_argument(
        "--camera",
        metavar="PRIM|frame",
        help="a UsdGeom.Camera to render from, or 'frame' to frame the whole stage (default: the stage's render "
        + "settings camera or first camera, else frame)",
    )
    _purpose_option(p, "material purpose")
    _common(p, predictor=False)
    p.set_defaults(func=cmd_preview)


def _add_swatch(sub: Subparsers) -> None:
    p = sub.add_parser("swatch", help="render a labelled sheet of material balls, one per prompt")
    p.add_argument("prompts", nargs="+", metavar="PROMPT")
    p.add_argument("-o", "--output", required=True, metavar="SHEET.png")
    p.add_argument("--columns", type=int, default=4, help="balls per row (default 4)")
    p.add_argument(
        "--renderer",
        choices=["auto", "ball", "gl"],
        default="auto",
        help="ball: our material-ball renderer (torch; shows coat, fuzz, anisotropy...); gl: pyrender; "
        + "auto (default): ball when torch is installed",
    )
    _common(p)
    p.set_defaults(func=cmd_swatch)


def _add_serve(sub: Subparsers) -> None:
    p = sub.add_parser(
        "serve",
        help="run a local HTTP material service (FastAPI) for DCC and engine plug-ins",
        description="Serve /v1/health, /v1/predict, /v1/looks and /v1/apply as JSON (OpenAPI at /docs). "
        + "Loopback only unless a token is set; stages and outputs only inside --root folders. "
        + "Plug-ins call it with usd_text2mat.app.client (standard library only). See docs/serve.md.",
    )
    p.add_argument("--host", default="127.0.0.1", help="address to listen on (default 127.0.0.1)")
    p.add_argument("--port", type=int, default=8765, help="port (default 8765; 0 picks a free one)")
    p.add_argument("--root", action="append", metavar="DIR", help="folder stages and outputs may be in (repeatable)")
    p.add_argument(
        "--token", help="require 'Authorization: Bearer TOKEN' (env USD_TEXT2MAT_TOKEN); needed off loopback"
    )
    p.add_argument("--workers", type=int, default=2, help="requests computed at once (default 2)")
    p.add_argument("--queue", type=int, default=64, help="requests that may wait; more get 503 (default 64)")
    p.add_argument("--timeout", type=float, default=120.0, help="seconds per request before 504 (default 120)")
    p.add_argument(
        "--header-timeout",
        type=float,
        default=10.0,
        help="seconds a connection has to send its request head before 408 (default 10)",
    )
    p.add_argument("--predictor", default=None, help="default predictor: learned (default), paper, retrieval")
    _common(p, predictor=False)
    p.set_defaults(func=cmd_serve)


def _add_lookdev(sub: Subparsers) -> None:
    p = sub.add_parser(
        "lookdev",
        help="open a stage in the live lookdev page: click an object, type what it is made of, see it lit",
        description="Start the material service on loopback for STAGE and print the lookdev page's address "
        + "(three.js in the browser, served from the package; no network needed). Save writes a looks layer "
        + "beside the stage (docs/lookdev.md).",
    )
    p.add_argument("stage", metavar="STAGE")
    p.add_argument(
        "--root", action="append", metavar="DIR", help="folders the page may read and write (default: the stage's)"
    )
    p.add_argument("--port", type=int, default=8765, help="port (default 8765; 0 picks a free one)")
    p.add_argument("--open", action="store_true", help="open the page in the default browser")
    p.add_argument(
        "--predictor", default=None, help="predictor for the live looks: learned (default), paper, retrieval"
    )
    p.add_argument(
        "--token",
        help="require the token (env USD_TEXT2MAT_TOKEN): the browser asks for it once - any user name, the token "
        + "as the password - and the API takes it as 'Authorization: Bearer TOKEN'; never in a URL",
    )
    _common(p, predictor=False)
    p.set_defaults(func=cmd_lookdev)


def _add_finishes(sub: Subparsers) -> None:
    p = sub.add_parser("finishes", help="list the finish adjectives and what each does")
    p.add_argument("--markdown", action="store_true", help="print a Markdown table")
    _common(p, predictor=False)
    p.set_defaults(func=cmd_finishes)


def _add_batch(sub: Subparsers) -> None:
    p = sub.add_parser(
        "batch",
        help="run many apply jobs from a manifest (process pool or Dask)",
        description="Run the apply jobs listed in MANIFEST (JSON or CSV: stage, text|text_file, output, "
        + "optional report, assign, predictor, variants) in parallel. A failed job is reported and the others "
        + "go on; exit 12 when any failed.",
    )
    p.add_argument("manifest", metavar="MANIFEST")
    p.add_argument("--jobs", type=int, default=None, help="local worker processes (default: CPU count)")
    p.add_argument("--dask", metavar="SCHEDULER_ADDRESS", help="run on a Dask distributed scheduler instead")
    _common(p, predictor=False)
    p.set_defaults(func=cmd_batch)


def _add_train(sub: Subparsers) -> None:
    p = sub.add_parser(
        "train",
        help="train the learned model from scratch (needs torch)",
        description="Train the text->BRDF autoencoder (semi-supervised, then unsupervised) and write "
        + "model.safetensors + config.json into OUT_DIR; or, with --config tower, the material image tower the "
        + "paper configuration's image terms use (tower.safetensors + tower.json). The shipped models are "
        + "'train -o DIR --config {default,paper} --seed 2' and 'train -o DIR --config tower --seed 0'.",
    )
    p.add_argument("-o", "--output", required=True, metavar="OUT_DIR", help="folder for the model files")
    p.add_argument(
        "--config",
        default="default",
        choices=["default", "paper", "tower"],
        help="training configuration: default, paper, or tower (the material image tower)",
    )
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument("--scale", type=float, default=1.0, help="scale steps and data (0.01 = smoke run)")
    p.add_argument("--encoder", metavar="SPEC", help="text encoder: minilm (default) or clip:DIR (a local CLIP folder)")
    _common(p, predictor=False)
    p.set_defaults(func=cmd_train)


def _add_eval(sub: Subparsers) -> None:
    p = sub.add_parser(
        "eval",
        help="evaluate predictors on held-out words and materials",
        description="Compare retrieval and the learned models on nouns and adjectives held out of training.",
    )
    p.add_argument(
        "--models",
        nargs="+",
        default=["paper", "default"],
        metavar="MODEL",
        help="learned models to evaluate: shipped names or folders (default: paper default)",
    )
    p.add_argument(
        "--part",
        choices=["validation", "test"],
        default="validation",
        help="held-out words to score on: validation (every choice is made on it; default) or test (report once)",
    )
    p.add_argument("-o", "--output", metavar="REPORT.json", help="also write the full report")
    p.add_argument(
        "--tower",
        nargs="?",
        const="shipped",
        metavar="DIR",
        help="score the material image tower instead (zero-shot naming of held-out materials, metalness and "
        + "roughness probes; default: the shipped one)",
    )
    _common(p, predictor=False)
    p.set_defaults(func=cmd_eval)


#: One builder per command, in the order ``--help`` lists them.
COMMANDS = (
    _add_predict,
    _add_material,
    _add_assign,
    _add_validate,
    _add_apply,
    _add_preview,
    _add_swatch,
    _add_serve,
    _add_lookdev,
    _add_finishes,
    _add_batch,
    _add_train,
    _add_eval,
)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="usd-text2mat",
        description="Turn plain-language material descriptions into physically based UsdShade materials.",
        epilog="Exit codes: " + ", ".join(f"{v} {k}" for k, v in EXIT_CODES.items()),
    )
    parser.add_argument("--version", action="version", version=f"usd_text2mat {__version__}")
    parser.add_argument("--debug", action="store_true", help="show tracebacks for errors")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for add in COMMANDS:
        add(sub)
    return parser


def _raise_open_files_limit() -> None:
    """The serve process's soft limit on open files up to its hard limit (a CLI process of our own; the library
    never changes process limits)."""
    import resource

    soft, hard = resource.getrlimit(resource.RLIMIT_NOFILE)
    if hard != resource.RLIM_INFINITY and soft < hard:
        with contextlib.suppress(ValueError, OSError):
            resource.setrlimit(resource.RLIMIT_NOFILE, (hard, hard))


def cmd_serve(args: argparse.Namespace) -> int:
    from .serve import TOKEN_ENV, ServeConfig, run

    cfg = ServeConfig(
        host=args.host,
        port=args.port,
        roots=tuple(Path(r) for r in args.root or ()),
        token=args.token or os.environ.get(TOKEN_ENV) or None,
        workers=args.workers,
        queue=args.queue,
        timeout_s=args.timeout,
        header_timeout_s=args.header_timeout,
        predictor=args.predictor,
    ).check()
    _raise_open_files_limit()  # the service holds a file descriptor per open connection

    def ready(url: str) -> None:
        roots = ", ".join(str(r) for r in cfg.roots) or "none (/v1/apply is refused)"
        if args.json:  # one line, so a launcher can read it and go on
            line = {"url": url, "docs": f"{url}/docs", "roots": [str(r) for r in cfg.roots]}
            sys.stdout.write(json.dumps(line) + "\n")
        else:
            print(f"serving on {url} (API docs at {url}/docs; roots: {roots}); Ctrl-C stops")
        sys.stdout.flush()

    try:
        run(cfg, ready)
    except KeyboardInterrupt:  # Ctrl-C is how a service stops: uvicorn finished its requests and closed
        pass
    sys.stderr.write("stopped\n")
    return 0


def cmd_lookdev(args: argparse.Namespace) -> int:
    """``serve`` on loopback for one stage, printing (or opening) the lookdev page's address."""
    from urllib.parse import quote

    from .serve import TOKEN_ENV, ServeConfig, run

    stage = check_input_file(args.stage, "stage")
    roots = tuple(Path(r) for r in args.root) if args.root else (stage.parent,)
    token = args.token or os.environ.get(TOKEN_ENV) or None
    cfg = ServeConfig(host="127.0.0.1", port=args.port, roots=roots, predictor=args.predictor, token=token).check()
    rel = next((str(stage.relative_to(r)) for r in cfg.roots if stage.is_relative_to(r)), None)
    if rel is None:
        raise InputError(f"stage {args.stage!r} is outside every --root ({', '.join(map(str, cfg.roots))})")
    _raise_open_files_limit()

    def ready(url: str) -> None:
        page = f"{url}/lookdev#stage={quote(rel)}"
        if args.json:
            sys.stdout.write(json.dumps({"url": url, "page": page, "roots": [str(r) for r in cfg.roots]}) + "\n")
        else:
            signin = "  (sign in with any user name and the token as the password)" if token else ""
            print(f"lookdev page: {page}{signin}  (Ctrl-C stops)")
        sys.stdout.flush()
        if args.open:
            import webbrowser  # stdlib; only when asked to open a browser

            webbrowser.open(page)

    try:
        run(cfg, ready)
    except KeyboardInterrupt:
        pass
    sys.stderr.write("stopped\n")
    return 0


#: Commands that compose USD stages (their USD warnings go through :func:`_usd_warnings`).
_STAGE_COMMANDS: set[Handler] = {cmd_material, cmd_assign, cmd_validate, cmd_apply, cmd_preview}


def main(argv: Sequence[str] | None = None, memory_cap: int | None = None) -> int:
    _WARNED.clear()  # per run: one process (a test, a host's script) may call main() more than once
    # The command-line process is ours: previews render headless through EGL unless the user chose otherwise.
    # (Library code never writes the environment; API users set this themselves, see README.)
    os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
    parser = build_parser()
    args_in = list(sys.argv[1:] if argv is None else argv)
    for i, a in enumerate(args_in):
        try:
            a.encode("utf-8")
        except UnicodeEncodeError as e:  # bytes the locale could not decode arrive as lone surrogates
            sys.stderr.write(
                f"Error: argument {i + 1} is not valid UTF-8 (byte 0x{ord(a[e.start]) & 0xFF:02x} at character"
                + f" {e.start}); expected UTF-8 text\n"
            )
            return InputError.exit_code
    try:
        args = parser.parse_args(args_in)
    except SystemExit as e:
        return int(e.code or 0)
    if not getattr(args, "func", None):
        parser.print_help(sys.stderr)
        return 2
    try:
        with _python_warnings(bool(getattr(args, "debug", False))):
            with _capped(memory_cap if args.func in _CAPPED else None):
                if args.func in _STAGE_COMMANDS:
                    with _usd_warnings():
                        return int(args.func(args))
                return int(args.func(args))
    except Text2MatError as e:
        if args.debug:
            traceback.print_exc()
        sys.stderr.write(f"Error: {e}\n")
        return e.exit_code
    except KeyboardInterrupt:
        sys.stderr.write("Error: interrupted\n")
        return 130
    except BrokenPipeError:
        return 0
    except Exception as e:  # noqa: BLE001 - the last line of defence: one line, not a traceback
        if args.debug:
            traceback.print_exc()
        sys.stderr.write(f"Error: internal error ({type(e).__name__}: {e}); rerun with --debug and report it\n")
        return 1


#: Data memory (heap and private mappings, ``RLIMIT_DATA``) the ``usd-text2mat`` command may hold while it reads
#: stages: 2 GiB, or ``USD_TEXT2MAT_MEMORY_MB`` (0: no cap). Past it USD's parser fails its allocation and the
#: command ends with one line (exit 4), not the machine's memory.
CLI_MEMORY_BYTES = 2 * 1024**3
_CAPPED: set[Handler] = {cmd_material, cmd_assign, cmd_validate, cmd_apply, cmd_preview, cmd_batch}


def run() -> NoReturn:
    """The ``usd-text2mat`` console script: :func:`main` in a process of its own, whose stage commands run under
    :data:`CLI_MEMORY_BYTES` (the process is ours alone; ``main`` itself, called from a host's Python, caps nothing)."""
    raise SystemExit(main(memory_cap=_memory_cap()))


def _memory_cap() -> int | None:
    raw = os.environ.get("USD_TEXT2MAT_MEMORY_MB", "")
    if not raw.strip():
        return CLI_MEMORY_BYTES
    if not raw.strip().isdigit():
        sys.stderr.write(f"Warning: USD_TEXT2MAT_MEMORY_MB={raw!r} is not a whole number of MiB; using 2048\n")
        return CLI_MEMORY_BYTES
    return int(raw) * 1024**2 or None


@contextlib.contextmanager
def _capped(limit: int | None) -> Iterator[None]:
    """The soft data limit lowered to ``limit`` for one command, restored after."""
    if limit is None:
        yield
        return
    soft, hard = resource.getrlimit(resource.RLIMIT_DATA)
    cap = min(x for x in (limit, soft, hard) if x != resource.RLIM_INFINITY)  # never above the user's own limit
    resource.setrlimit(resource.RLIMIT_DATA, (cap, hard))
    try:
        yield
    finally:
        resource.setrlimit(resource.RLIMIT_DATA, (soft, hard))


if __name__ == "__main__":
    run()
