"""The commands about the learned models: ``train`` and ``eval`` (torch only where they need it)."""

from __future__ import annotations

import argparse
import json
from dataclasses import asdict
from pathlib import Path
from typing import Any

from ...core.errors import InputError
from ...core.files import atomic_write_bytes, check_output_dir
from .output import emit_json


def _need_torch(what: str) -> None:
    import importlib.util

    if importlib.util.find_spec("torch") is None:
        raise InputError(f"{what} needs torch: pip install torch==2.13.0 'usd_text2mat[train]'")


def cmd_train(args: argparse.Namespace) -> int:
    _need_torch("train")
    from ...text.encode import get_encoder

    out = check_output_dir(args.output)
    encoder = get_encoder(args.encoder) if args.encoder else None
    if args.config == "tower":
        return _train_tower(args, out, encoder)
    from ...training.train import train

    model = train(out, config=args.config, seed=args.seed, scale=args.scale, encoder=encoder, progress=not args.json)
    cfg = model.config
    if args.json:
        emit_json({"output": str(out), "config": cfg})
    else:
        print(
            f"wrote {out}/model.safetensors and config.json ({cfg['name']}, seed {cfg['seed']}, "
            + f"{cfg['n_prompts']} prompts, data {cfg['data_hash']}, {cfg['train_seconds']} s)"
        )
    return 0


def _num(x: float | None) -> str:
    return "-" if x is None else f"{x:.3f}"


def _train_tower(args: argparse.Namespace, out: Path, encoder: Any) -> int:
    from ...training.tower import CONFIG, WEIGHTS, train_tower

    run = train_tower(out, seed=args.seed, scale=args.scale, encoder=encoder, progress=not args.json)
    if args.json:
        emit_json({"output": str(out), "config": run.provenance})
    else:
        v = run.validation
        print(
            f"wrote {out}/{WEIGHTS} and {CONFIG} (seed {run.seed}, {run.n_pairs} pairs, "
            + f"{run.train_seconds} s); validation: zero-shot top-1 {v.top1:.3f}, top-5 {v.top5:.3f} "
            + f"of {v.n_names} names, metal probe AUC {_num(v.metal_auc)}, roughness probe "
            + f"Spearman {_num(v.roughness_spearman)}"
        )
    return 0


def cmd_eval(args: argparse.Namespace) -> int:
    if args.tower:
        return _eval_tower(args)
    from ...training import wording
    from ...training.evaluate import evaluate, per_value_table, summary_table

    report = evaluate(models=args.models, part=args.part)
    words = wording.report(models=args.models, part=args.part)
    doc = report.to_json_dict()
    doc["wording"] = {name: {c: s.to_json_dict() for c, s in r.items()} for name, r in words.items()}
    if args.output:
        from ...usd.layers import check_output_path

        atomic_write_bytes(
            check_output_path(args.output, exts={".json"}),
            (json.dumps(doc, indent=2, sort_keys=True) + "\n").encode(),
        )
    if args.json:
        emit_json(doc)
    else:
        print(f"{args.part} words\n")
        print(summary_table(report))
        print("\nper value, every prompt of the part (MAE):\n")
        print(per_value_table(report))
        print(f"\nwording set ({args.part} part): identity-flip rate / share of checks held, per modifier class\n")
        print(wording.table(words))
        print(
            "\nMAE = mean absolute error of the 8 learned values; metal AUC = chance a metal ranks above a dielectric"
            + " on predicted metalness (0.5 = chance); dE00 = CIEDE2000. Full numbers: --json."
        )
    return 0


def _eval_tower(args: argparse.Namespace) -> int:
    _need_torch("eval --tower")
    from ...training.tower import load_tower, score_tower

    scores = score_tower(load_tower(None if args.tower == "shipped" else args.tower), args.part)
    if args.output:
        from ...usd.layers import check_output_path

        doc = json.dumps(asdict(scores), indent=2, sort_keys=True) + "\n"
        atomic_write_bytes(check_output_path(args.output, exts={".json"}), doc.encode())
    if args.json:
        emit_json(asdict(scores))
    else:
        print(
            f"material tower, {scores.part} materials ({scores.n_names} names): zero-shot top-1 {scores.top1:.3f}, "
            + f"top-5 {scores.top5:.3f}; metal probe AUC {scores.metal_auc:.3f}; roughness probe Spearman "
            + f"{scores.roughness_spearman:.3f}"
        )
    return 0
