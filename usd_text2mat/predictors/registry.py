"""Predictors by name (``--predictor``), each built once per process, and :func:`predict`.

Above both predictor modules (:mod:`.predictors` for retrieval, :mod:`.learned` for the autoencoder), so
neither imports the other's registry.
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Sequence
from typing import Any

from ..core.errors import InputError
from ..core.params import MaterialPrediction
from .learned import LearnedPredictor
from .retrieval import Predictor, RetrievalPredictor

__all__ = ["DEFAULT_PREDICTOR", "PREDICTORS", "get_predictor", "predict"]


def _learned(model: str) -> Callable[..., Predictor]:
    def make(**kwargs: Any) -> Predictor:
        return LearnedPredictor(model, **kwargs)

    return make


#: Predictor names for ``--predictor``: ``learned`` (our training config), ``paper`` (the paper's
#: configuration) and ``retrieval``; ``learned:DIR`` loads a model folder written by ``usd-text2mat train``.
PREDICTORS: dict[str, Callable[..., Predictor]] = {
    "retrieval": RetrievalPredictor,
    "learned": _learned("default"),
    "paper": _learned("paper"),
}
DEFAULT_PREDICTOR = "learned"
_CACHE: dict[tuple[str, str | None], Predictor] = {}
_LOCK = threading.Lock()


def get_predictor(name: str | None = None, chroma_url: str | None = None) -> Predictor:
    """The named predictor, built once per process."""
    name = name or DEFAULT_PREDICTOR
    if name.startswith("learned:"):
        key = (name, chroma_url)
        with _LOCK:
            if key not in _CACHE:
                _CACHE[key] = _learned(name.partition(":")[2])(chroma_url=chroma_url)
            return _CACHE[key]
    if name not in PREDICTORS:
        raise InputError(f"unknown predictor {name!r}; expected one of {sorted(PREDICTORS)}")
    key = (name, chroma_url)
    with _LOCK:
        if key not in _CACHE:
            _CACHE[key] = PREDICTORS[name](chroma_url=chroma_url)
        return _CACHE[key]


def predict(
    prompts: Sequence[str] | str, predictor: str | None = None, chroma_url: str | None = None
) -> list[MaterialPrediction]:
    """Predict one material per prompt.

    >>> [p.name for p in predict(["polished brass"])]
    ['Polished_Brass']
    """
    if isinstance(prompts, str):
        prompts = [prompts]
    return get_predictor(predictor, chroma_url).predict(list(prompts))
