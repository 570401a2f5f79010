"""How far can naming go with perfect eyes? Zero-shot naming of the validation materials from their *exact*
parameters, by the parameters each candidate name's MiniLM embedding predicts from the tower's training nouns.

    .venv/bin/python bench/tower_oracle.py

For every validation material (``tower.tower_split``), the candidate names are ranked by the weighted squared
distance between its true renderer parameters and the parameters predicted for each name - by ridge regression
from the training nouns' embeddings (two strengths) or by the nearest training noun's parameters. Top-5 above what
the tower gets from renders would say the tower, not the text side, is what limits zero-shot.
"""

from __future__ import annotations

import numpy as np

from usd_text2mat.materials import knowledge
from usd_text2mat.render.ball import params_tensor
from usd_text2mat.text.encode import embed_cached, get_encoder
from usd_text2mat.training.tower import tower_split

#: Per-column weights of the parameter distance (PARAM_ORDER: 8 learned values, RGB, transmission, IOR).
WEIGHTS = np.array([1, 1, 0.5, 0.3, 0.5, 0.3, 0.5, 0.5, 1.5, 1.5, 1.5, 1, 1])


def top5(true: np.ndarray, predicted: np.ndarray) -> float:
    d = (((true[:, None, :] - predicted[None]) * WEIGHTS[: true.shape[1]]) ** 2).sum(-1)
    return float(((d < d.diagonal()[:, None]).sum(1) < 5).mean())


def main() -> int:
    split = tower_split()
    entries = {e.name: e for e in knowledge.index_entries()}
    enc = get_encoder("minilm")
    train, names = list(split.train_nouns), list(split.validation_names)
    z_train, z_val = embed_cached(enc, train, False), embed_cached(enc, names, False)
    p_train = params_tensor([entries[n].params for n in train]).numpy()
    p_val = params_tensor([entries[n].params for n in names]).numpy()
    print(f"| naming {len(names)} validation materials from exact parameters | top-5 |\n|---|---|")
    x = np.c_[z_train, np.ones(len(z_train))]
    for lam in (0.3, 3.0):
        w = np.linalg.solve(x.T @ x + lam * np.eye(x.shape[1]), x.T @ p_train)
        print(f"| ridge regression, lambda {lam} | {top5(p_val, np.c_[z_val, np.ones(len(z_val))] @ w):.3f} |")
    print(f"| nearest training noun | {top5(p_val, p_train[np.argmax(z_val @ z_train.T, 1)]):.3f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
