"""The default model's input row: the prompt and mean modifier embeddings, the retrieved base (the nearest
materials' 8 learned values, finishes applied, similarity-weighted) and its best similarity."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from ..core.params import LEARNED_FIELDS, MaterialParams
from ..materials.finishes import Finish, apply_finishes

__all__ = ["F32", "LOOKUP_TEMPERATURE", "FeatureLayout", "blended_base", "features", "softmax_weights"]

#: Similarity temperature of the looked-up values' weighted sums (weights = softmax(sim / T)).
LOOKUP_TEMPERATURE = 0.05
F32 = npt.NDArray[np.float32]


@dataclass(frozen=True)
class FeatureLayout:
    """Columns of a ``features`` model's input row, in order: the prompt embedding, the mean modifier
    embedding (``text_dim`` each), the retrieved base (the 8 learned values) and its best similarity.
    :func:`features` writes rows in this layout; :meth:`LearnedModel.latent` and training read them by name."""

    text_dim: int

    @property
    def prompt(self) -> slice:
        return slice(0, self.text_dim)

    @property
    def modifiers(self) -> slice:
        return slice(self.text_dim, 2 * self.text_dim)

    @property
    def embeddings(self) -> slice:
        """Both embeddings (where training adds noise)."""
        return slice(0, 2 * self.text_dim)

    @property
    def base(self) -> slice:
        return slice(2 * self.text_dim, 2 * self.text_dim + len(LEARNED_FIELDS))

    @property
    def similarity(self) -> int:
        return 2 * self.text_dim + len(LEARNED_FIELDS)

    @property
    def width(self) -> int:
        return self.similarity + 1


def softmax_weights(similarities: Sequence[float]) -> list[float]:
    """Weights softmax(similarity / :data:`LOOKUP_TEMPERATURE`), summing to 1 (every looked-up blend)."""
    m = max(similarities)
    ex = [math.exp((s - m) / LOOKUP_TEMPERATURE) for s in similarities]
    total = sum(ex)
    return [x / total for x in ex]


def blended_base(
    candidates: Sequence[tuple[str, float]], params: dict[str, MaterialParams], fins: Sequence[Finish], k: int
) -> tuple[list[float], float]:
    """The retrieved base: the ``k`` most similar distinct nouns' learned values (finishes applied), blended
    with weights softmax(similarity / LOOKUP_TEMPERATURE); and the best similarity. ``k = 1`` is the nearest."""
    best: dict[str, float] = {}
    for name, sim in candidates:
        if sim > best.get(name, -9.0):
            best[name] = sim
    top = sorted(best.items(), key=lambda x: -x[1])[: max(1, k)]
    out = [0.0] * len(LEARNED_FIELDS)
    for (name, _), wi in zip(top, softmax_weights([s for _, s in top]), strict=True):
        p0 = apply_finishes(params[name], list(fins))
        for j, f in enumerate(LEARNED_FIELDS):
            out[j] += wi * float(getattr(p0, f))
    return out, top[0][1]


def features(z_prompt: F32, z_mods: F32, base: F32, sim: F32) -> F32:
    """The default model's input rows, in :class:`FeatureLayout` order."""
    layout = FeatureLayout(z_prompt.shape[1])
    out = np.empty((len(z_prompt), layout.width), np.float32)
    out[:, layout.prompt], out[:, layout.modifiers] = z_prompt, z_mods
    out[:, layout.base], out[:, layout.similarity] = base, sim
    return out
