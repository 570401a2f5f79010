"""Everyday prompts against what a shading reference says they must show (issue 14's 60-prompt table), as a
measurement: which expectations today's looks meet. Not a test yet - the lobes several rows need (subsurface
colour, tinted transmission, coat over metal) are not in MaterialParams.

    .venv/bin/python bench/everyday_table.py [--predictor retrieval]

Every row must also be clean by the plausibility linter (no implausible value).
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from usd_text2mat.params import MaterialParams  # noqa: E402
from usd_text2mat.physics import check_surface, surface_values  # noqa: E402
from usd_text2mat.registry import predict  # noqa: E402

Check = Callable[[MaterialParams], bool]


def lum(p: MaterialParams) -> float:
    r, g, b = p.base_color
    return 0.2126 * r + 0.7152 * g + 0.0722 * b


def scatters(p: MaterialParams) -> bool:  # skin, wax, milk, jade, marble, soap, leaves
    return p.subsurface_weight >= 0.5 and p.base_metalness < 0.5


def coated(p: MaterialParams) -> bool:  # car paint, lacquer, varnish, glaze, wet surfaces
    return p.coat_weight >= 0.5


def tinted_medium(p: MaterialParams) -> bool:  # syrups, wine, bottle glass, amber
    r, g, b = p.base_color
    return p.transmission_weight >= 0.5 and max(r, g, b) - min(r, g, b) >= 0.1 and lum(p) >= 0.02


def neutral_bright_metal(p: MaterialParams) -> bool:
    r, g, b = p.base_color
    return p.base_metalness >= 0.9 and lum(p) >= 0.5 and max(r, g, b) - min(r, g, b) <= 0.1


def green_patina(p: MaterialParams) -> bool:  # a rough green-blue mineral layer, not shiny brown metal
    r, g, b = p.base_color
    return p.base_metalness < 0.5 and g > r and p.specular_roughness >= 0.4


def not_black_metal(p: MaterialParams) -> bool:
    return p.base_metalness < 0.5 or lum(p) >= 0.3


def plastic(p: MaterialParams) -> bool:
    return p.base_metalness < 0.5 and p.transmission_weight < 0.5 and 0.015 <= lum(p) <= 0.95


ROWS: list[tuple[str, str, Check]] = [
    *((s, "scatters (subsurface)", scatters) for s in (
        "skin", "pale skin", "dark skin", "candle wax", "beeswax", "milk", "jade", "white marble", "soap",
        "green leaf", "cheddar cheese", "grape")),
    *((s, "coat", coated) for s in (
        "red car paint", "metallic blue car paint", "glossy car paint", "lacquered wood", "varnished oak",
        "glazed ceramic", "wet asphalt", "piano black lacquer")),
    *((s, "tinted medium", tinted_medium) for s in (
        "maple syrup", "honey", "red wine", "green bottle glass", "amber", "cola", "olive oil", "beer",
        "brown bottle glass", "ruby")),
    *((s, "neutral bright metal", neutral_bright_metal) for s in (
        "polished chrome", "stainless steel", "aluminium", "silver", "brushed steel", "nickel", "chrome")),
    *((s, "rough green patina", green_patina) for s in (
        "copper patina", "verdigris", "oxidized copper roof", "bronze patina", "weathered copper")),
    *((s, "not a black metal", not_black_metal) for s in (
        "black cast iron", "dark bronze", "gunmetal", "blackened steel", "black chrome", "dark iron")),
    *((s, "plausible plastic or paint", plastic) for s in (
        "white plastic", "black plastic", "red plastic", "blue plastic", "yellow plastic", "green plastic",
        "black rubber", "white paint", "matte black paint", "orange plastic", "pink plastic", "grey plastic")),
]  # fmt: skip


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
