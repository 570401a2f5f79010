"""The training configurations: the paper's (``paper``) and ours (``default``), each a :class:`TrainConfig`
recorded in the model's config.json."""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["CONFIGS", "TrainConfig"]


@dataclass(frozen=True)
class TrainConfig:
    """Hyper-parameters of one training run (recorded in config.json)."""

    name: str
    encoder_dims: tuple[int, ...] = (384, 256, 128, 64, 32, 8)
    lr: float = 1e-4
    lr_schedule: str = "constant"  # or "cosine"
    weight_decay: float = 0.0
    param_weight: float = 1.0
    text_weight: float = 1.0
    image_weight: float = 1.0
    sim_weight: float = 1.0
    embed_noise: float = 0.0  # Gaussian noise on input embeddings (robustness to unseen words)
    batch: int = 256
    semi_steps: int = 1200
    unsup_steps: int = 200
    image_steps: int = 400
    composed: int = 8000
    random_renders: int = 2000
    random_weight: float = 0.25
    input: str = "prompt"  # "features": prompt + modifier embeddings + retrieved base (learned.features)
    residual: bool = False  # add the network's output to the logit of the retrieved base
    image_every: int = 1  # compute the image-embedding and similarity terms every N steps
    loo: float = 0.5  # features: share of samples whose base comes from the nearest *other* noun
    finish_drop: float = 0.5  # features: share of known finishes left out of the base (learned instead)
    base_k: int = 1  # features: nearest nouns blended into the base (learned.blended_base)
    tower: bool = False  # image terms through the shipped material tower in the studio (else a CNN fit per run)


CONFIGS: dict[str, TrainConfig] = {
    # The paper: MLP autoencoder, ReLU, sigmoid latent, Adam 1e-4, the four loss terms weighted equally; its
    # image terms see renders in the studio through the contrastively trained material tower (CLIP's role).
    "paper": TrainConfig("paper", tower=True),
    # Ours: same network and losses; a higher, decaying learning rate, the parameter loss weighted up and
    # input-embedding noise (see docs/learned_model.md for what each change bought on held-out words).
    "default": TrainConfig(
        "default",
        encoder_dims=(777, 256, 128, 64, 32, 8),
        lr=2e-3,
        lr_schedule="cosine",
        param_weight=4.0,
        embed_noise=0.03,
        semi_steps=3000,
        unsup_steps=300,
        random_weight=0.1,
        input="features",
        residual=True,
        image_every=4,
    ),
}
