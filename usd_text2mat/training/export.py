"""A trained autoencoder written as a model folder: ``model.safetensors`` (weights only), ``config.json`` (what
made it) and ``split.json``, each atomically, then reloaded."""

from __future__ import annotations

import hashlib
import json
from collections.abc import Sequence
from dataclasses import asdict
from pathlib import Path

import numpy as np
import torch

from ..core.cache import locked
from ..core.files import atomic_write_bytes
from ..core.params import LEARNED_FIELDS
from ..core.version import __version__
from ..predictors.learned_model import FORMAT, FORMAT_VERSION, LearnedModel
from ..text.encode import TextEncoder
from . import dataset
from .configs import TrainConfig
from .networks import Autoencoder
from .provenance import code_hash

__all__ = ["export"]


def export(
    model: Autoencoder,
    cfg: TrainConfig,
    out_dir: Path | str,
    encoder: TextEncoder,
    prompts: Sequence[str],
    seed: int,
    scale: float,
    history: list[dict[str, float]],
    seconds: float,
    image_encoder: str = "regression",
) -> LearnedModel:
    """Write ``model.safetensors`` (weights only) and ``config.json``, each atomically, and reload them."""
    from safetensors.numpy import save as st_save

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    tensors = {k: v.detach().cpu().numpy().astype(np.float32) for k, v in model.state_dict().items()}
    split = dataset.word_split()
    meta = {
        "format": FORMAT,
        "format_version": FORMAT_VERSION,
        "name": cfg.name,
        "encoder_dims": list(cfg.encoder_dims),
        "latent_fields": list(LEARNED_FIELDS),
        "input": cfg.input,
        "base_k": cfg.base_k,
        "residual": cfg.residual,
        "text_dim": encoder.dim,
        "text_encoder": encoder.name,
        "image_encoder": image_encoder,
        "train_config": {k: (list(v) if isinstance(v, tuple) else v) for k, v in asdict(cfg).items()},
        "seed": seed,
        "scale": scale,
        "data_hash": dataset.data_hash(prompts),
        "n_prompts": len(prompts),
        "split": {
            "salt": split.salt,
            "validation_nouns": list(split.validation_nouns),
            "test_nouns": list(split.test_nouns),
            "validation_adjectives": sorted(split.validation_forms),
            "test_adjectives": sorted(split.test_forms),
        },
        "knowledge_hash": dataset.data_hash([]),
        "code_hash": code_hash(),
        "versions": {"usd_text2mat": __version__, "torch": torch.__version__.split("+")[0], "numpy": np.__version__},
        "train_seconds": round(seconds, 1),
        "history": history[-5:],
    }
    with locked(f"model-{hashlib.sha256(str(out.resolve()).encode()).hexdigest()[:8]}"):
        atomic_write_bytes(out / "model.safetensors", st_save(dict(sorted(tensors.items()))))
        atomic_write_bytes(out / "config.json", (json.dumps(meta, indent=2, sort_keys=True) + "\n").encode())
        manifest = json.dumps(dataset.split_manifest(split), indent=1, sort_keys=True) + "\n"
        atomic_write_bytes(out / "split.json", manifest.encode())
    return LearnedModel.load(out)
