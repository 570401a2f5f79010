"""Training of the learned model (torch; ``pip install 'usd_text2mat[train]'``).

Stages (``usd-text2mat train`` runs them all, seeded, with progress bars):

1. **Embed** the training prompts with the product's text encoder (cached in the user cache directory).
2. **The eye** (:class:`Eye`, the paper's CLIP image tower): CLIP's own when the text encoder is CLIP; else, for
   configurations with ``tower=True`` (``paper``), the shipped material tower (``tower.py``: aligned
   contrastively to MiniLM, renders in the studio light); else (``default``) a small CNN fitted in the run so
   that ``E_I(render(m))`` lands on the text embedding of ``m``'s prompt (cosine regression + in-batch InfoNCE,
   renders under the sky).
3. **Annotate random materials** (the paper's semi-supervised data): random parameter vectors are rendered,
   embedded by the eye and labelled with their nearest training prompt (exact cosine search).
4. **Semi-supervised** autoencoder training on composed pairs + annotated renders:
   ``L1(m_hat, m) + L1(z_hat, z_T) + L1(E_I(R(m_hat)), E_I(R(m))) + (1 - cos(E_I(R(m_hat)), E_T(z_T)))``
   (``E_T``: the eye's text side - the tower's linear head, the identity otherwise).
5. **Unsupervised** fine-tuning on mined prompts: ``L1(z_hat, z_T) + (1 - cos(E_I(R(m_hat)), E_T(z_T)))``.

:data:`CONFIGS` (:mod:`.configs`) holds the paper's configuration (``paper``) and ours (``default``); see
``docs/learned_model.md``. The networks are :mod:`.networks`; :func:`export` (:mod:`.export`) writes a model folder.
"""

from __future__ import annotations

import random
import time
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
import torch
from torch import nn

from ..core.errors import InputError
from ..core.params import LEARNED_FIELDS, MaterialParams
from ..materials import knowledge
from ..materials.lexicon import lexicon
from ..predictors.features import FeatureLayout, blended_base, features
from ..predictors.learned_model import LearnedModel
from ..predictors.prompt import parse_prompt
from ..render.ball import params_tensor, render
from ..text.encode import TextEncoder, embed_cached, get_encoder
from . import dataset
from .configs import CONFIGS, TrainConfig
from .export import export
from .networks import Autoencoder, Eye, ImageEncoder
from .provenance import code_hash
from .tower import load_tower, render_tower, tower_id

__all__ = ["CONFIGS", "Autoencoder", "ImageEncoder", "TrainConfig", "code_hash", "export", "train"]

IMG = 32  # render size used inside the training loop


def _eye(
    cfg: TrainConfig, encoder: TextEncoder, p_sup: torch.Tensor, z_sup: torch.Tensor, seed: int, progress: bool
) -> Eye:
    """CLIP's image tower when the text encoder has one (the paper), else the material tower or a per-run CNN."""
    if hasattr(encoder, "encode_images"):
        images = encoder.encode_images
        return Eye(lambda p: images(render(p, IMG)), lambda z: z, "clip")
    if cfg.tower:
        tower = load_tower()
        return Eye(lambda p: tower.image(render_tower(p, IMG)), tower.text, f"tower:{tower_id()}")
    enc = train_image_encoder(p_sup, z_sup, cfg.image_steps, cfg.batch, seed, progress)
    return Eye(lambda p: enc(render(p, IMG)), lambda z: z, "regression")


def _bar(total: int, desc: str, progress: bool) -> Any:
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, unit="step", disable=not progress, leave=False)


def _lookup_defaults(n: int) -> torch.Tensor:
    """Neutral looked-up values (grey, opaque, IOR 1.5) for prompts without targets."""
    t = torch.zeros(n, 5)
    t[:, :3] = 0.5
    t[:, 4] = 1.5
    return t


def train_image_encoder(
    params: torch.Tensor, z: torch.Tensor, steps: int, batch: int, seed: int, progress: bool
) -> ImageEncoder:
    """Fit ``E_I`` so renders of ``params`` embed near their prompts' text embeddings ``z``."""
    torch.manual_seed(seed)
    enc = ImageEncoder(z.shape[1])
    opt = torch.optim.Adam(enc.parameters(), lr=1e-3)
    g = torch.Generator().manual_seed(seed)
    bar = _bar(steps, "image encoder", progress)
    for _ in range(steps):
        idx = torch.randint(0, len(params), (batch,), generator=g)
        with torch.no_grad():
            img = render(params[idx], IMG)
        e = enc(img)
        zt = z[idx]
        logits = e @ zt.T / 0.07
        same = (zt @ zt.T) > 0.98  # duplicates of one prompt are not negatives of each other
        logits = logits.masked_fill(same & ~torch.eye(batch, dtype=torch.bool), -1e4)
        loss = (1 - (e * zt).sum(-1)).mean() + 0.2 * nn.functional.cross_entropy(logits, torch.arange(batch))
        opt.zero_grad()
        loss.backward()
        opt.step()
        bar.update(1)
        bar.set_postfix(loss=f"{loss.item():.3f}")
    bar.close()
    enc.eval()
    for p in enc.parameters():
        p.requires_grad_(False)
    return enc


def random_materials(n: int, seed: int) -> torch.Tensor:
    """Random renderer parameter vectors (the paper samples the BRDF space uniformly)."""
    g = torch.Generator().manual_seed(seed)
    p = torch.rand(n, 13, generator=g)
    p[:, 0] = (p[:, 0] > 0.7).float()  # metals are (nearly) binary
    for c in (3, 4, 6, 7):  # anisotropy, coat, fuzz, subsurface: mostly absent
        p[:, c] = torch.where(torch.rand(n, generator=g) < 0.7, torch.zeros(n), p[:, c])
    p[:, 11] = torch.where(torch.rand(n, generator=g) < 0.85, torch.zeros(n), p[:, 11])
    p[:, 12] = 1.3 + 0.5 * p[:, 12]
    return p


def annotate(eye: Eye, params: torch.Tensor, z: np.ndarray) -> list[int]:
    """Label each render with its nearest training prompt (exact cosine over every prompt embedding).

    Exact on purpose: an approximate index (Chroma's HNSW, used here before) is built with several threads and
    returned different labels run to run (``bench/hnsw_determinism.py``), which made training irreproducible.
    """
    with torch.no_grad():
        e = torch.cat([eye.see(params[s : s + 256]) for s in range(0, len(params), 256)]).numpy()
        zn = eye.text(torch.from_numpy(z)).numpy()
    zn = zn / np.maximum(np.linalg.norm(zn, axis=1, keepdims=True), 1e-12)
    en = e / np.maximum(np.linalg.norm(e, axis=1, keepdims=True), 1e-12)
    labels: list[int] = []
    for s in range(0, len(en), 1024):
        labels.extend(int(i) for i in np.argmax(en[s : s + 1024] @ zn.T, axis=1))  # first index on a tie
    return labels


def train_features(
    encoder: TextEncoder,
    prompts: Sequence[str],
    own_nouns: Sequence[str],
    split: dataset.WordSplit,
    cfg: TrainConfig,
    rng: np.random.Generator,
) -> np.ndarray:
    """:func:`usd_text2mat.predictors.learned.features` for training prompts, computed as at inference but exactly.

    The base comes from the nearest training-noun form (exact cosine here, Chroma at inference). With
    probability ``cfg.loo`` a sample's own noun is excluded, so the model learns to correct a neighbour;
    each known finish is left out of the base with probability ``cfg.finish_drop``, so the model learns
    finishes from the modifier embedding too (which is how unseen adjectives are handled).
    """

    entries = {e.name: e for e in knowledge.index_entries()}
    params = {n: e.params for n, e in entries.items()}
    banned = split.words_heldout()
    forms = [(f, n) for n in split.train_nouns for f in dataset.noun_forms(entries[n], banned)]
    lookup = split.train_forms.get
    vocab = frozenset(f for f, _ in forms)  # the training vocabulary only: the parse eval and inference use
    lex = lexicon().restricted(split.train_nouns, banned)
    parsed = [parse_prompt(p, lookup, vocab, lex) for p in prompts]
    words = sorted({m for pp in parsed for m in pp.modifiers})
    z_forms = embed_cached(encoder, [f for f, _ in forms], False)
    z_nouns = embed_cached(encoder, [pp.noun for pp in parsed], False)
    z_words = dict(zip(words, embed_cached(encoder, words, False), strict=True)) if words else {}
    z_prompt = embed_cached(encoder, [pp.text for pp in parsed], False)
    sims = z_nouns @ z_forms.T
    owner = np.array([n for _, n in forms])
    base = np.zeros((len(prompts), len(LEARNED_FIELDS)), np.float32)
    best = np.zeros(len(prompts), np.float32)
    z_mods = np.zeros((len(prompts), encoder.dim), np.float32)
    for i, pp in enumerate(parsed):
        mods, fins = pp.modifiers, list(pp.finishes)
        row = sims[i].copy()
        if own_nouns[i] and rng.random() < cfg.loo:
            row[owner == own_nouns[i]] = -2.0
        kept = [f for f in fins if rng.random() >= cfg.finish_drop]
        top = np.argsort(-row)[: 4 * max(1, cfg.base_k)]
        values, best[i] = blended_base([(str(owner[j]), float(row[j])) for j in top], params, kept, cfg.base_k)
        base[i] = values
        if mods:
            z_mods[i] = np.mean([z_words[m] for m in mods], 0)
    return features(z_prompt, z_mods, base, best)


def _lr(cfg: TrainConfig, step: int, total: int) -> float:
    if cfg.lr_schedule == "cosine":
        return 1e-5 + (cfg.lr - 1e-5) * 0.5 * (1 + np.cos(np.pi * step / max(total, 1)))
    return cfg.lr


def _run_config(config: str | TrainConfig, scale: float) -> TrainConfig:
    """The named (or given) configuration with every step and data count scaled."""
    if isinstance(config, str):
        if config not in CONFIGS:
            raise InputError(f"unknown training config {config!r}; expected one of {sorted(CONFIGS)}")
        cfg = CONFIGS[config]
    else:
        cfg = config
    if not 0 < scale <= 10:
        raise InputError(f"scale {scale}: expected a number in (0, 10]")

    def sc(n: int, lo: int = 2) -> int:
        return max(lo, int(round(n * scale)))

    return replace(
        cfg,
        semi_steps=sc(cfg.semi_steps),
        unsup_steps=sc(cfg.unsup_steps),
        image_steps=sc(cfg.image_steps),
        composed=sc(cfg.composed, 300),
        random_renders=sc(cfg.random_renders, 16),
        batch=min(cfg.batch, sc(cfg.composed, 300)),
    )


@dataclass
class _Data:
    """The supervised prompts (with targets) and the mined ones, embedded and as model inputs."""

    cfg: TrainConfig  # with the input width the inputs have
    prompts: list[str]
    mined: list[str]
    z_all: np.ndarray
    z_sup: torch.Tensor
    z_uns: torch.Tensor
    p_sup: torch.Tensor
    x_sup: torch.Tensor
    x_uns: torch.Tensor


def _training_data(cfg_run: TrainConfig, seed: int, scale: float, encoder: TextEncoder, progress: bool) -> _Data:
    split = dataset.word_split()
    samples = dataset.composed_samples(cfg_run.composed, seed=seed, split=split)
    mined = list(dataset.mined_prompts(split))
    if scale < 1:
        mined = mined[: max(8, int(round(len(mined) * scale)))]
    prompts = [s.prompt for s in samples]
    z_all = embed_cached(encoder, prompts + mined, progress)
    z_sup = torch.from_numpy(z_all[: len(prompts)])
    z_uns = torch.from_numpy(z_all[len(prompts) :])
    p_sup = params_tensor([s.params or MaterialParams() for s in samples])
    d = encoder.dim
    if cfg_run.input == "features":
        rng = np.random.default_rng(seed)
        x_sup = torch.from_numpy(train_features(encoder, prompts, [s.noun for s in samples], split, cfg_run, rng))
        x_uns = torch.from_numpy(train_features(encoder, mined, [""] * len(mined), split, replace(cfg_run, loo=0), rng))
        want = FeatureLayout(d).width
    else:
        x_sup, x_uns, want = z_sup, z_uns, d
    if cfg_run.encoder_dims[0] != want:
        cfg_run = replace(cfg_run, encoder_dims=(want, *cfg_run.encoder_dims[1:]))
    return _Data(cfg_run, prompts, mined, z_all, z_sup, z_uns, p_sup, x_sup, x_uns)


@dataclass
class _Targets:
    """What the frozen image encoder gives the loss: random materials with the prompts an image->text scorer
    annotated them with, and the image embeddings of every target render (computed once)."""

    eye: Eye
    p_rand: torch.Tensor
    z_rand: torch.Tensor
    x_rand: torch.Tensor
    e_sup: torch.Tensor
    e_rand: torch.Tensor


def _image_targets(data: _Data, encoder: TextEncoder, seed: int, progress: bool) -> _Targets:
    cfg = data.cfg
    eye = _eye(cfg, encoder, data.p_sup, data.z_sup, seed, progress)
    p_rand = random_materials(cfg.random_renders, seed + 1)
    labels = annotate(eye, p_rand, data.z_all[: len(data.prompts)])
    z_rand, x_rand = data.z_sup[labels], data.x_sup[labels]
    # E_I is frozen from here on, so the target renders' image embeddings are computed once.
    with torch.no_grad():
        e_sup = torch.cat([eye.see(data.p_sup[s : s + 512]) for s in range(0, len(data.p_sup), 512)])
        e_rand = torch.cat([eye.see(p_rand[s : s + 512]) for s in range(0, len(p_rand), 512)])
    return _Targets(eye, p_rand, z_rand, x_rand, e_sup, e_rand)


class _Losses:
    """The two phases' losses on one batch each (the batch drawn from ``g``, in the order the shipped models were
    trained with): semi-supervised (parameters + text reconstruction + image embedding + similarity) and
    unsupervised (text reconstruction + similarity, with the supervised parameter anchor)."""

    def __init__(self, model: Autoencoder, data: _Data, tg: _Targets, g: torch.Generator, d: int) -> None:
        self.model, self.data, self.tg, self.g, self.d = model, data, tg, g, d
        self.cfg = data.cfg
        self.zero = torch.zeros(())

    def _image_terms(
        self, m_hat: torch.Tensor, look: torch.Tensor, zt: torch.Tensor, target_img: torch.Tensor | None
    ) -> Any:
        eye = self.tg.eye
        e_hat = eye.see(torch.cat([m_hat, look], 1))
        sim = (1 - (e_hat * eye.text(zt)).sum(-1)).mean()
        img = nn.functional.l1_loss(e_hat, target_img) if target_img is not None else self.zero
        return img, sim

    def _noisy(self, x: torch.Tensor) -> torch.Tensor:
        cfg, d = self.cfg, self.d
        if not cfg.embed_noise:
            return x
        x = x.clone()
        cols = FeatureLayout(d).embeddings if cfg.input == "features" else slice(0, d)
        x[:, cols] += cfg.embed_noise * torch.randn((len(x), cols.stop - cols.start), generator=self.g)
        return x

    def semi(self, with_image: bool) -> tuple[torch.Tensor, torch.Tensor]:
        cfg, data, tg, g, model, l1 = self.cfg, self.data, self.tg, self.g, self.model, nn.functional.l1_loss
        n_rand = max(1, int(cfg.batch * 0.2))
        i_s = torch.randint(0, len(data.p_sup), (cfg.batch - n_rand,), generator=g)
        i_r = torch.randint(0, len(tg.p_rand), (n_rand,), generator=g)
        zt = torch.cat([data.z_sup[i_s], tg.z_rand[i_r]])
        xt = torch.cat([data.x_sup[i_s], tg.x_rand[i_r]])
        pt = torch.cat([data.p_sup[i_s], tg.p_rand[i_r]])
        w = torch.cat([torch.ones(len(i_s)), torch.full((n_rand,), cfg.random_weight)])[:, None]
        m_hat = model.encode(self._noisy(xt))
        e_target = torch.cat([tg.e_sup[i_s], tg.e_rand[i_r]])
        img, sim = self._image_terms(m_hat, pt[:, 8:], zt, e_target) if with_image else (self.zero, self.zero)
        loss_p = (w * (m_hat - pt[:, :8]).abs()).mean()
        loss_t = l1(model.decode(m_hat), zt)
        loss = cfg.param_weight * loss_p + cfg.text_weight * loss_t + cfg.image_weight * img
        return loss + cfg.sim_weight * sim, loss_p

    def unsup(self, with_image: bool) -> tuple[torch.Tensor, torch.Tensor]:
        cfg, data, g, model, l1 = self.cfg, self.data, self.g, self.model, nn.functional.l1_loss
        z_uns, z_sup, x_sup = data.z_uns, data.z_sup, data.x_sup
        i_u = torch.randint(0, max(1, len(z_uns)), (cfg.batch,), generator=g)
        zt = z_uns[i_u] if len(z_uns) else z_sup[i_u % len(z_sup)]
        xt = data.x_uns[i_u] if len(z_uns) else x_sup[i_u % len(z_sup)]
        m_hat = model.encode(xt)
        look = _lookup_defaults(len(zt))
        _, sim = self._image_terms(m_hat, look, zt, None) if with_image else (self.zero, self.zero)
        loss_t = l1(model.decode(m_hat), zt)
        # Keep the supervised anchor so the unsupervised phase refines rather than drifts.
        i_s = torch.randint(0, len(data.p_sup), (cfg.batch,), generator=g)
        loss_p = (model.encode(x_sup[i_s]) - data.p_sup[i_s, :8]).abs().mean()
        return cfg.text_weight * loss_t + cfg.sim_weight * sim + cfg.param_weight * loss_p, loss_p


def train(
    out_dir: Path | str,
    config: str | TrainConfig = "default",
    seed: int = 0,
    scale: float = 1.0,
    encoder: TextEncoder | None = None,
    progress: bool = True,
) -> LearnedModel:
    """Train a model from scratch and write ``model.safetensors`` + ``config.json`` into ``out_dir``.

    Args:
        out_dir: folder to write (created; existing model files are replaced atomically).
        config: a name from :data:`CONFIGS` or a :class:`TrainConfig`.
        seed: seeds data composition, initialisation and batching.
        scale: multiplies every step and data count (``0.01`` gives a seconds-long smoke run).
        encoder: text encoder (default: the packaged MiniLM).
    """
    cfg_run = _run_config(config, scale)
    t0 = time.perf_counter()
    torch.manual_seed(seed)
    random.seed(seed)
    np.random.seed(seed)
    encoder = encoder or get_encoder("minilm")
    data = _training_data(cfg_run, seed, scale, encoder, progress)
    cfg_run = data.cfg
    tg = _image_targets(data, encoder, seed, progress)
    model = Autoencoder(cfg_run.encoder_dims, text_dim=encoder.dim, residual=cfg_run.residual)
    opt = torch.optim.Adam(model.parameters(), lr=cfg_run.lr, weight_decay=cfg_run.weight_decay)
    losses = _Losses(model, data, tg, torch.Generator().manual_seed(seed + 2), encoder.dim)
    total = cfg_run.semi_steps + cfg_run.unsup_steps
    history: list[dict[str, float]] = []
    bar = _bar(total, f"training ({cfg_run.name})", progress)
    for step in range(total):
        for group in opt.param_groups:
            group["lr"] = _lr(cfg_run, step, total)
        with_image = step % max(1, cfg_run.image_every) == 0
        loss, loss_p = losses.semi(with_image) if step < cfg_run.semi_steps else losses.unsup(with_image)
        opt.zero_grad()
        loss.backward()
        opt.step()
        bar.update(1)
        if step % 50 == 0 or step == total - 1:
            history.append({"step": step, "loss": float(loss.item()), "param_l1": float(loss_p.item())})
            bar.set_postfix(loss=f"{loss.item():.3f}", param=f"{loss_p.item():.3f}")
    bar.close()
    seconds = time.perf_counter() - t0
    prompts = data.prompts + data.mined
    return export(model, cfg_run, out_dir, encoder, prompts, seed, scale, history, seconds, tg.eye.identity)
