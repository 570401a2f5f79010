"""Entries -> ``lexicon.tsv`` rows, each value from the most specific source that has it."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from ...core.params import MaterialParams
from ...materials import knowledge
from ...materials.finishes import FINISHES, finish_for
from ...materials.limits import compose, plausible
from ..appearance_build import Look, Named, look_of
from ..optics_build import Optics, optics_for
from .adjectives import material_adjectives
from .catalogue import catalogue_entries, curated_entries, fluid_names, variants
from .sources import KIND_PARENT, Entry, is_compound
from .wordnet_entries import wordnet_entries

COLUMNS = ["name", "aliases", "material", "color", "role", "ior", "kind", "source", "f0", "finishes",
           "kind_source", "color_source", "ior_source", "finish_source"]  # fmt: skip


KB_SOURCE = "knowledge base (the name's own materials.json row)"


#: Crystals that "X glass" names as the synthetic crystal ("sapphire glass": watch crystals are corundum).
CRYSTALS = frozenset("sapphire quartz diamond spinel corundum".split())


def _optics_names(e: Entry) -> list[str]:
    """The names to look a lexicon entry up by in the refractiveindex.info catalogue: its curated book name, else
    its names and spelling variants, and for "X glass" the crystal X (a crystal named with glass is the synthetic
    crystal: sapphire glass)."""
    if e.optics:
        return [e.optics]
    names = [n for n in (e.name, *e.aliases) for n in (n, *variants(n))]
    return names + [n.removesuffix(" glass") for n in names if n.removesuffix(" glass") in CRYSTALS]


def build(folder: Path, optics_db: Path) -> list[list[str]]:
    entries = knowledge.index_entries()
    kb_params = {e.name: e.params for e in entries}
    kb_names = {n: e.name for e in entries for n in (e.name, *e.aliases)}
    rows: list[list[str]] = []
    taken: set[str] = set()
    colors = knowledge.colors()
    finish_words = {w for f in FINISHES for w in (f.word, *f.synonyms)}
    excluded = finish_words - set(kb_names)
    colour_words = set(colors) - set(kb_names)
    lexicon = curated_entries() + wordnet_entries(folder, kb_params, set(kb_names), excluded, colour_words)
    lexicon += catalogue_entries(optics_db, fluid_names(folder))
    lexicon += material_adjectives(folder, kb_names, set(kb_names) | colour_words | finish_words)
    measured = optics_for(optics_db, sorted({n for e in lexicon for n in _optics_names(e)}))
    for e in lexicon:
        if e.material not in kb_params:
            e.material = kb_names.get(e.material, e.material)
        if e.material not in kb_params:
            raise SystemExit(f"lexicon row {e.name!r}: material {e.material!r} is not a knowledge-base name")
        if e.color and e.color not in colors:
            raise SystemExit(f"lexicon row {e.name!r}: colour {e.color!r} is not in the colour table")
        names = [n for n in dict.fromkeys([e.name, *e.aliases]) if n not in taken]
        names += [v for n in list(names) for v in variants(n) if v not in taken and v not in names]
        names = list(dict.fromkeys(names))
        if not names:
            continue
        taken.update(names)
        if e.role != "material":
            rows.append([names[0], "|".join(names[1:]), e.material, e.color, e.role, e.ior, "pigment", e.source]
                        + [""] * 6)  # fmt: skip
            continue
        rows.append(_row(e, names, kb_params, measured))
    return rows


def _row(e: Entry, names: list[str], kb_params: dict[str, MaterialParams], measured: dict[str, Optics]) -> list[str]:
    """One material row: names, the parent, and the name's own look with each value's source."""
    own = [measured[n] for n in _optics_names(e) if n in measured]
    # "X glass" names the crystal X only when X is a dielectric ("cobalt glass" is glass tinted by cobalt)
    optics = next((o for o in own if o.kind == "dielectric" or o.name in (e.name, *e.aliases, e.optics)), None)
    material = e.material
    if optics is not None and (optics.kind == "metal") != kb_params[material].is_metal:
        material = KIND_PARENT[optics.kind]  # the measured optics type the name, not its nearest neighbour
    elif optics is None and kb_params[material].is_metal and is_compound(e.name) and not e.curated:
        material = KIND_PARENT["dielectric"]
    if material in names:  # a knowledge-base name: its own row is its look
        look = Look(plausible(kb_params[material]).kind, e.color, None, e.ior, e.finishes, *[KB_SOURCE] * 4)
    else:
        named = Named(kb_params[material], e.color, e.source.removeprefix("curated (curated_lexicon.tsv): "), e.ior,
                      e.finishes, e.gloss, e.plant, e.own_colour, e.colour_gloss)  # fmt: skip
        look = look_of(named, optics)
    if material != e.material and look.kind_source == "parent":
        look = replace(look, kind_source=f"the name: a chemical compound, not a metal (was '{e.material}')")
    elif e.kind_note and look.kind_source == "parent":
        look = replace(look, kind_source=e.kind_note)
    if e.color and not _compose_keeps_kind(kb_params[material], e.color, e.finishes):
        raise SystemExit(f"lexicon row {e.name!r}: colour {e.color!r} would change its kind ({look.kind})")
    f0 = " ".join(f"{x:g}" for x in look.f0) if look.f0 else ""
    sources = [look.kind_source, look.color_source, look.ior_source, look.finish_source]
    return [names[0], "|".join(names[1:]), material, look.color, e.role, look.ior, look.kind, e.source, f0,
            "|".join(look.finishes), *sources]  # fmt: skip


def _compose_keeps_kind(parent: MaterialParams, color: str, finishes: tuple[str, ...]) -> bool:
    fins = [f for f in (finish_for(w) for w in finishes) if f is not None]
    return compose(parent, color, fins).kind == compose(parent, None, fins).kind
