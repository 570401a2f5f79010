"""The physics linter over a grid of everyday prompts: how many looks break which rule.

    .venv/bin/python bench/physics_grid.py            # 5,000 prompts (finish x colour x noun), seed 0
    .venv/bin/python bench/physics_grid.py --n 500 --predictor retrieval

Prints findings per rule and severity, and example prompts for each (docs/physics.md quotes a run).
"""

from __future__ import annotations

import argparse
import collections
import random
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from usd_text2mat.materials import knowledge  # noqa: E402
from usd_text2mat.materials.finishes import FINISHES  # noqa: E402
from usd_text2mat.predictors.registry import predict  # noqa: E402
from usd_text2mat.usd.plausibility import check_surface, surface_values  # noqa: E402


def grid(n: int, seed: int) -> list[str]:
    rng = random.Random(seed)
    adjs = [f.word for f in FINISHES]
    cols = [c for c in knowledge.colors() if " " not in c]
    nouns = sorted({e.name for e in knowledge.index_entries()})
    out: set[str] = set()
    while len(out) < n:
        out.add(f"{rng.choice(adjs)} {rng.choice(cols)} {rng.choice(nouns)}")
    return sorted(out)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, default=5000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--predictor", default=None)
    a = ap.parse_args()
    prompts = grid(a.n, a.seed)
    counts: collections.Counter[tuple[str, str]] = collections.Counter()
    looks_with: collections.Counter[str] = collections.Counter()
    examples: dict[str, list[str]] = collections.defaultdict(list)
    for p in predict(prompts, predictor=a.predictor):
        sev = set()
        for f in check_surface(surface_values(p.params), 1.0, p.name):
            counts[(f.severity, f.rule)] += 1
            sev.add(f.severity)
            if len(examples[f.rule]) < 4:
                examples[f.rule].append(p.prompt)
        for s in sev:
            looks_with[s] += 1
    bad, check = looks_with["implausible"], looks_with["check"]
    print(f"{len(prompts)} prompts; looks with an implausible value: {bad}; with a value to check: {check}")
    print("\n| severity | rule | findings | examples |\n|---|---|---|---|")
    for (sev, rule), n in counts.most_common():
        print(f"| {sev} | {rule} | {n} | {'; '.join(examples[rule])} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
