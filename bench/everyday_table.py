"""Everyday prompts against what a shading reference says they must show (issue 14's 60-prompt table,
``tests/usd/everyday.py``; ``tests/usd/test_plausibility_everyday.py`` holds each predictor to >= 95 %): prints
the table and every miss.

    .venv/bin/python bench/everyday_table.py [--predictor retrieval]

Every row must also be clean by the plausibility linter (no implausible value).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from tests.usd.everyday import ROWS  # noqa: E402
from usd_text2mat.predictors.registry import predict  # noqa: E402
from usd_text2mat.usd.plausibility import check_surface, surface_values  # noqa: E402


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--predictor", default=None)
    a = ap.parse_args()
    preds = {p.prompt: p.params for p in predict([r[0] for r in ROWS], predictor=a.predictor)}
    by_kind: dict[str, list[int]] = {}
    misses = []
    for prompt, kind, check in ROWS:
        p = preds[prompt]
        clean = not [f for f in check_surface(surface_values(p)) if f.severity == "implausible"]
        ok = check(p) and clean
        by_kind.setdefault(kind, [0, 0])[0] += ok
        by_kind[kind][1] += 1
        if not ok:
            misses.append(f"{prompt} ({kind}{'' if clean else '; implausible'})")
    total = sum(k[0] for k in by_kind.values())
    print(f"{total} of {len(ROWS)} rows hold ({100 * total / len(ROWS):.0f} %)\n")
    print("| expectation | rows | hold |\n|---|---|---|")
    for kind, (ok, n) in by_kind.items():
        print(f"| {kind} | {n} | {ok} |")
    print("\nmisses: " + "; ".join(misses))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
