"""Entries from the refractiveindex.info catalogue's compounds and the curated rows, and each name's spelling
variants."""

from __future__ import annotations

import csv
import re
from pathlib import Path

from ..optics_build import optics_for, read_catalog
from ..wordnet import clean, definitions, read_wordnet
from .sources import CLOSED, CURATED, KIND_PARENT, SPELLINGS, Entry, is_compound
from .wordnet_entries import CRYSTAL_PARENT, FLUID


def fluid_names(folder: Path) -> frozenset[str]:
    """Names whose first WordNet sense's definition makes them a gas, a liquid or a solution ("carbon dioxide")."""
    syn, first, _ = read_wordnet(folder)
    defs = definitions(folder)
    return frozenset(clean(lemma) for lemma, off in first.items() if off in syn and FLUID.search(defs[off]))


#: Halides: the catalogue's clear crystals (calcium, magnesium and barium fluoride, potassium chloride: the
#: optical window crystals; a halide WordNet defines - sodium chloride, "a white crystalline solid" - comes from
#: WordNet first). Its other compounds - oxides, nitrides, carbides, sulfides - are seen as ceramics and powders
#: (silicon nitride, aluminium nitride), whatever the clear films the database measured.
HALIDE = re.compile(r"[a-z]*(fluoride|chloride|bromide|iodide)")


def catalogue_entries(db: Path, fluids: frozenset[str]) -> list[Entry]:
    """The refractiveindex.info catalogue's compounds (``main`` shelf books named by a compound name:
    "calcium fluoride", "aluminium nitride", "titanium nitride") as names of their own, typed by their measured
    optics: a metal's page makes a metal; a halide (:data:`HALIDE`) whose ``k`` at 550 nm is below 0.001 is the
    clear crystal the database measured (:data:`CRYSTAL_PARENT`), any other compound the opaque ceramic. A name
    WordNet defines as a gas or a liquid (``fluids``: "carbon dioxide") names no surface."""
    books, _ = read_catalog(db)
    names = [n for b in books if b.shelf == "main" for n in b.names]
    names = [n for n in names if is_compound(n) and re.fullmatch(r"[a-z][a-z -]*[a-z]", n) and n not in fluids]
    measured = optics_for(db, names)
    out: list[Entry] = []
    for name in names:
        o = measured.get(name)
        if o is None:
            continue
        clear = o.kind == "dielectric" and o.k550 < 1e-3 and bool(HALIDE.fullmatch(name.split()[-1]))
        material = "metal" if o.kind == "metal" else CRYSTAL_PARENT if clear else KIND_PARENT["dielectric"]
        how = "a metal" if o.kind == "metal" else "a clear halide crystal" if clear else "a ceramic compound"
        note = f"{o.page}: measured {how}"
        source = "refractiveindex.info catalogue: " + o.page.removeprefix("refractiveindex.info ")
        out.append(Entry(name, [], material, "", "material", "", source, optics=name, kind_note=note))
    return out


def curated_entries() -> list[Entry]:
    lines = [ln for ln in CURATED.read_text(encoding="utf-8").splitlines() if ln and not ln.startswith("#")]
    return [
        Entry(
            r["name"].lower(),
            [a.strip().lower() for a in r["aliases"].split("|") if a.strip()],
            r["material"],
            r["color"],
            r["role"],
            r["ior"],
            "curated (curated_lexicon.tsv): " + r["source"],
            optics=(r.get("optics") or "").strip().lower(),
            finishes=tuple(w for w in (r.get("finishes") or "").split("|") if w),
        )
        for r in csv.DictReader(lines, delimiter="\t")
    ]


def variants(name: str) -> list[str]:
    """Spelling variants of ``name``: word-level British/American swaps, hyphenated/spaced/closed compounds."""
    out = {name}
    for a, b in SPELLINGS:
        for v in list(out):
            words = v.split(" ")
            if a in words or b in words:
                out.add(" ".join(b if w == a else a if w == b else w for w in words))
    for v in list(out):
        words = v.split(" ")
        if len(words) == 2:
            out.add("-".join(words))
            if words[1] in CLOSED:
                out.add("".join(words))
        if "-" in v and " " not in v:
            out.add(v.replace("-", " "))
    out.discard(name)
    return sorted(out)
