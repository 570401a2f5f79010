"""The networks training fits (torch): the paper's autoencoder, the per-run image encoder of ``default``, and
the :class:`Eye` through which training sees a material."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import torch
from torch import nn

from ..predictors.features import FeatureLayout

__all__ = ["Autoencoder", "Eye", "ImageEncoder"]


class ImageEncoder(nn.Module):
    """Render (3, 32, 32) -> unit text-embedding-space vector (the per-run eye of ``default``)."""

    def __init__(self, dim: int = 384) -> None:
        super().__init__()
        self.net = nn.Sequential(
            nn.Conv2d(3, 32, 3, stride=2, padding=1),
            nn.ReLU(),
            nn.Conv2d(32, 64, 3, stride=2, padding=1),
            nn.ReLU(),
            nn.Conv2d(64, 128, 3, stride=2, padding=1),
            nn.ReLU(),
            nn.Flatten(),
            nn.Linear(128 * 4 * 4, 512),
            nn.ReLU(),
            nn.Linear(512, dim),
        )

    def forward(self, img: torch.Tensor) -> torch.Tensor:
        return nn.functional.normalize(self.net(img * 2.0 - 1.0), dim=-1)


@dataclass(frozen=True)
class Eye:
    """How training sees a material: parameters -> image embedding, and text embeddings in the same space."""

    see: Callable[[torch.Tensor], torch.Tensor]
    text: Callable[[torch.Tensor], torch.Tensor]
    identity: str  # recorded in config.json: "regression", "clip" or "tower:<weights sha256>"


class Autoencoder(nn.Module):
    """The paper's autoencoder: ReLU MLP down to a sigmoid 8-value latent, mirrored decoder."""

    def __init__(self, dims: Sequence[int], text_dim: int | None = None, residual: bool = False) -> None:
        super().__init__()
        self.enc = nn.ModuleList(nn.Linear(a, b) for a, b in zip(dims[:-1], dims[1:], strict=True))
        r = list(reversed(dims))
        r[-1] = text_dim or dims[0]
        self.dec = nn.ModuleList(nn.Linear(a, b) for a, b in zip(r[:-1], r[1:], strict=True))
        self.text_dim = r[-1]
        self.residual = residual

    def encode(self, z: torch.Tensor) -> torch.Tensor:
        x = z
        for i, layer in enumerate(self.enc):
            x = layer(x)
            if i < len(self.enc) - 1:
                x = torch.relu(x)
        if self.residual:
            x = x + torch.logit(z[:, FeatureLayout(self.text_dim).base].clamp(0.02, 0.98))
        return torch.sigmoid(x)

    def decode(self, m: torch.Tensor) -> torch.Tensor:
        for i, layer in enumerate(self.dec):
            m = layer(m)
            if i < len(self.dec) - 1:
                m = torch.relu(m)
        return m
