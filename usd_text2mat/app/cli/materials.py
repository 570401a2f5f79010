"""The commands about materials alone: ``predict``, ``material``, ``swatch`` and ``finishes``."""

from __future__ import annotations

import argparse

from ...core.errors import InputError
from .output import emit_json, explain_lines, params_table, warn


def cmd_predict(args: argparse.Namespace) -> int:
    from ...predictors.registry import predict

    preds = predict(args.prompts, predictor=args.predictor, chroma_url=args.chroma_url)
    if args.json:
        emit_json([p.to_json_dict(explain=args.explain) for p in preds])
    else:
        print(params_table(preds))
        if args.explain:
            for p in preds:
                print(f"\n{p.prompt}: {p.source}")
                print("\n".join(explain_lines(p.explain)) if p.explain else "  (no explanation)")
    return 0


def cmd_material(args: argparse.Namespace) -> int:
    from ..material_file import MaterialOptions, material_file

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
        warn(f"validation: {problem}")
    if args.json:
        emit_json(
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


def cmd_swatch(args: argparse.Namespace) -> int:
    from ...predictors.registry import predict
    from ...render.stage_preview import render_swatches
    from ...usd.layers import check_output_path

    png = check_output_path(args.output, exts={".png"})
    preds = predict(args.prompts, predictor=args.predictor, chroma_url=args.chroma_url)
    if not 1 <= args.columns <= 64:
        raise InputError(f"--columns {args.columns}: expected 1..64")
    used = render_swatches(preds, png, columns=args.columns, renderer=args.renderer)
    if args.json:
        emit_json({"output": str(png), "renderer": used, "materials": [p.to_json_dict() for p in preds]})
    else:
        print(f"wrote {png} ({len(preds)} swatches, {used} renderer)")
    return 0


def cmd_finishes(args: argparse.Namespace) -> int:
    from ...materials.finishes import FINISHES

    if args.markdown:
        print("| finish | synonyms | edits | why |\n|---|---|---|---|")
        for f in FINISHES:
            edits = "; ".join(f"`{k}` " + ", ".join(str(op) for op in ops) for k, ops in f.edits.items())
            print(f"| {f.word} | {', '.join(f.synonyms)} | {edits} | {f.why} |")
    elif args.json:
        emit_json(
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
