"""The lexicon build's command: the lexicon, colour nouns, objects and substances written."""

from __future__ import annotations

import csv
import shutil
from pathlib import Path

from ...materials import knowledge
from ..relations_build import colour_nouns, object_rows, substance_rows
from .coverage import coverage_table, read_rows
from .rows import COLUMNS, build
from .sources import COLOUR_NOUNS_OUT, KNOWLEDGE, LICENSE_OUT, OBJECTS_OUT, OUT, SUBSTANCES_OUT


def main(argv: list[str]) -> int:
    if argv == ["--coverage"]:
        print(coverage_table(read_rows()))
        return 0
    if len(argv) != 2 or not (Path(argv[0]) / "data.noun").is_file():
        print("usage: python -m usd_text2mat.training.lexicon_build WORDNET_DICT DATA")
        print("  WORDNET_DICT: a folder with data.noun; DATA: a folder holding refractiveindex/database")
        return 2
    folder = Path(argv[0])
    db = Path(argv[1]) / "refractiveindex" / "database"
    if not (db / "catalog-nk.yml").is_file():
        print(f"no refractiveindex.info database at {db}: expected catalog-nk.yml there")
        return 2
    rows = build(folder, db)
    with OUT.open("w", encoding="utf-8", newline="") as fh:
        fh.write("# Material lexicon, built by python -m usd_text2mat.training.lexicon_build (see SOURCES.md)\n")
        w = csv.writer(fh, delimiter="\t", lineterminator="\n")
        w.writerow(COLUMNS)
        w.writerows(rows)
    with COLOUR_NOUNS_OUT.open("w", encoding="utf-8", newline="") as fh:
        fh.write("# Colour names that name a thing first (WordNet 3.1 first noun sense; lexicon_build.colour_nouns)\n")
        w = csv.writer(fh, delimiter="\t", lineterminator="\n")
        w.writerow(["word", "lexname", "synset", "gloss"])
        w.writerows(colour_nouns(folder, set(knowledge.colors())))
    names = set(knowledge.material_nouns()) | {n for r in rows if r[4] == "material" for n in (r[0], *r[1].split("|"))}
    with OBJECTS_OUT.open("w", encoding="utf-8", newline="") as fh:
        fh.write("# Objects and the material they are usually made of (lexicon_build.object_rows; see SOURCES.md)\n")
        w = csv.writer(fh, delimiter="\t", lineterminator="\n")
        w.writerow(["object", "material", "color", "look", "source"])
        w.writerows(object_rows(folder, names - {""}))
    with SUBSTANCES_OUT.open("w", encoding="utf-8", newline="") as fh:
        fh.write("# Substances that are no metal (WordNet 3.1 first noun sense; relations_build.substance_rows)\n")
        w = csv.writer(fh, delimiter="\t", lineterminator="\n")
        w.writerow(["word", "lexname", "synset", "state"])
        w.writerows(substance_rows(folder, names - {""}))
    lic = folder.parent / "LICENSE"
    if lic.is_file():
        shutil.copyfile(lic, LICENSE_OUT)
    shutil.copyfile(db.parent / "LICENSE", KNOWLEDGE / "data" / "licenses" / "refractiveindex_LICENSE.txt")
    n = sum(1 + (len(r[1].split("|")) if r[1] else 0) for r in rows)
    print(f"wrote {OUT}: {len(rows)} entries, {n} names")
    print(coverage_table(rows))
    return 0
