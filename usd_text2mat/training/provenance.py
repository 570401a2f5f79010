"""Provenance of trained artefacts: which code made them."""

from __future__ import annotations

import hashlib
from pathlib import Path

__all__ = ["TRAINING_CODE", "code_hash"]

#: The modules (paths under the package) whose code decides a training run's data and weights (hashed into
#: config.json as code_hash).
TRAINING_CODE = (
    "training/dataset.py",
    "training/train.py",
    "training/configs.py",
    "training/networks.py",
    "training/export.py",
    "predictors/learned.py",
    "predictors/learned_model.py",
    "predictors/features.py",
    "predictors/retrieval.py",
    "predictors/prompt.py",
    "predictors/prompt_words.py",
    "predictors/colour_words.py",
    "render/ball.py",
    "materials/finishes.py",
    "materials/finish_table.py",
    "core/params.py",
    "materials/limits.py",
    "materials/lexicon.py",
    "materials/objects.py",
    "materials/translations.py",
    "materials/row_table.py",
    "text/inflection.py",
    "training/tower.py",
)


def code_hash() -> str:
    """Identity of the training code: sha256 of :data:`TRAINING_CODE`'s source, 16 hex digits."""
    h = hashlib.sha256()
    for name in TRAINING_CODE:
        h.update(name.encode() + b"\0" + (Path(__file__).resolve().parent.parent / name).read_bytes())
    return h.hexdigest()[:16]
