"""Prompts mined from the public-domain novels for the unsupervised stage (perceptual-norm screened)."""

from __future__ import annotations

import csv
import re
from pathlib import Path

#: Concreteness screen for mined prompts (Lancaster norms, 0-5): the noun must be strongly perceptual and the
#: adjective must describe something seen or touched. The paper screens Brysbaert concreteness >= 4.5 of 5.
MIN_NOUN_PERCEPTUAL = 3.5


MIN_ADJ_SENSORY = 3.0


def mine_prompts(root: Path, nouns: set[str]) -> list[list[str]]:
    """Adjective + material-noun phrases from the public-domain novels, screened for concreteness.

    NLTK sentence split, POS tagging and a chunk grammar (``JJ+ NN``); only phrases whose noun is a
    knowledge-base material and whose words pass the Lancaster perceptual screen are kept.
    """
    import nltk
    from nltk.tag.perceptron import PerceptronTagger
    from nltk.tokenize import PunktTokenizer

    nltk.data.path.insert(0, str(root / "nltk_data"))
    splitter, tagger = PunktTokenizer("english"), PerceptronTagger()
    chunker = nltk.RegexpParser("NP: {<JJ>+<NN|NNS>}")
    norms: dict[str, tuple[float, float, float]] = {}
    with open(root / "norms/lancaster_sensorimotor_norms_subset.csv", newline="") as fh:
        for rec in csv.DictReader(fh):
            norms[rec["Word"].lower()] = (float(rec["Visual"]), float(rec["Haptic"]), float(rec["Max_perceptual"]))
    word_re = re.compile(r"[A-Za-z]+(?:-[A-Za-z]+)*|[^\sA-Za-z]")
    plural = {n + "s": n for n in nouns} | {n + "es": n for n in nouns}
    counts: dict[str, int] = {}
    sources: dict[str, str] = {}
    for book in sorted((root / "gutenberg").glob("*.txt")):
        text = book.read_text(encoding="utf-8", errors="replace")
        for sent in splitter.tokenize(" ".join(text.split())):
            low = sent.lower()
            if not any(n in low for n in (" " + w for w in nouns)) and not any(low.startswith(w) for w in nouns):
                continue
            toks = word_re.findall(sent)
            if not (set(t.lower() for t in toks) & (nouns | set(plural))):
                continue
            for sub in chunker.parse(tagger.tag(toks)).subtrees(lambda t: t.label() == "NP"):
                words = [w.lower() for w, _ in sub.leaves()]
                noun = plural.get(words[-1], words[-1])
                if noun not in nouns or norms.get(noun, (0, 0, 0))[2] < MIN_NOUN_PERCEPTUAL:
                    continue
                adjs = [a for a in words[:-1] if max(norms.get(a, (0, 0, 0))[:2]) >= MIN_ADJ_SENSORY]
                if not adjs:
                    continue
                phrase = " ".join(adjs[-2:] + [noun])
                counts[phrase] = counts.get(phrase, 0) + 1
                sources.setdefault(phrase, book.name)
    return [[p, str(c), sources[p]] for p, c in sorted(counts.items())]
