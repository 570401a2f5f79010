"""The knowledge build's command: every source read and every packaged file written."""

from __future__ import annotations

import csv
import json
import shutil
import sys
from pathlib import Path

from .colours import colors, pointer_gamut
from .curated import curated, curated_lobes
from .physicallybased import physicallybased
from .presets import materialx_presets, openpbr_examples
from .prompts import mine_prompts
from .values import OUT

USAGE = "usage: python -m usd_text2mat.training.knowledge_build PATH_TO_SHARED_DATA (see the package docstring)"


def main(argv: list[str]) -> int:
    if len(argv) != 1:
        print(USAGE, file=sys.stderr)
        return 2
    root = Path(argv[0])
    OUT.mkdir(parents=True, exist_ok=True)
    mats = curated_lobes(physicallybased(root) + openpbr_examples(root) + materialx_presets(root) + curated())
    (OUT / "materials.json").write_text(json.dumps(mats, indent=1, sort_keys=True) + "\n")
    with open(OUT / "colors.tsv", "w", newline="") as fh:
        w = csv.writer(fh, delimiter="\t", lineterminator="\n")
        # r g b: the surface reflectance; display_*: the named colour itself; metal_*: the F0 it gives a metal
        head = ["name", "r", "g", "b", "display_r", "display_g", "display_b", "metal_r", "metal_g", "metal_b"]
        w.writerow([*head, "source"])
        w.writerows(colors(root, mats))
    shutil.copy(root / "ior/mitsuba3_ior_table.tsv", OUT / "ior.tsv")
    pointer_gamut(OUT / "pointer_gamut.tsv")
    # NLTK tagger (zipped, as nltk.data expects) + sentence splitter, used by the paragraph parser.
    nl = OUT / "nltk_data"
    if nl.exists():
        shutil.rmtree(nl)
    (nl / "taggers").mkdir(parents=True)
    shutil.copy(root / "nltk_data/taggers/averaged_perceptron_tagger_eng.zip", nl / "taggers")
    shutil.copytree(root / "nltk_data/tokenizers/punkt_tab", nl / "tokenizers/punkt_tab")
    # Lancaster perceptual norms: keep the columns the concreteness screen uses.
    with (
        open(root / "norms/lancaster_sensorimotor_norms_subset.csv", newline="") as fh,
        open(OUT / "perceptual_norms.tsv", "w", newline="") as out,
    ):
        w = csv.writer(out, delimiter="\t", lineterminator="\n")
        w.writerow(["word", "visual", "haptic", "max_perceptual"])
        for rec in csv.DictReader(fh):
            w.writerow([rec["Word"].lower(), rec["Visual"], rec["Haptic"], rec["Max_perceptual"]])
    lic = OUT / "licenses"
    lic.mkdir(exist_ok=True)
    for src, dst in [
        ("physicallybased/LICENSE_CC0.txt", "physicallybased_CC0.txt"),
        ("physicallybased/SOURCE.txt", "physicallybased_SOURCE.txt"),
        ("materialx_presets/LICENSE_Apache-2.0.txt", "materialx_Apache-2.0.txt"),
        ("materialx_presets/SOURCE.txt", "materialx_SOURCE.txt"),
        ("openpbr_examples/LICENSE.txt", "openpbr_Apache-2.0.txt"),
        ("openpbr_examples/SOURCE.txt", "openpbr_SOURCE.txt"),
        ("colors/SOURCE_AND_LICENSE.txt", "colors_SOURCE_AND_LICENSE.txt"),
        ("ior/SOURCE.txt", "ior_SOURCE.txt"),
        ("norms/SOURCE_AND_LICENSE.txt", "norms_SOURCE_AND_LICENSE.txt"),
        ("nltk_data/DATASET-LICENSES.md", "nltk_data_DATASET-LICENSES.md"),
    ]:
        shutil.copy(root / src, lic / dst)
    mined = mine_prompts(root, {n for r in mats for n in [r["name"], *r["aliases"]] if " " not in n})
    with open(OUT / "mined_prompts.tsv", "w", newline="") as fh:
        w = csv.writer(fh, delimiter="\t", lineterminator="\n")
        w.writerow(["prompt", "count", "source"])
        w.writerows(mined)
    shutil.copy(root / "gutenberg/README", lic / "gutenberg_README.txt")
    nouns = {r["name"] for r in mats}
    print(f"mined prompts: {len(mined)} adjective+noun phrases from {root / 'gutenberg'}")
    print(f"materials: {len(mats)} rows, {len(nouns)} distinct nouns; colours written to {OUT}")
    return 0
