"""Variants of the material image tower, each trained in full and scored on the *validation* materials.

    .venv/bin/python bench/tower_variants.py [--only NAME ...] [--seed 0]

Each variant changes one thing of ``TowerConfig()`` (the shipped configuration). Printed as a Markdown table:
zero-shot top-1 / top-5 among the validation names, the metalness probe's AUC and the roughness probe's Spearman
(``tower.score_tower``). Every choice is made on validation; the test materials are never scored here.
About 70 s per variant on two cores.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

from usd_text2mat.training.tower import TowerConfig, train_tower

BASE = TowerConfig()
VARIANTS = {
    "shipped": BASE,
    "no linear text head (frozen MiniLM as it is)": replace(BASE, text_head=False),
    "48 x 48 renders": replace(BASE, size=48),
    "weight decay 0.2": replace(BASE, weight_decay=0.2),
    "300 steps": replace(BASE, steps=300),
    "1,500 steps": replace(BASE, steps=1500),
    "identical parameters masked as positives": replace(BASE, mask_same_params=True),
    "composed prompts only (no lexicon or colour names)": replace(BASE, extra_pairs=False),
}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--only", nargs="*", default=[])
    a = ap.parse_args()
    lines = [
        "| tower variant (validation) | names | top-1 | top-5 | metal probe AUC | roughness probe Spearman |",
        "|---|---|---|---|---|---|",
    ]
    with tempfile.TemporaryDirectory() as tmp:
        for name, cfg in VARIANTS.items():
            if a.only and name not in a.only:
                continue
            t0 = time.perf_counter()
            s = train_tower(Path(tmp) / str(len(lines)), cfg, seed=a.seed, progress=False).validation
            print(f"[tower] {name!r}: {time.perf_counter() - t0:.0f} s", file=sys.stderr, flush=True)
            probes = f"{s.metal_auc:.3f} | {s.roughness_spearman:.3f}"
            lines.append(f"| {name} | {s.n_names} | {s.top1:.3f} | {s.top5:.3f} | {probes} |")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
