"""Score a names table (issue 31): the kind and colour each material name comes out with, learned vs retrieval.

    .venv/bin/python bench/names_table.py tests/data/names_blind.tsv --part validation   # any time
    .venv/bin/python bench/names_table.py tests/data/names_blind.tsv --part test         # once, at the end

Each row is a name as a user types it with what a person expects (written blind: see the table's header): its
kind - ``metal`` (metalness >= 0.5), ``transparent`` (``MaterialParams.is_see_through``: transmission >= 0.5
through a surface smoother than roughness 0.3 - every table's "you see through it", its frosted glass opaque),
else ``opaque`` - and, where it names one, a representative sRGB colour. A prediction's colour is its
transmission colour when it is transparent and has one, else its base colour (a metal's F0 tint), both linear
Rec.709; colours are compared as CIEDE2000 between CIELAB (D65) values. Reports kind accuracy, the median and
mean ΔE2000 over rows with a colour, per predictor, and the rows each predictor got wrong.
"""

from __future__ import annotations

import argparse
import csv
import statistics
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from usd_text2mat import predict  # noqa: E402
from usd_text2mat.core.params import KIND_THRESHOLD, MaterialParams  # noqa: E402
from usd_text2mat.materials.colour import linear_to_lab  # noqa: E402
from usd_text2mat.training.evaluate import ciede2000  # noqa: E402


@dataclass(frozen=True)
class Row:
    name: str
    kind: str
    srgb: tuple[float, float, float] | None
    part: str


def read(path: Path, part: str) -> list[Row]:
    with path.open(encoding="utf-8", newline="") as fh:
        lines = [ln for ln in fh if not ln.startswith("#")]
    out = []
    for r in csv.DictReader(lines, delimiter="\t"):
        if r["part"] != part:
            continue
        h = r["srgb"].lstrip("#")
        rgb = tuple(int(h[i : i + 2], 16) / 255 for i in (0, 2, 4)) if h and h != "-" else None
        out.append(Row(r["name"], r["kind"], rgb, r["part"]))  # type: ignore[arg-type]
    return out


def _linear(srgb: tuple[float, float, float]) -> np.ndarray:
    c = np.asarray(srgb, np.float64)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def kind_of(p: MaterialParams) -> str:
    if p.base_metalness >= KIND_THRESHOLD:
        return "metal"
    return "transparent" if p.is_see_through else "opaque"


def colour_of(p: MaterialParams) -> np.ndarray:
    """The colour that shows: a transparent material's transmission colour (when it has one), else its base
    colour seen through its coat - a coat tints what lies below it by ``coat_color``, weighted by ``coat_weight``
    (as :mod:`usd_text2mat.render.ball` draws it: an anodised or tinted-lacquer colour lives in the coat)."""
    if kind_of(p) == "transparent" and p.transmission_color is not None:
        return np.asarray(p.transmission_color, np.float64)
    base = np.asarray(p.base_color, np.float64)
    if p.coat_color is None:
        return base
    tint = np.asarray(p.coat_color, np.float64)
    return base * (1.0 - p.coat_weight + p.coat_weight * tint)


def score(rows: list[Row], predictor: str) -> tuple[float, float, float, list[str]]:
    preds = predict([r.name for r in rows], predictor=predictor)
    right = 0
    des: list[float] = []
    wrong: list[str] = []
    for r, pr in zip(rows, preds, strict=True):
        k = kind_of(pr.params)
        right += k == r.kind
        de = None
        if r.srgb is not None:
            de = float(ciede2000(linear_to_lab(colour_of(pr.params))[None], linear_to_lab(_linear(r.srgb))[None])[0])
            des.append(de)
        if k != r.kind or (de is not None and de > 20):
            shown = "" if de is None else f", dE {de:.1f}"
            wrong.append(f"{r.name!r}: {k} (expected {r.kind}){shown}")
    med = statistics.median(des) if des else float("nan")
    mean = statistics.fmean(des) if des else float("nan")
    return right / len(rows), med, mean, wrong


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("table", type=Path)
    ap.add_argument("--part", choices=["validation", "test"], default="validation")
    ap.add_argument("--misses", action="store_true", help="list every row a predictor got wrong (kind, or dE > 20)")
    a = ap.parse_args()
    rows = read(a.table, a.part)
    with_colour = sum(r.srgb is not None for r in rows)
    print(f"{a.table} ({a.part}): {len(rows)} names, {with_colour} with a colour")
    print("| predictor | kind accuracy | median dE2000 | mean dE2000 |\n|---|---|---|---|")
    results = {name: score(rows, name) for name in ("learned", "retrieval")}
    for name, (acc, med, mean, _) in results.items():
        print(f"| {name} | {acc:.3f} | {med:.1f} | {mean:.1f} |")
    if a.misses:
        for name, (*_, wrong) in results.items():
            print(f"\n{name}: {len(wrong)} rows wrong in kind or off by more than dE 20")
            for w in wrong:
                print("  ", w)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
