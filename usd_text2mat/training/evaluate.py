"""Held-out evaluation of predictors: the numbers behind ``usd-text2mat eval`` and ``docs/learned_model.md``.

One held-out *part* at a time: ``validation`` (every choice is made on it) or ``test`` (reported once per
release). Every predictor gets the same restricted knowledge: a Chroma database with only the training
nouns (their names and the aliases that hold no held-out word), only the training adjective forms in the
finish table, and the training vocabulary for parsing prompts - :func:`knowledge_vocabulary` returns all of
it, and ``tests/training/test_evaluate_leakage.py`` audits it. Targets are built by the documented rules
(:mod:`usd_text2mat.training.dataset`).

Metrics per evaluation set: per-value MAE, metal/dielectric accuracy and metalness AUC (the chance that a
metal target gets a higher predicted metalness than a dielectric one; 0.5 is chance), transmission AUC (the
same for transmissive targets and predicted transmission weight), roughness Spearman
correlation, base-colour CIEDE2000, render-space error (mean absolute sRGB difference of 64x64 material-ball
renders).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from ..core.params import KIND_THRESHOLD, LEARNED_FIELDS, MaterialParams
from ..materials import knowledge
from ..materials.colour import linear_to_lab
from ..materials.lexicon import lexicon
from ..predictors.learned import LearnedPredictor
from ..predictors.retrieval import Predictor, RetrievalPredictor
from ..text.encode import TextEncoder, default_encoder
from ..text.vectordb import memory_db
from . import dataset

__all__ = [
    "ColourError",
    "EvalReport",
    "EvalSplit",
    "SetMetrics",
    "auc",
    "ciede2000",
    "evaluate",
    "knowledge_vocabulary",
    "linear_to_lab",
    "spearman",
]

REPORTED_FIELDS = LEARNED_FIELDS + ("transmission_weight", "specular_ior")


@dataclass(frozen=True, slots=True)
class ColourError:
    """Mean CIEDE2000 of one colour value over the ``n`` targets where it shows (None where none does), and the
    same with the looks as authored before the lobes existed."""

    n: int
    dE00: float | None
    dE00_before_lobes: float | None


@dataclass(frozen=True, slots=True)
class SetMetrics:
    """The metrics of one predictor on one evaluation set (module doc); ``mae`` per reported value."""

    n: int
    mae: dict[str, float]
    mae_learned_mean: float
    metal_accuracy: float
    metal_auc: float | None
    transmission_auc: float | None
    roughness_spearman: float | None
    color_ciede2000: float
    color_ciede2000_by_value: dict[str, ColourError]
    render_l1: float | None


@dataclass(frozen=True, slots=True)
class EvalSplit:
    """The held-out words of the part evaluated: nouns, adjective forms, and the nouns with measured values."""

    nouns: list[str]
    adjectives: list[str]
    measured_nouns: list[str]


@dataclass(frozen=True, slots=True)
class EvalReport:
    """One part's evaluation: predictor name -> evaluation set -> its metrics."""

    part: str
    split: EvalSplit
    predictors: dict[str, dict[str, SetMetrics]]

    def to_json_dict(self) -> dict[str, Any]:
        """The JSON ``eval --json`` writes (these fields, nested)."""
        return asdict(self)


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


def _render_error(pred: Sequence[MaterialParams], target: Sequence[MaterialParams]) -> float | None:
    try:
        import torch

        from ..render.ball import params_tensor, render  # torch (~2 s): only the image metrics need it
    except ImportError:
        return None
    with torch.no_grad():
        a = render(params_tensor(pred), 64)
        b = render(params_tensor(target), 64)
    return float((a - b).abs().mean())


def _round(x: float | None, nd: int = 4) -> float | None:
    return None if x is None else round(float(x), nd)


def set_metrics(pred: Sequence[MaterialParams], target: Sequence[MaterialParams]) -> SetMetrics:
    """Metrics of predictions against targets (see module doc)."""
    pairs = list(zip(pred, target, strict=True))
    mae = {f: round(float(np.mean([abs(getattr(p, f) - getattr(t, f)) for p, t in pairs])), 4) for f in REPORTED_FIELDS}
    metal = [(p.base_metalness > KIND_THRESHOLD) == (t.base_metalness > KIND_THRESHOLD) for p, t in pairs]
    de = ciede2000(
        linear_to_lab(np.array([p.base_color for p in pred])), linear_to_lab(np.array([t.base_color for t in target]))
    )
    err = _render_error(pred, target)
    return SetMetrics(
        n=len(pred),
        mae=mae,
        mae_learned_mean=round(float(np.mean([mae[f] for f in LEARNED_FIELDS])), 4),
        metal_accuracy=round(float(np.mean(metal)), 4),
        metal_auc=_round(auc([p.base_metalness for p in pred], [t.base_metalness > KIND_THRESHOLD for t in target])),
        transmission_auc=_round(
            auc([p.transmission_weight for p in pred], [t.transmission_weight >= KIND_THRESHOLD for t in target])
        ),
        roughness_spearman=_round(
            spearman([p.specular_roughness for p in pred], [t.specular_roughness for t in target])
        ),
        color_ciede2000=round(float(np.mean(de)), 3),
        color_ciede2000_by_value=colour_errors(pred, target),
        render_l1=None if err is None else round(err, 4),
    )


#: Colour values scored, each on the targets where that colour shows: (value, the lobe weight that must be >= 0.5).
COLOUR_VALUES: tuple[tuple[str, str | None], ...] = (
    ("base_color", None),
    ("transmission_color", "transmission_weight"),
    ("subsurface_color", "subsurface_weight"),
    ("coat_color", "coat_weight"),
    ("fuzz_color", "fuzz_weight"),
)


#: What a look authored before the lobes existed had for each colour value: the base colour (tints, scatter and
#: fuzz were copies of it) or OpenPBR's default (a white coat).
_BEFORE_LOBES = {
    "transmission_color": None,
    "subsurface_color": None,
    "fuzz_color": None,
    "coat_color": (1.0, 1.0, 1.0),
}


def colour_errors(pred: Sequence[MaterialParams], target: Sequence[MaterialParams]) -> dict[str, ColourError]:
    """Mean CIEDE2000 of each colour value (resolved: a tint that follows base_color is base_color) over the
    target prompts where that colour shows, with their count (``dE00`` None where no target shows it), and
    ``dE00_before_lobes``: the same predictions with every tint a copy of the base colour and a white coat, as
    looks were authored before the lobes existed."""
    out: dict[str, ColourError] = {}
    for name, weight in COLOUR_VALUES:
        rows = [(p, t) for p, t in zip(pred, target, strict=True) if weight is None or getattr(t, weight) >= 0.5]
        if not rows:
            out[name] = ColourError(0, None, None)
            continue
        attr = name if name in ("base_color", "coat_color") else f"resolved_{name}"
        b = linear_to_lab(np.array([getattr(t, attr) for _, t in rows]))
        got = []
        for preds in ([p for p, _ in rows], [p.with_(**_BEFORE_LOBES) for p, _ in rows]):
            a = linear_to_lab(np.array([getattr(p, attr) for p in preds]))
            got.append(round(float(np.mean(ciede2000(a, b))), 3))
        out[name] = ColourError(len(rows), got[0], got[1])
    return out


def auc(scores: Sequence[float], positive: Sequence[bool]) -> float | None:
    """Probability that a random positive scores above a random negative (ties count half)."""
    pos = [x for x, p in zip(scores, positive, strict=True) if p]
    neg = [x for x, p in zip(scores, positive, strict=True) if not p]
    if not pos or not neg:
        return None
    wins = sum((a > b) + 0.5 * (a == b) for a in pos for b in neg)
    return wins / (len(pos) * len(neg))


def spearman(a: Sequence[float], b: Sequence[float]) -> float | None:
    """Spearman rank correlation (average ranks for ties)."""
    if len(a) < 3:
        return None

    def ranks(x: Sequence[float]) -> np.ndarray:
        order = np.argsort(x, kind="stable")
        r = np.empty(len(x))
        xs = np.asarray(x, float)[order]
        i = 0
        while i < len(xs):
            j = i
            while j + 1 < len(xs) and xs[j + 1] == xs[i]:
                j += 1
            r[order[i : j + 1]] = (i + j) / 2
            i = j + 1
        return r

    ra, rb = ranks(a), ranks(b)
    if ra.std() == 0 or rb.std() == 0:
        return None
    return float(np.corrcoef(ra, rb)[0, 1])


def knowledge_vocabulary(split: dataset.WordSplit) -> tuple[list[knowledge.MaterialEntry], frozenset[str]]:
    """The entries (aliases holding a held-out word removed) and the held-out words evaluation must exclude."""
    from dataclasses import replace

    entries = {e.name: e for e in knowledge.index_entries()}
    banned = split.words_heldout()
    train = [
        replace(entries[n], aliases=tuple(a for a in dataset.noun_forms(entries[n], banned) if a != n))
        for n in split.train_nouns
    ]
    return train, banned


def evaluate(
    models: Sequence[str] = ("paper", "default"),
    encoder: TextEncoder | None = None,
    part: str = "validation",
    split: dataset.WordSplit | None = None,
    extra: dict[str, Predictor] | None = None,
) -> EvalReport:
    """Evaluate retrieval and each learned model on one held-out ``part``.

    ``extra`` adds predictors built by the caller on the same restricted knowledge (a test's known-bad one).
    """
    encoder = encoder or default_encoder()
    split = split or dataset.word_split()
    train_entries, banned = knowledge_vocabulary(split)
    db = memory_db(encoder, train_entries, exclude=banned)
    lookup = split.train_forms.get
    sets = dataset.eval_samples(split, part)
    entries = {e.name: e for e in knowledge.index_entries()}
    measured = {n for n in split.nouns(part) if entries[n].priority == 0}
    sets["heldout_measured"] = [s for s in sets["heldout_nouns"] + sets["heldout_both"] if s.noun in measured]
    sets["all"] = sets["heldout_nouns"] + sets["heldout_adjectives"] + sets["heldout_both"]
    lex = lexicon().restricted(split.train_nouns, banned)
    predictors: dict[str, Predictor] = {
        "retrieval": RetrievalPredictor(encoder, db=db, entries=train_entries, finish_lookup=lookup, lex=lex)
    }
    for m in models:
        predictors[f"learned:{m}"] = LearnedPredictor(
            m, encoder, db=db, entries=train_entries, finish_lookup=lookup, lex=lex
        )
    predictors.update(extra or {})
    report = EvalReport(
        part, EvalSplit(list(split.nouns(part)), sorted(split.forms(part)), sorted(measured)), predictors={}
    )
    for name, pred in predictors.items():
        res: dict[str, SetMetrics] = {}
        for set_name, samples in sets.items():
            if not samples:
                continue
            out = pred.predict([s.prompt for s in samples])
            res[set_name] = set_metrics([o.params for o in out], [s.params for s in samples if s.params])
        report.predictors[name] = res
    return report


def summary_table(report: EvalReport) -> str:
    """A Markdown table of the headline numbers of one part."""

    def measured(r: dict[str, SetMetrics]) -> float | None:
        m = r.get("heldout_measured")
        return None if m is None else m.mae_learned_mean

    cols: list[tuple[str, Any]] = [
        ("nouns MAE", lambda r: r["heldout_nouns"].mae_learned_mean),
        ("adjectives MAE", lambda r: r["heldout_adjectives"].mae_learned_mean),
        ("both MAE", lambda r: r["heldout_both"].mae_learned_mean),
        ("measured MAE", measured),
        ("metal AUC", lambda r: r["heldout_nouns"].metal_auc),
        ("rough. Spearman", lambda r: r["heldout_nouns"].roughness_spearman),
        ("transm. AUC", lambda r: r["all"].transmission_auc),
        ("colour dE00", lambda r: r["heldout_nouns"].color_ciede2000),
        ("render L1", lambda r: r["heldout_nouns"].render_l1),
    ]
    lines = ["| predictor | " + " | ".join(c for c, _ in cols) + " |", "|---" * (len(cols) + 1) + "|"]
    for name, r in report.predictors.items():
        vals = []
        for _, fn in cols:
            v = fn(r)
            vals.append("-" if v is None or (isinstance(v, float) and math.isnan(v)) else f"{v:.3f}")
        lines.append(f"| {name} | " + " | ".join(vals) + " |")
    return "\n".join(lines)


def per_value_table(report: EvalReport, set_name: str = "all") -> str:
    """MAE of each value on one set (default: every prompt of the part), per predictor (lower is better)."""
    names = list(report.predictors)
    lines = ["| value | " + " | ".join(names) + " |", "|---" * (len(names) + 1) + "|"]
    for f in REPORTED_FIELDS:
        row = [report.predictors[n][set_name].mae[f] for n in names]
        lines.append(f"| {f} | " + " | ".join(f"{v:.3f}" for v in row) + " |")
    for f, _ in COLOUR_VALUES:
        cells = []
        for n in names:
            c = report.predictors[n][set_name].color_ciede2000_by_value.get(f)
            if c is None or c.dE00 is None:
                cells.append("-")
            elif f == "base_color":
                cells.append(f"{c.dE00:.2f} (n {c.n})")
            else:
                cells.append(f"{c.dE00:.2f} (before lobes {c.dE00_before_lobes:.2f}; n {c.n})")
        lines.append(f"| {f} (dE00) | " + " | ".join(cells) + " |")
    return "\n".join(lines)
