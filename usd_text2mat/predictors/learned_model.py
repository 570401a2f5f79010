"""One trained autoencoder in NumPy: a folder with ``model.safetensors`` (weights only, never pickle) and
``config.json`` (architecture, encoder identity, training data hash, versions), validated on load; its encoder
gives the 8 learned values (the sigmoid latent), its decoder the reconstructed embedding."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..core.errors import InputError
from ..core.params import LEARNED_FIELDS
from ..core.resources import MODELS_DIR
from .features import F32, FeatureLayout

__all__ = ["FORMAT", "FORMAT_VERSION", "LearnedModel", "model_path"]

FORMAT = "usd_text2mat-autoencoder"
FORMAT_VERSION = 1


def model_path(name: str) -> Path:
    """Folder of a shipped model (``default``, ``paper``) or a user path."""
    p = Path(name)
    if p.is_dir():
        return p
    shipped = MODELS_DIR / name
    if shipped.is_dir():
        return shipped
    raise InputError(f"model {name!r}: no such shipped model or folder; expected 'default', 'paper' or a folder")


@dataclass(frozen=True)
class LearnedModel:
    """Weights and config of one trained autoencoder."""

    config: dict[str, Any]
    enc: tuple[tuple[F32, F32], ...]  # (W (in, out), b) per encoder layer; the last one is the latent
    dec: tuple[tuple[F32, F32], ...]
    path: Path | None = None

    @classmethod
    def load(cls, path: Path | str) -> LearnedModel:
        """Load and validate a model folder (``config.json`` + ``model.safetensors``)."""
        from safetensors import SafetensorError
        from safetensors.numpy import load_file

        path = Path(path)
        cfg_file, w_file = path / "config.json", path / "model.safetensors"
        for f in (cfg_file, w_file):
            if not f.is_file():
                raise InputError(
                    f"model folder {path}: {f.name} is missing; expected config.json and model.safetensors"
                )
        try:
            cfg = json.loads(cfg_file.read_text(encoding="utf-8"))
        except (UnicodeDecodeError, json.JSONDecodeError) as e:
            raise InputError(f"{cfg_file}: not valid JSON ({e})") from e
        _check_config(cfg, cfg_file)
        try:
            w = load_file(str(w_file))
        except (SafetensorError, OSError, ValueError) as e:
            raise InputError(f"{w_file}: not a readable safetensors file ({e})") from e
        dims = cfg["encoder_dims"]
        enc = tuple(_layer(w, f"enc.{i}", dims[i], dims[i + 1], w_file) for i in range(len(dims) - 1))
        rdims = list(reversed(dims))
        rdims[-1] = int(cfg.get("text_dim", dims[0]))
        dec = tuple(_layer(w, f"dec.{i}", rdims[i], rdims[i + 1], w_file) for i in range(len(rdims) - 1))
        return cls(cfg, enc, dec, path)

    @property
    def encoder_name(self) -> str:
        return str(self.config["text_encoder"])

    @property
    def input_kind(self) -> str:
        return str(self.config.get("input", "prompt"))

    def latent(self, x: F32) -> F32:
        """Model input ``(n, d)`` -> learned parameters ``(n, 8)`` in [0, 1].

        The input is the prompt embedding (``input: prompt``, the paper) or :func:`features`
        (``input: features``); ``residual`` models add their output to the logit of the retrieved base.
        """
        x = np.asarray(x, np.float32)
        inp = x
        last = len(self.enc) - 1
        for i, (wt, b) in enumerate(self.enc):
            x = x @ wt + b
            if i < last:
                x = np.maximum(x, 0.0)
        if self.config.get("residual"):
            base = np.clip(inp[:, FeatureLayout(int(self.config["text_dim"])).base], 0.02, 0.98)
            x = x + np.log(base / (1 - base))
        return (1.0 / (1.0 + np.exp(-x))).astype(np.float32)

    def reconstruct(self, m: F32) -> F32:
        """Learned parameters ``(n, 8)`` -> reconstructed embedding ``(n, d)`` (the decoder)."""
        x = np.asarray(m, np.float32)
        last = len(self.dec) - 1
        for i, (wt, b) in enumerate(self.dec):
            x = x @ wt + b
            if i < last:
                x = np.maximum(x, 0.0)
        return x


def _check_config(cfg: Any, where: Path) -> None:
    if not isinstance(cfg, dict):
        raise InputError(f"{where}: expected a JSON object, got {type(cfg).__name__}")
    if cfg.get("format") != FORMAT or cfg.get("format_version") != FORMAT_VERSION:
        raise InputError(
            f"{where}: format {cfg.get('format')!r} v{cfg.get('format_version')!r}; "
            + f"expected {FORMAT!r} v{FORMAT_VERSION}"
        )
    dims = cfg.get("encoder_dims")
    if not (
        isinstance(dims, list)
        and 2 <= len(dims) <= 12
        and all(isinstance(d, int) and not isinstance(d, bool) and 1 <= d <= 8192 for d in dims)
        and dims[-1] == len(LEARNED_FIELDS)
    ):
        raise InputError(f"{where}: encoder_dims {dims!r}; expected a list of 2-12 layer widths ending in 8")
    if cfg.get("latent_fields") != list(LEARNED_FIELDS):
        raise InputError(f"{where}: latent_fields {cfg.get('latent_fields')!r}; expected {list(LEARNED_FIELDS)}")
    if cfg.get("input", "prompt") not in {"prompt", "features"} or not isinstance(cfg.get("residual", False), bool):
        raise InputError(
            f"{where}: input {cfg.get('input')!r} / residual {cfg.get('residual')!r}; expected prompt|features, bool"
        )
    if cfg.get("residual") and cfg.get("input") != "features":
        raise InputError(f"{where}: residual models add to the retrieved base, so they need input 'features'")
    if cfg.get("input") == "features" and dims[0] != FeatureLayout(int(cfg.get("text_dim", 0))).width:
        raise InputError(f"{where}: a features model needs encoder_dims[0] == 2 * text_dim + 9")
    if not isinstance(cfg.get("text_encoder"), str):
        raise InputError(f"{where}: text_encoder missing; expected the encoder identity string")


def _layer(w: dict[str, Any], key: str, d_in: int, d_out: int, where: Path) -> tuple[F32, F32]:
    wk, bk = f"{key}.weight", f"{key}.bias"
    if wk not in w or bk not in w:
        raise InputError(f"{where}: tensor {wk} or {bk} missing")
    W, b = np.asarray(w[wk], np.float32), np.asarray(w[bk], np.float32)
    if W.shape != (d_out, d_in) or b.shape != (d_out,):
        raise InputError(
            f"{where}: {wk} has shape {W.shape}, {bk} {b.shape}; expected ({d_out}, {d_in}) and ({d_out},)"
        )
    if not (np.isfinite(W).all() and np.isfinite(b).all()):
        raise InputError(f"{where}: {key} holds NaN or infinite values")
    return np.ascontiguousarray(W.T), b
