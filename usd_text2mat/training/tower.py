"""The material image tower: a small CNN aligned contrastively to the frozen MiniLM text space (torch).

Our offline stand-in for CLIP's image tower, trained here (``usd-text2mat train --config tower``): studio-lit
renders of knowledge-base materials - the composed training prompts (a name, finishes, a colour word), the
lexicon's names and the colour table's names - are paired with their texts' MiniLM embeddings and aligned by a
symmetric InfoNCE (CLIP's objective, learned temperature). The text side is MiniLM, frozen, followed by one
linear layer (initialised to the identity) that the tower learns with the images: it weights the directions of
the text space that say how a material looks. Augmentation: the lighting mirrored left-right and the exposure
varied (+-15 %).

Held out of the tower: every material the word split holds out (``dataset.word_split``) and, by a salted hash,
15 % + 15 % of the training nouns that head no compound name (:func:`tower_split`), so that zero-shot is scored
on more than 50 names per part. :func:`score_tower` measures zero-shot "which of these N names is this render"
(top-1, top-5) and linear probes of metalness (AUC) and roughness (Spearman) fitted on the training materials'
renders.

The learned model's ``paper`` configuration uses the shipped tower (``usd_text2mat/models/tower``) for its
image-embedding and similarity terms (``train.TrainConfig.tower``).
"""

from __future__ import annotations

import hashlib
import json
import math
import random
import re
import time
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
import torch
from torch import nn
from tqdm import tqdm

from ..core.errors import InputError
from ..core.files import atomic_write_bytes
from ..core.params import KIND_THRESHOLD, MaterialParams
from ..core.resources import MODELS_DIR
from ..core.version import __version__
from ..materials import knowledge
from ..materials.lexicon import lexicon
from ..materials.limits import compose
from ..render.ball import params_tensor, render
from ..text.encode import TextEncoder, embed_cached, get_encoder
from . import dataset
from .evaluate import auc, spearman
from .provenance import code_hash

__all__ = [
    "MaterialTower",
    "metal_pair_similarities",
    "TowerConfig",
    "TowerScores",
    "TowerSplit",
    "TrainedTower",
    "load_tower",
    "score_tower",
    "tower_samples",
    "tower_split",
    "train_tower",
]

#: Where the shipped tower lives.
SHIPPED = MODELS_DIR / "tower"
WEIGHTS, CONFIG = "tower.safetensors", "tower.json"
TOWER_FORMAT = "usd_text2mat-material-tower"
_SALT = "tower-v1"
HOLDOUT_PERCENT = 15  # of the eligible training nouns, per part (validation, test)


@dataclass(frozen=True)
class TowerConfig:
    """Hyper-parameters of a tower training run (recorded in tower.json)."""

    steps: int = 500
    batch: int = 256
    width: int = 16  # channels of the first convolution (then x2, x4, x4)
    size: int = 32  # render side
    lr: float = 2e-3  # AdamW, cosine-decayed
    weight_decay: float = 0.01
    temperature: float = 0.07  # initial; learned
    composed: int = 8000
    text_head: bool = True  # learn the linear head over MiniLM (False: the frozen embedding as it is)
    extra_pairs: bool = True  # the lexicon's and the colour table's names besides the composed prompts
    mask_same_params: bool = False  # renders of identical parameters are not each other's negatives either


@dataclass(frozen=True)
class TowerSplit:
    """The materials the tower trains on and the held-out names each part scores it on."""

    train_nouns: tuple[str, ...]
    validation_names: tuple[str, ...]
    test_names: tuple[str, ...]
    banned: frozenset[str]  # words no training text of the tower may hold

    def names(self, part: str) -> tuple[str, ...]:
        if part not in dataset.SPLITS:
            raise InputError(f"part {part!r}: expected one of {dataset.SPLITS}")
        return self.validation_names if part == "validation" else self.test_names


@dataclass(frozen=True)
class TowerScores:
    """Held-out scores of a tower on one part."""

    part: str
    n_names: int
    top1: float
    top5: float
    metal_auc: float | None
    roughness_spearman: float | None


@dataclass(frozen=True)
class TrainedTower:
    """What :func:`train_tower` made: the frozen tower, its validation scores, and the provenance it wrote to
    ``tower.json`` (the file's JSON, for ``train --json``)."""

    tower: MaterialTower
    validation: TowerScores
    seed: int
    n_pairs: int
    train_seconds: float
    provenance: dict[str, Any]


class MaterialTower(nn.Module):
    """Render ``(B, 3, size, size)`` -> unit vector in the (projected) text space; text embedding -> the same."""

    def __init__(self, width: int = 16, dim: int = 384) -> None:
        super().__init__()
        w = width
        self.net = nn.Sequential(
            nn.Conv2d(3, w, 3, padding=1),
            nn.ReLU(),
            nn.MaxPool2d(2),
            nn.Conv2d(w, 2 * w, 3, padding=1),
            nn.ReLU(),
            nn.MaxPool2d(2),
            nn.Conv2d(2 * w, 4 * w, 3, padding=1),
            nn.ReLU(),
            nn.MaxPool2d(2),
            nn.Conv2d(4 * w, 4 * w, 3, padding=1),
            nn.ReLU(),
            nn.AdaptiveAvgPool2d(2),
            nn.Flatten(),
            nn.Linear(16 * w, 512),
            nn.ReLU(),
            nn.Linear(512, dim),
        )
        self.text_proj = nn.Linear(dim, dim)
        with torch.no_grad():
            self.text_proj.weight.copy_(torch.eye(dim))
            self.text_proj.bias.zero_()
        self.logit_scale = nn.Parameter(torch.tensor(0.0))

    def image(self, img: torch.Tensor) -> torch.Tensor:
        return nn.functional.normalize(self.net(img * 2.0 - 1.0), dim=-1)

    def text(self, z: torch.Tensor) -> torch.Tensor:
        return nn.functional.normalize(self.text_proj(z), dim=-1)

    def freeze(self) -> MaterialTower:
        self.eval()
        for p in self.parameters():
            p.requires_grad_(False)
        return self


def _words(name: str) -> set[str]:
    return set(re.findall(r"[a-z]+", name.lower()))


def _bucket(name: str) -> int:
    return int(hashlib.sha256(f"{_SALT}:{name}".encode()).hexdigest()[:8], 16) % 100


def tower_split(split: dataset.WordSplit | None = None) -> TowerSplit:
    """The tower's split (deterministic): the word split's held-out materials plus a hashed share of the rest."""
    split = split or dataset.word_split()
    entries = {e.name: e for e in knowledge.index_entries()}
    in_compounds = {w for n in entries if " " in n for w in n.split()}
    eligible = [n for n in split.train_nouns if n not in in_compounds]
    extra = {"validation": [n for n in eligible if _bucket(n) < HOLDOUT_PERCENT]}
    extra["test"] = [n for n in eligible if HOLDOUT_PERCENT <= _bucket(n) < 2 * HOLDOUT_PERCENT]
    held = set(extra["validation"]) | set(extra["test"])
    banned = split.words_heldout() | frozenset(
        v for n in held for w in (n, *entries[n].aliases) for v in (dataset.variants(w) if " " not in w else {w})
    )

    def names(part: str) -> tuple[str, ...]:
        words = set(split.nouns(part))
        return tuple(sorted({n for n in entries if _words(n) & words} | set(extra[part])))

    train = tuple(n for n in split.train_nouns if n not in held)
    return TowerSplit(train, names("validation"), names("test"), banned)


def tower_samples(tsplit: TowerSplit, n: int, seed: int, extra: bool = True) -> list[dataset.Sample]:
    """The tower's training pairs: composed prompts and (``extra``) lexicon names and colour names, none with a
    banned word."""
    entries = {e.name: e for e in knowledge.index_entries()}
    split = replace(dataset.word_split(), train_nouns=tsplit.train_nouns)
    composed = dataset.composed_samples(n, seed=seed, split=split)
    out = [s for s in composed if not dataset.has_banned(s.prompt, tsplit.banned)]
    if not extra:
        return out
    colours = knowledge.colors()
    lex = lexicon().restricted(tsplit.train_nouns, tsplit.banned)
    for name, e in sorted(lex.entries.items()):
        if e.role == "material" and not dataset.has_banned(name, tsplit.banned):
            colour = e.color if e.color in colours else None
            base = entries[e.material].params
            if e.f0 is not None and base.is_metal:  # the name's measured F0 (training/appearance_build.py)
                base = base.with_(base_color=e.f0)
            out.append(dataset.Sample(name, compose(base, colour, ()), e.material))
    rng = random.Random(seed)
    trained = [entries[m].params for m in tsplit.train_nouns]
    plain = [p for p in trained if not p.is_metal and p.transmission_weight < KIND_THRESHOLD]
    for c in sorted(colours):  # a colour name on a random opaque dielectric: what the colour word looks like
        if not dataset.has_banned(c, tsplit.banned):
            out.append(dataset.Sample(c, compose(rng.choice(plain), c, ()), ""))
    return out


def render_tower(params: torch.Tensor, size: int) -> torch.Tensor:
    """What the tower sees: the ball in the studio (differentiable)."""
    return render(params, size, studio=True)


def _augment(img: torch.Tensor, g: torch.Generator) -> torch.Tensor:
    flip = torch.rand(len(img), generator=g) < 0.5
    img = torch.where(flip[:, None, None, None], img.flip(-1), img)
    return (img * (0.85 + 0.3 * torch.rand(len(img), 1, 1, 1, generator=g))).clamp(0.0, 1.0)


def train_tower(
    out_dir: Path | str,
    cfg: TowerConfig | None = None,
    seed: int = 0,
    scale: float = 1.0,
    encoder: TextEncoder | None = None,
    progress: bool = True,
) -> TrainedTower:
    """Train the tower from scratch and write ``tower.safetensors`` + ``tower.json`` (provenance, validation
    scores) into ``out_dir``, each atomically."""
    cfg = cfg or TowerConfig()
    if not 0 < scale <= 10:
        raise InputError(f"scale {scale}: expected a number in (0, 10]")
    run = replace(cfg, steps=max(2, round(cfg.steps * scale)), composed=max(300, round(cfg.composed * scale)))
    t0 = time.perf_counter()
    torch.manual_seed(seed)
    encoder = encoder or get_encoder("minilm")
    tsplit = tower_split()
    samples = tower_samples(tsplit, run.composed, seed, run.extra_pairs)
    z = torch.from_numpy(embed_cached(encoder, [s.prompt for s in samples], progress))
    p = params_tensor([s.params for s in samples if s.params is not None])
    tower = MaterialTower(run.width, encoder.dim)
    tower.text_proj.requires_grad_(run.text_head)
    with torch.no_grad():
        tower.logit_scale.fill_(math.log(1.0 / run.temperature))
    opt = torch.optim.AdamW(tower.parameters(), lr=run.lr, weight_decay=run.weight_decay)
    g = torch.Generator().manual_seed(seed)
    batch = min(run.batch, len(p))
    labels = torch.arange(batch)
    eye = torch.eye(batch, dtype=torch.bool)
    bar = tqdm(total=run.steps, desc="material tower", unit="step", disable=not progress, leave=False)
    history: list[dict[str, float]] = []
    for step in range(run.steps):
        for group in opt.param_groups:
            group["lr"] = run.lr * 0.5 * (1 + math.cos(math.pi * step / run.steps))
        idx = torch.randint(0, len(p), (batch,), generator=g)
        with torch.no_grad():
            img = _augment(render_tower(p[idx], run.size), g)
        logits = tower.logit_scale.exp().clamp(max=100.0) * tower.image(img) @ tower.text(z[idx]).T
        same = (z[idx] @ z[idx].T) > 0.98  # two draws of one text are not each other's negatives
        if run.mask_same_params:
            same = same | (torch.cdist(p[idx], p[idx]) < 1e-6)
        logits = logits.masked_fill(same & ~eye, -1e4)
        loss = 0.5 * (nn.functional.cross_entropy(logits, labels) + nn.functional.cross_entropy(logits.T, labels))
        opt.zero_grad()
        torch.autograd.backward(loss)
        opt.step()
        bar.update(1)
        if step % 50 == 0 or step == run.steps - 1:
            history.append({"step": step, "loss": float(loss.item())})
            bar.set_postfix(loss=f"{loss.item():.3f}")
    bar.close()
    tower.freeze()
    scores = score_tower(tower, "validation", encoder, size=run.size)
    seconds = time.perf_counter() - t0
    meta = _export(tower, run, out_dir, encoder, seed, scale, tsplit, len(samples), scores, history, seconds)
    return TrainedTower(tower, scores, seed, len(samples), round(seconds, 1), meta)


def _export(
    tower: MaterialTower,
    cfg: TowerConfig,
    out_dir: Path | str,
    encoder: TextEncoder,
    seed: int,
    scale: float,
    tsplit: TowerSplit,
    n_pairs: int,
    scores: TowerScores,
    history: list[dict[str, float]],
    seconds: float,
) -> dict[str, Any]:
    from safetensors.numpy import save as st_save

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    tensors = {k: v.detach().cpu().numpy().astype(np.float32) for k, v in tower.state_dict().items()}
    meta = {
        "format": TOWER_FORMAT,
        "config": asdict(cfg),
        "text_encoder": encoder.name,
        "text_dim": encoder.dim,
        "seed": seed,
        "scale": scale,
        "n_pairs": n_pairs,
        "validation_names": list(tsplit.validation_names),
        "test_names": list(tsplit.test_names),
        "validation": asdict(scores),
        "knowledge_hash": dataset.data_hash([]),
        "code_hash": code_hash(),
        "versions": {"usd_text2mat": __version__, "torch": torch.__version__.split("+")[0], "numpy": np.__version__},
        "train_seconds": round(seconds, 1),
        "history": history[-3:],
    }
    atomic_write_bytes(out / WEIGHTS, st_save(dict(sorted(tensors.items()))))
    atomic_write_bytes(out / CONFIG, (json.dumps(meta, indent=2, sort_keys=True) + "\n").encode())
    return meta


def tower_id(path: Path | str | None = None) -> str:
    """sha256 of a tower's weights, 16 hex digits (recorded by the models trained with it)."""
    return hashlib.sha256((Path(path or SHIPPED) / WEIGHTS).read_bytes()).hexdigest()[:16]


def load_tower(path: Path | str | None = None) -> MaterialTower:
    """A trained tower (default: the shipped one), frozen."""
    from safetensors import SafetensorError
    from safetensors.numpy import load as st_load

    folder = Path(path or SHIPPED)
    try:
        meta = json.loads((folder / CONFIG).read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise InputError(f"material tower {folder}: expected {WEIGHTS} and {CONFIG} ({exc})") from exc
    if not isinstance(meta, dict) or meta.get("format") != TOWER_FORMAT:
        got = meta.get("format") if isinstance(meta, dict) else type(meta).__name__
        raise InputError(f"material tower {folder}/{CONFIG}: format {got!r}, expected {TOWER_FORMAT!r}")
    try:
        tower = MaterialTower(int(meta["config"]["width"]), int(meta["text_dim"]))
        tensors = st_load((folder / WEIGHTS).read_bytes())
        tower.load_state_dict({k: torch.from_numpy(v) for k, v in tensors.items()})
    except (SafetensorError, OSError, ValueError, KeyError, TypeError, RuntimeError) as exc:
        raise InputError(f"material tower {folder}/{WEIGHTS}: not this tower's weights ({exc})") from exc
    return tower.freeze()


def _ridge(x: np.ndarray, y: np.ndarray, lam: float = 1.0) -> np.ndarray:
    xb = np.c_[x, np.ones(len(x))]
    return np.linalg.solve(xb.T @ xb + lam * np.eye(xb.shape[1]), xb.T @ y)


def score_tower(
    tower: MaterialTower, part: str = "validation", encoder: TextEncoder | None = None, size: int = 32
) -> TowerScores:
    """Zero-shot naming and linear probes on one part's held-out materials (the test part: once per release)."""
    tsplit = tower_split()
    names = tsplit.names(part)
    entries = {e.name: e for e in knowledge.index_entries()}
    encoder = encoder or get_encoder("minilm")
    with torch.no_grad():
        e_img = tower.image(render_tower(params_tensor([entries[n].params for n in names]), size))
        e_txt = tower.text(torch.from_numpy(embed_cached(encoder, list(names), False)))
        sims = e_img @ e_txt.T
        rank = (sims > sims.diagonal()[:, None]).sum(1)
        train = [entries[n].params for n in tsplit.train_nouns]
        x_train = tower.image(render_tower(params_tensor(train), size)).numpy()
    x_held = e_img.numpy()
    metal_w = _ridge(x_train, np.array([2.0 * (p.base_metalness > KIND_THRESHOLD) - 1.0 for p in train]))
    rough_w = _ridge(x_train, np.array([p.specular_roughness for p in train]))
    held = [entries[n].params for n in names]
    x_held_b = np.c_[x_held, np.ones(len(x_held))]
    return TowerScores(
        part,
        len(names),
        float((rank < 1).float().mean()),
        float((rank < 5).float().mean()),
        auc(list(x_held_b @ metal_w), [p.base_metalness > KIND_THRESHOLD for p in held]),
        spearman(list(x_held_b @ rough_w), [p.specular_roughness for p in held]),
    )


def metal_pair_similarities(
    tower: MaterialTower, encoder: TextEncoder, pairs: tuple[tuple[str, str, tuple[float, float, float]], ...]
) -> list[tuple[str, bool, np.ndarray]]:
    """How well the tower tells a metal from a dielectric of one colour, per (metal word, dielectric words,
    linear colour) pair: (metal word, right?, 2x2 cosine similarities - renders [metal, dielectric] x words
    [metal, dielectric]); a pair is right when each render is nearer its own words. The tower test and
    ``bench/tower_metal_pairs.py`` ask it of different pairs."""
    out = []
    for metal_word, other, colour in pairs:
        looks = [MaterialParams(base_metalness=m, specular_roughness=0.2, base_color=colour) for m in (1.0, 0.0)]
        with torch.no_grad():
            e = tower.image(render_tower(params_tensor(looks), 32)).numpy()
            z = tower.text(torch.from_numpy(np.asarray(encoder.encode([metal_word, other])))).numpy()
        s_ = e @ z.T
        out.append((metal_word, bool(s_[0, 0] > s_[0, 1] and s_[1, 1] > s_[1, 0]), s_))
    return out
