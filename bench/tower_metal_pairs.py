"""How well a material tower tells a metal from a dielectric of the same colour: for each pair (metal word,
dielectric phrase, colour), the tower's image embedding of a metal render and of a same-coloured dielectric render
is compared with the two text embeddings; a pair is right when each render is nearer its own words.

    .venv/bin/python bench/tower_metal_pairs.py [TOWER_DIR ...]   # default: the shipped tower

The pairs leave out ``tests/training/test_tower.py``'s copper / salmon-paint check, so they can choose among tower seeds
without choosing on that test (docs/learned_model.md). Prints each pair's four similarities and the count right.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from usd_text2mat.text.encode import default_encoder  # noqa: E402
from usd_text2mat.training import tower as tw  # noqa: E402

#: (metal word, dielectric words, linear colour of both renders): physicallybased.info F0 colours for the metals.
PAIRS = (
    ("gold", "yellow paint", (1.0, 0.78, 0.34)),
    ("silver", "white paint", (0.97, 0.96, 0.91)),
    ("brass", "khaki paint", (0.91, 0.78, 0.42)),
    ("steel", "grey paint", (0.56, 0.57, 0.58)),
    ("aluminum", "light grey paint", (0.91, 0.92, 0.92)),
    ("bronze", "tan paint", (0.80, 0.58, 0.45)),
    ("iron", "grey plastic", (0.53, 0.51, 0.49)),
)


def right_pairs(tower: tw.MaterialTower) -> list[tuple[str, bool, np.ndarray]]:
    """(metal word, right?, 2x2 similarities: renders [metal, dielectric] x words [metal, dielectric]) per pair."""
    return tw.metal_pair_similarities(tower, default_encoder(), PAIRS)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("towers", nargs="*", type=Path, help="tower folders (default: the shipped tower)")
    a = ap.parse_args()
    for folder in a.towers or [None]:
        rows = right_pairs(tw.load_tower(folder))
        print(f"{folder or 'shipped tower'}: {sum(r for _, r, _ in rows)} of {len(rows)} pairs right")
        for word, ok, s in rows:
            verdict = "right" if ok else "wrong"
            metal, other = f"{s[0, 0]:+.2f} / {s[0, 1]:+.2f}", f"{s[1, 0]:+.2f} / {s[1, 1]:+.2f}"
            print(f"  {word:9s} {verdict}  metal render {metal}  dielectric render {other}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
