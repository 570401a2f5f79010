"""The wording set: how a predictor reads material names as people write them (issue 21).

``knowledge/data/wording_set.tsv`` (generated once by ``bench/wording_set.py`` and committed before the work it
scores) holds prompts built from material names x modifier classes - ``bare``, ``neutral`` (grades, alloy
numbers, brands, quantities, articles, containers), ``colour_first`` (a colour or another material first in a
material's own name: "pink gold", "lime mortar", "ivory black paint"), ``form`` (leaf, foil, plated, veneer),
``condition`` (wet, rusty, tarnished, scratched...) and ``finish`` - each with the identity a shading reference
gives (metal / dielectric / transparent) and checks. It is split by material into ``validation`` (every choice
is made on it) and ``test`` (reported once).

:func:`score` returns, per modifier class, the identity-flip rate (the share of prompts whose predicted identity
is not the expected one) and the check rate (the share of checks held). Checks (:data:`CHECKS`):

* ``id=KIND`` - metal: metalness >= 0.5; transparent: transmission >= 0.5; dielectric: neither;
* ``ior<=2.0`` - a dielectric that is no high-index medium keeps a dielectric's IOR;
* ``lum<=X`` / ``lum>=X`` - base colour luminance (linear); ``chroma<=X`` - CIELAB chroma of the body colour;
* ``hue=NAME`` - CIELAB hue angle of the body colour in that family, chroma >= 10;
* ``red>=blue`` - a warm colour (gold, copper, rose alloys);
* ``rough<=X`` / ``rough>=X``; ``glossy`` - roughness <= 0.3 or a smooth coat;
* ``rough<=bare`` / ``rough>=bare`` / ``lum<=bare`` - against the same predictor on the material's bare name;
* ``same_as_bare`` - identity as the bare name's, metalness and transmission within 0.1, roughness within 0.15.

The body colour is the transmission colour of a transparent prediction, else the base colour.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import cache
from typing import Any

import numpy as np

from ..core.params import MaterialParams
from ..materials import knowledge
from ..materials.colour import linear_to_lab, luminance
from ..predictors.learned import LearnedPredictor
from ..predictors.retrieval import Predictor, RetrievalPredictor
from ..text.encode import default_encoder

__all__ = ["CLASSES", "ClassScore", "WordingRow", "identity", "report", "rows", "score", "table"]

CLASSES = ("bare", "neutral", "colour_first", "form", "condition", "finish")
#: CIELAB hue-angle ranges (degrees) of the colour families the checks name.
HUES = {
    "red": ((0.0, 50.0), (330.0, 360.0)),
    "orange": ((35.0, 80.0),),
    "yellow": ((65.0, 110.0),),
    "green": ((100.0, 190.0),),
    "blue": ((190.0, 310.0),),
}
TOLERANCE = 0.02  # for comparisons against the bare name


@dataclass(frozen=True, slots=True)
class WordingRow:
    prompt: str
    cls: str
    material: str
    identity: str
    checks: tuple[str, ...]
    part: str


@dataclass(frozen=True, slots=True)
class ClassScore:
    """One modifier class on one part: prompts, identity flips, checks held of checks, and each failure."""

    cls: str
    n: int
    flips: int
    checks: int
    held: int
    failures: tuple[str, ...]

    @property
    def flip_rate(self) -> float:
        return self.flips / self.n if self.n else 0.0

    @property
    def check_rate(self) -> float:
        return self.held / self.checks if self.checks else 1.0

    def to_json_dict(self) -> dict[str, Any]:
        """The JSON ``eval --json`` writes under ``wording``: n, flips, flip_rate, checks, check_rate, failures."""
        return {
            "n": self.n,
            "flips": self.flips,
            "flip_rate": round(self.flip_rate, 4),
            "checks": self.checks,
            "check_rate": round(self.check_rate, 4),
            "failures": list(self.failures),
        }


@cache
def rows() -> tuple[WordingRow, ...]:
    with knowledge.data_path("wording_set.tsv").open(encoding="utf-8", newline="") as fh:
        lines = [ln for ln in fh if not ln.startswith("# ")]  # "#1 oak" is a prompt, not a comment
    return tuple(
        WordingRow(r["prompt"], r["class"], r["material"], r["identity"], tuple(r["checks"].split(";")), r["part"])
        for r in csv.DictReader(lines, delimiter="\t")
    )


def identity(p: MaterialParams) -> str:
    return p.kind


def _body(p: MaterialParams) -> tuple[float, float, float]:
    return p.resolved_transmission_color if identity(p) == "transparent" else p.base_color


def _lch(p: MaterialParams) -> tuple[float, float]:
    lab = linear_to_lab(np.array([_body(p)]))[0]
    return math.hypot(lab[1], lab[2]), math.degrees(math.atan2(lab[2], lab[1])) % 360


def _check(check: str, p: MaterialParams, bare: MaterialParams | None) -> bool | None:
    """Whether ``p`` holds ``check``; None when it cannot be judged (no bare prediction)."""
    name, op, arg = _split(check)
    if name == "id":
        return identity(p) == arg
    if name == "glossy":
        return p.specular_roughness <= 0.3 or (p.coat_weight >= 0.5 and p.coat_roughness <= 0.3)
    if name == "red>=blue":
        return p.base_color[0] >= p.base_color[2]
    if name == "hue":
        chroma, h = _lch(p)
        return chroma >= 10 and any(lo <= h <= hi for lo, hi in HUES[arg])
    if name == "same_as_bare":
        if bare is None:
            return None
        return (
            identity(p) == identity(bare)
            and abs(p.base_metalness - bare.base_metalness) <= 0.1
            and abs(p.transmission_weight - bare.transmission_weight) <= 0.1
            and abs(p.specular_roughness - bare.specular_roughness) <= 0.15
        )
    value = {
        "ior": p.specular_ior,
        "lum": luminance(p.base_color),
        "chroma": _lch(p)[0],
        "rough": p.specular_roughness,
    }[name]
    if arg == "bare":
        if bare is None:
            return None
        ref = {"lum": luminance(bare.base_color), "rough": bare.specular_roughness}[name]
        return value <= ref + TOLERANCE if op == "<=" else value >= ref - TOLERANCE
    limit = float(arg)
    return value <= limit if op == "<=" else value >= limit


def _split(check: str) -> tuple[str, str, str]:
    for op in ("<=", ">=", "="):
        if op in check and check != "red>=blue":
            name, _, arg = check.partition(op)
            return name, op, arg
    return check, "", ""


def score(predictor: Predictor | Callable[[list[str]], list[MaterialParams]], part: str) -> dict[str, ClassScore]:
    """Identity flips and checks per modifier class on one part, plus ``all``."""
    chosen = [r for r in rows() if r.part == part]
    bare_prompt = {r.material: r.prompt for r in rows() if r.cls == "bare"}
    prompts = list(dict.fromkeys([r.prompt for r in chosen] + list(bare_prompt.values())))
    if callable(predictor) and not hasattr(predictor, "predict"):
        params = predictor(prompts)
    else:
        params = [o.params for o in predictor.predict(prompts)]  # type: ignore[union-attr]
    got = dict(zip(prompts, params, strict=True))
    out: dict[str, ClassScore] = {}
    for cls in (*CLASSES, "all"):
        mine = [r for r in chosen if cls in ("all", r.cls)]
        flips = checks = held = 0
        failures: list[str] = []
        for r in mine:
            p = got[r.prompt]
            bare = got.get(bare_prompt.get(r.material, ""))
            if identity(p) != r.identity:
                flips += 1
            for c in r.checks:
                ok = _check(c, p, bare)
                if ok is None:
                    continue
                checks += 1
                held += ok
                if not ok:
                    failures.append(f"{r.prompt}: {c}")
        out[cls] = ClassScore(cls, len(mine), flips, checks, held, tuple(failures))
    return out


def report(models: Sequence[str] = ("paper", "default"), part: str = "validation") -> dict[str, dict[str, ClassScore]]:
    """:func:`score` of retrieval and each learned model (full knowledge: the predictors as shipped): predictor
    -> modifier class -> its score."""

    encoder = default_encoder()
    predictors: dict[str, Predictor] = {"retrieval": RetrievalPredictor(encoder)}
    for m in models:
        predictors[f"learned:{m}"] = LearnedPredictor(m, encoder)
    return {name: score(pred, part) for name, pred in predictors.items()}


def table(rep: dict[str, dict[str, ClassScore]]) -> str:
    """Markdown: identity-flip rate and checks held per modifier class, one row per predictor."""
    classes = (*CLASSES, "all")
    head = "| predictor | " + " | ".join(f"{c} flips / checks" for c in classes) + " |"
    lines = [head, "|---" * (len(classes) + 1) + "|"]
    for name, r in rep.items():
        cells = [f"{r[c].flip_rate:.3f} / {r[c].check_rate:.3f}" for c in classes]
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    n = next(iter(rep.values()))
    lines.append("| prompts | " + " | ".join(str(n[c].n) for c in classes) + " |")
    return "\n".join(lines)
