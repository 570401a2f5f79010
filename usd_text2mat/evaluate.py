"""Held-out evaluation of predictors: the numbers behind ``usd-text2mat eval`` and ``docs/learned_model.md``.

Every predictor is evaluated with the same restricted knowledge: a Chroma database holding only the
training nouns, and only the training adjective forms in the finish table, so no held-out word reaches
any predictor through a lookup. Targets are built by the documented rules (:mod:`usd_text2mat.dataset`).

Metrics per evaluation set: per-parameter MAE, metal/dielectric accuracy, base-colour CIEDE2000, render-space
error (mean absolute sRGB difference of 64x64 material-ball renders), and adjective-direction accuracy on
held-out nouns (for each direction test and noun where the target rule moves the value by more than
``DIRECTION_MIN_DELTA``, does the prediction move the same way?).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from . import dataset, knowledge
from .encode import TextEncoder, default_encoder
from .params import LEARNED_FIELDS, MaterialParams
from .predictors import Predictor, RetrievalPredictor

__all__ = ["ciede2000", "evaluate", "linear_to_lab"]

DIRECTION_MIN_DELTA = 0.02
REPORTED_FIELDS = LEARNED_FIELDS + ("transmission_weight", "specular_ior")


def linear_to_lab(rgb: np.ndarray) -> np.ndarray:
    """Linear Rec.709 RGB ``(n, 3)`` -> CIE L*a*b* (D65)."""
    m = np.array([[0.4124, 0.3576, 0.1805], [0.2126, 0.7152, 0.0722], [0.0193, 0.1192, 0.9505]])
    xyz = np.asarray(rgb, float) @ m.T / np.array([0.95047, 1.0, 1.08883])
    f = np.where(xyz > (6 / 29) ** 3, np.cbrt(xyz), xyz / (3 * (6 / 29) ** 2) + 4 / 29)
    return np.stack([116 * f[:, 1] - 16, 500 * (f[:, 0] - f[:, 1]), 200 * (f[:, 1] - f[:, 2])], 1)


def ciede2000(lab1: np.ndarray, lab2: np.ndarray) -> np.ndarray:
    """CIEDE2000 colour difference between rows of two L*a*b* arrays (Sharma et al. 2005)."""
    L1, a1, b1 = lab1.T
    L2, a2, b2 = lab2.T
    c_bar = (np.hypot(a1, b1) + np.hypot(a2, b2)) / 2
    g = 0.5 * (1 - np.sqrt(c_bar**7 / (c_bar**7 + 25.0**7)))
    a1p, a2p = (1 + g) * a1, (1 + g) * a2
    c1p, c2p = np.hypot(a1p, b1), np.hypot(a2p, b2)
    h1p = np.degrees(np.arctan2(b1, a1p)) % 360
    h2p = np.degrees(np.arctan2(b2, a2p)) % 360
    dLp = L2 - L1
    dCp = c2p - c1p
    dh = h2p - h1p
    dh = np.where(c1p * c2p == 0, 0, np.where(dh > 180, dh - 360, np.where(dh < -180, dh + 360, dh)))
    dHp = 2 * np.sqrt(c1p * c2p) * np.sin(np.radians(dh / 2))
    Lbp = (L1 + L2) / 2
    Cbp = (c1p + c2p) / 2
    hsum = h1p + h2p
    hbp = np.where(
        c1p * c2p == 0,
        hsum,
        np.where(np.abs(h1p - h2p) <= 180, hsum / 2, np.where(hsum < 360, (hsum + 360) / 2, (hsum - 360) / 2)),
    )
    t = (
        1
        - 0.17 * np.cos(np.radians(hbp - 30))
        + 0.24 * np.cos(np.radians(2 * hbp))
        + 0.32 * np.cos(np.radians(3 * hbp + 6))
        - 0.20 * np.cos(np.radians(4 * hbp - 63))
    )
    d_theta = 30 * np.exp(-(((hbp - 275) / 25) ** 2))
    rc = 2 * np.sqrt(Cbp**7 / (Cbp**7 + 25.0**7))
    sl = 1 + 0.015 * (Lbp - 50) ** 2 / np.sqrt(20 + (Lbp - 50) ** 2)
    sc = 1 + 0.045 * Cbp
    sh = 1 + 0.015 * Cbp * t
    rt = -np.sin(np.radians(2 * d_theta)) * rc
    return np.sqrt((dLp / sl) ** 2 + (dCp / sc) ** 2 + (dHp / sh) ** 2 + rt * (dCp / sc) * (dHp / sh))


def _lum(p: MaterialParams) -> float:
    c = p.base_color
    return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]


def _value(p: MaterialParams, name: str) -> float:
    return _lum(p) if name == "luminance" else float(getattr(p, name))


def _render_error(pred: Sequence[MaterialParams], target: Sequence[MaterialParams]) -> float | None:
    try:
        import torch

        from .render import params_tensor, render
    except ImportError:
        return None
    with torch.no_grad():
        a = render(params_tensor(pred), 64)
        b = render(params_tensor(target), 64)
    return float((a - b).abs().mean())


def set_metrics(pred: Sequence[MaterialParams], target: Sequence[MaterialParams]) -> dict[str, Any]:
    """Metrics of predictions against targets (see module doc)."""
    out: dict[str, Any] = {"n": len(pred)}
    out["mae"] = {
        f: round(float(np.mean([abs(getattr(p, f) - getattr(t, f)) for p, t in zip(pred, target, strict=True)])), 4)
        for f in REPORTED_FIELDS
    }
    out["mae_learned_mean"] = round(float(np.mean([out["mae"][f] for f in LEARNED_FIELDS])), 4)
    out["metal_accuracy"] = round(
        float(
            np.mean([(p.base_metalness > 0.5) == (t.base_metalness > 0.5) for p, t in zip(pred, target, strict=True)])
        ),
        4,
    )
    de = ciede2000(
        linear_to_lab(np.array([p.base_color for p in pred])), linear_to_lab(np.array([t.base_color for t in target]))
    )
    out["color_ciede2000"] = round(float(np.mean(de)), 3)
    err = _render_error(pred, target)
    out["render_l1"] = None if err is None else round(err, 4)
    return out


def direction_accuracy(
    predictor: Predictor, nouns: Sequence[str], entries: dict[str, knowledge.MaterialEntry]
) -> dict[str, Any]:
    """Adjective-direction accuracy over ``nouns`` (module doc)."""
    from .finishes import apply_finishes, finish_for

    cases = dataset.direction_prompts(nouns)
    fields = {name: f for name, _, _, f in dataset.DIRECTION_TESTS}

    def target(prompt: str, noun: str) -> MaterialParams:
        words = prompt.split()[:-1] if prompt != noun else []
        fins = [f for w in words if (f := finish_for(w)) is not None]
        return apply_finishes(entries[noun].params, fins)

    prompts = sorted({p for _, _, hi, lo in cases for p in (hi, lo)})
    preds = {p.prompt: p.params for p in predictor.predict(prompts)}
    per_test: dict[str, list[bool]] = {}
    for name, noun, hi, lo in cases:
        f = fields[name]
        if _value(target(hi, noun), f) - _value(target(lo, noun), f) <= DIRECTION_MIN_DELTA:
            continue  # the rule itself does not move this value for this noun (already at its limit)
        per_test.setdefault(name, []).append(_value(preds[hi], f) > _value(preds[lo], f))
    flat = [x for v in per_test.values() for x in v]
    return {
        "accuracy": round(float(np.mean(flat)), 4) if flat else None,
        "cases": len(flat),
        "per_test": {k: round(float(np.mean(v)), 3) for k, v in sorted(per_test.items())},
    }


def evaluate(models: Sequence[str] = ("paper", "default"), encoder: TextEncoder | None = None) -> dict[str, Any]:
    """Evaluate retrieval and each learned model on the held-out sets; returns a JSON-ready dict."""
    from .learned import LearnedPredictor
    from .vectordb import memory_db

    encoder = encoder or default_encoder()
    split = dataset.word_split()
    entries = {e.name: e for e in knowledge.index_entries()}
    train_entries = [entries[n] for n in split.train_nouns]
    db = memory_db(encoder, train_entries)
    lookup = split.train_forms.get
    sets = dataset.eval_samples(split)
    measured = {n for n in split.heldout_nouns if entries[n].priority == 0}
    sets["heldout_measured"] = [s for s in sets["heldout_nouns"] + sets["heldout_both"] if s.noun in measured]
    predictors: dict[str, Predictor] = {
        "retrieval": RetrievalPredictor(encoder, db=db, entries=train_entries, finish_lookup=lookup)
    }
    for m in models:
        predictors[f"learned:{m}"] = LearnedPredictor(m, encoder, db=db, entries=train_entries, finish_lookup=lookup)
    report: dict[str, Any] = {
        "split": {
            "heldout_nouns": list(split.heldout_nouns),
            "heldout_adjectives": sorted(split.heldout_forms),
            "measured_heldout_nouns": sorted(measured),
        },
        "predictors": {},
    }
    for name, pred in predictors.items():
        res: dict[str, Any] = {}
        for set_name, samples in sets.items():
            out = pred.predict([s.prompt for s in samples])
            res[set_name] = set_metrics([o.params for o in out], [s.params for s in samples if s.params])
        res["direction_heldout_nouns"] = direction_accuracy(pred, split.heldout_nouns, entries)
        report["predictors"][name] = res
    return report


def summary_table(report: dict[str, Any]) -> str:
    """A Markdown table of the headline numbers."""
    cols = [
        ("held-out nouns MAE", lambda r: r["heldout_nouns"]["mae_learned_mean"]),
        ("held-out adjectives MAE", lambda r: r["heldout_adjectives"]["mae_learned_mean"]),
        ("both held out MAE", lambda r: r["heldout_both"]["mae_learned_mean"]),
        ("measured held-out MAE", lambda r: r["heldout_measured"]["mae_learned_mean"]),
        ("metal acc.", lambda r: r["heldout_nouns"]["metal_accuracy"]),
        ("colour dE00", lambda r: r["heldout_nouns"]["color_ciede2000"]),
        ("render L1", lambda r: r["heldout_nouns"]["render_l1"]),
        ("direction acc.", lambda r: r["direction_heldout_nouns"]["accuracy"]),
    ]
    lines = ["| predictor | " + " | ".join(c for c, _ in cols) + " |", "|---" * (len(cols) + 1) + "|"]
    for name, r in report["predictors"].items():
        vals = []
        for _, fn in cols:
            v = fn(r)
            vals.append("-" if v is None or (isinstance(v, float) and math.isnan(v)) else f"{v:.3f}")
        lines.append(f"| {name} | " + " | ".join(vals) + " |")
    return "\n".join(lines)
