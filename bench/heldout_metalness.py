"""Predicted metalness of bare held-out nouns, with the restricted knowledge evaluation gives every predictor.

    .venv/bin/python bench/heldout_metalness.py [--models paper default] [--part validation]

For each model (and retrieval), every bare noun of the part is predicted the way ``usd-text2mat eval`` predicts it
(a Chroma store, vocabulary and lexicon of training words only) and its ``base_metalness`` printed next to the
target's. Shows *where* a metal AUC comes from: which unseen metals a model calls metals.
"""

from __future__ import annotations

import argparse

from usd_text2mat.materials import knowledge
from usd_text2mat.materials.lexicon import lexicon
from usd_text2mat.predictors.learned import LearnedPredictor
from usd_text2mat.predictors.retrieval import Predictor, RetrievalPredictor
from usd_text2mat.text.encode import default_encoder
from usd_text2mat.text.vectordb import memory_db
from usd_text2mat.training import dataset
from usd_text2mat.training.evaluate import knowledge_vocabulary


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--models", nargs="+", default=["paper", "default"])
    ap.add_argument("--part", choices=dataset.SPLITS, default="validation")
    a = ap.parse_args()
    split = dataset.word_split()
    enc = default_encoder()
    train, banned = knowledge_vocabulary(split)
    db = memory_db(enc, train, exclude=banned)
    lex = lexicon().restricted(split.train_nouns, banned)
    lookup = split.train_forms.get
    preds: dict[str, Predictor] = {
        "retrieval": RetrievalPredictor(enc, db=db, entries=train, finish_lookup=lookup, lex=lex)
    }
    for m in a.models:
        preds[m] = LearnedPredictor(m, enc, db=db, entries=train, finish_lookup=lookup, lex=lex)
    entries = {e.name: e for e in knowledge.index_entries()}
    nouns = list(split.nouns(a.part))
    got = {name: [r.params.base_metalness for r in p.predict(nouns)] for name, p in preds.items()}
    print("| noun | target | " + " | ".join(got) + " |\n|---|---|" + "---|" * len(got))
    for i, n in enumerate(nouns):
        print(
            f"| {n} | {entries[n].params.base_metalness:.2f} | "
            + " | ".join(f"{v[i]:.2f}" for v in got.values())
            + " |"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
