"""Why the paper configuration underperforms: train variants of it and score them on the *validation* words
(and one variant of ``default``: with the material tower).

    .venv/bin/python bench/ablate_paper.py [--scale 1.0] [--seed 0] [--only NAME ...] [-o ablations.json]

Each variant changes one thing of ``CONFIGS["paper"]`` (see VARIANTS). The validation metal AUC (chance that a
metal ranks above a dielectric on predicted metalness; 0.5 is chance), roughness Spearman and the mean absolute
error of the 8 learned values on held-out nouns are printed as a Markdown table, with retrieval alongside.
Every choice is made on validation; the test words are never scored here.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

from usd_text2mat.training.evaluate import evaluate
from usd_text2mat.training.train import CONFIGS, train

PAPER = CONFIGS["paper"]
DEFAULT = CONFIGS["default"]
VARIANTS = {
    "paper": PAPER,
    "per-run regression CNN under the sky (before the tower)": replace(PAPER, name="paper-regression", tower=False),
    "no image terms": replace(PAPER, name="paper-noimg", image_weight=0.0, sim_weight=0.0),
    "only image terms": replace(PAPER, name="paper-imgonly", param_weight=0.0, text_weight=0.0),
    "lr 2e-3 cosine": replace(PAPER, name="paper-lr", lr=2e-3, lr_schedule="cosine"),
    "param loss x4": replace(PAPER, name="paper-p4", param_weight=4.0),
    "no annotated random renders": replace(PAPER, name="paper-norand", random_weight=0.0),
    "retrieved base as input + residual": replace(PAPER, name="paper-features", input="features", residual=True),
    "lr 2e-3 + param x4 + 3000 steps": replace(
        PAPER, name="paper-all", lr=2e-3, lr_schedule="cosine", param_weight=4.0, semi_steps=3000, unsup_steps=300
    ),
    "no similarity term": replace(PAPER, name="paper-nosim", sim_weight=0.0),
    "no image-embedding term": replace(PAPER, name="paper-noimgemb", image_weight=0.0),
    "no unsupervised phase": replace(PAPER, name="paper-nounsup", unsup_steps=0),
    "embedding noise 0.03": replace(PAPER, name="paper-noise03", embed_noise=0.03),
    "embedding noise 0.1": replace(PAPER, name="paper-noise10", embed_noise=0.1),
    # not a paper variant: whether the material tower helps our configuration (issue 24)
    "default with the material tower": replace(DEFAULT, name="default-tower", tower=True),
}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scale", type=float, default=1.0)
    ap.add_argument("--seed", type=int, default=0, help="training seed of every variant (the shipped models: 2)")
    ap.add_argument("--only", nargs="*", default=[])
    ap.add_argument("-o", "--output")
    a = ap.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        dirs = {}
        for name, cfg in VARIANTS.items():
            if a.only and name not in a.only:
                continue
            t0 = time.perf_counter()
            out = Path(tmp) / cfg.name
            train(out, cfg, seed=a.seed, scale=a.scale, progress=False)
            dirs[name] = str(out)
            print(f"[ablate] trained {name!r} in {time.perf_counter() - t0:.0f} s", file=sys.stderr, flush=True)
        report = evaluate(models=list(dirs.values()), part="validation")
        by_dir = {f"learned:{d}": n for n, d in dirs.items()}
        for key, res in report.predictors.items():
            r = res["heldout_nouns"]
            rows.append((by_dir.get(key, key), r.metal_auc, r.roughness_spearman, r.mae_learned_mean,
                         res["heldout_adjectives"].mae_learned_mean, res["all"].mae_learned_mean))  # fmt: skip
    lines = [
        "| variant (validation) | metal AUC | roughness Spearman | nouns MAE | adjectives MAE | mean MAE, all |",
        "|---|---|---|---|---|---|",
    ]
    lines += [f"| {n} | {m:.3f} | {s:.3f} | {e:.3f} | {j:.3f} | {a:.4f} |" for n, m, s, e, j, a in rows]
    print("\n".join(lines))
    if a.output:
        Path(a.output).write_text(json.dumps(rows, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
