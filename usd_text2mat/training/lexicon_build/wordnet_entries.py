"""WordNet 3.1's material nouns as entries: each under its nearest knowledge-base material, gems and
crystals by their gloss's clarity, two-word compounds."""

from __future__ import annotations

import re
from collections import deque
from collections.abc import Iterator
from pathlib import Path

from ...core.params import MaterialParams
from ...materials.limits import plausible
from ..wordnet import METAL_ROOTS, Synsets, clean, colour_adjectives, definitions, read_wordnet
from .sources import (
    KIND_PARENT,
    MATERIAL_LEXNAMES,
    PHRASE_WORDS,
    PLANT_LEXNAME,
    ROOTS,
    SKIP,
    SUBSTANCE_LEXNAME,
    WOOD_ROOT,
    Entry,
    is_compound,
)


def wordnet_entries(
    folder: Path, kb_params: dict[str, MaterialParams], kb: set[str], excluded: set[str], colours: set[str]
) -> list[Entry]:
    """Entries under :data:`ROOTS`, then the chemical compounds (:func:`compound_entries`); ``excluded`` single
    words (finish words) never name one alone, nor a ``colours`` word unless this material is its first noun
    sense ("cinnabar" is the mineral first). A mineral whose definition makes it a gem (:func:`is_gem`) is a
    transparent gem, whatever its nearest knowledge-base material."""
    syn, first, other = read_wordnet(folder)
    defs = definitions(folder)
    colour_adj = colour_adjectives(folder)
    opaque = {n for n, p in kb_params.items() if plausible(p).kind == "dielectric"}
    under: dict[str, str] = {}  # synset -> root offset
    for off, _, _ in ROOTS:
        todo = [off]
        while todo:
            o = todo.pop()
            if o in under:
                continue
            under[o] = off
            todo += syn[o][3]
    default = {off: noun for off, _, noun in ROOTS}
    root_name = {off: lemma for off, lemma, _ in ROOTS}
    out: list[Entry] = []
    for off, root in under.items():
        lex, lemmas, _, _, gloss = syn[off]
        if lex not in MATERIAL_LEXNAMES and not (lex == PLANT_LEXNAME and root == WOOD_ROOT):
            continue  # WordNet files timbers under noun.plant ("oak: the hard durable wood of any oak")
        names = []
        for lemma in lemmas:
            name = clean(lemma)
            if name in SKIP or not re.fullmatch(r"[a-z][a-z' -]*[a-z]", name):
                continue
            if set(re.split(r"[ -]", name)) & PHRASE_WORDS:
                continue  # "ace of clubs", "bricks and mortar", "roofing material": phrases, not names
            if " " not in name and "-" not in name and name not in kb:
                # a lone word names this material only when that is what the word means: not a chemical symbol,
                # not also an adjective or verb ("bitter", "render"), colour or finish ("rose", "pale"), and this
                # sense (or its tree) is the word's first
                sense = first.get(lemma.lower())
                if (name in colours or name in colour_adj) and name not in excluded and sense == off:
                    pass  # a colour name whose first sense is this material ("cinnabar"): the thing itself
                elif len(name) < 4 or name in excluded or name in colours:
                    continue
                elif name in other and not (root in METAL_ROOTS and sense == off):
                    continue  # a verb made from a metal's name keeps the name ("solder")
                if sense is None or not (sense in under or syn[sense][0] == PLANT_LEXNAME):
                    continue
            names.append(name)
        if not names:
            continue
        material, via = _nearest_kb(off, syn, first, kb, under, default[root])
        note = ""
        if root in GEM_ROOTS and material in opaque and material not in names and is_gem(defs[off]):
            material, via = GEM_PARENT, f"knowledge-base '{GEM_PARENT}' (a gem: transparent)"
            note = f"WordNet definition: {defs[off][:100]} (a gem: transparent)"
        elif root in GEM_ROOTS and material not in opaque and material not in names:
            said = _clarity(off, syn, defs, under)
            if said is not None and said[1] != "transparent":  # "a translucent red variety of chalcedony"
                material, via = STONE_PARENT, f"knowledge-base '{STONE_PARENT}' ({said[1]}: not clear)"
                note = f"WordNet definition: {said[0][:100]} ({said[1]}: not clear)"
        source = f"WordNet 3.1 noun {lemmas[0]} ({off}): {gloss[:90]}; under {root_name[root]}; values: {via}"
        own = [n for n in names if first.get(n.replace(" ", "_")) == off]
        colour = next((n for n in own if n in colours), "")
        adj = next((colour_adj[n] for n in own if n in colour_adj), "")
        out.append(Entry(names[0], names[1:], material, "", "material", "", source, gloss, lex == PLANT_LEXNAME,
                         own_colour=colour, colour_gloss=adj, kind_note=note))  # fmt: skip
    out += compound_entries(syn, first, defs, under, other, colours)
    return out


#: Roots whose names a definition may make a gem ("a pale green variety of chrysolite; used as a gemstone").
GEM_ROOTS = frozenset({"14720954", "14723913", "14686753"})  # rock, gem, mineral


#: The parent of a gem a definition names as one (the gem root's default), and of a clear compound or crystal.
GEM_PARENT = "quartz"


CRYSTAL_PARENT = "crystal"


_GEM = re.compile(r"\bgem(stone)?s?\b")


_NOT_CLEAR = re.compile(r"\b(opaque|translucent)\b")


_CLEAR = re.compile(r"\b(transparent|colorless|colourless)\b")


FLUID = re.compile(r"\b(gas|gaseous|liquid|solution)\b")


#: A compound's definition must name a solid form for the compound to name a surface.
_SOLID = re.compile(r"\b(powder|crystals?|crystalline|solid|pigment|abrasive|ceramic|refractory|mineral)\b")


#: The parent of a stone a definition calls translucent or opaque (the mineral and rock roots' default).
STONE_PARENT = "stone"


_CLARITY = re.compile(r"\b(opaque|translucent|transparent)\b")


def _clarity(off: str, syn: Synsets, defs: dict[str, str], under: dict[str, str]) -> tuple[str, str] | None:
    """The first definition up the synset's hypernyms (itself first, within the material roots) that says how
    clear the stone is, and what it says: ``opaque`` or ``translucent`` when it says either ("a milky or greyish
    translucent to transparent quartz": the typical piece is translucent), else ``transparent``; None when none
    says. Agate ("banded chalcedony") is translucent through chalcedony; amethyst ("a transparent purple variety
    of quartz") is clear."""
    for o in _upwards(off, syn, under):
        words = set(_CLARITY.findall(defs[o]))
        if words:
            return defs[o], next((w for w in ("opaque", "translucent") if w in words), "transparent")
    return None


def is_gem(definition: str) -> bool:
    """Whether a mineral's WordNet definition makes it a transparent gem: it is used or valued as a gem(stone),
    and nothing in it says opaque or translucent (jasper: "an opaque form of quartz"; opal: "a translucent
    mineral"; turquoise's gem is only in a quoted example, which :func:`~.wordnet.definitions` drops)."""
    return bool(_GEM.search(definition)) and not _NOT_CLEAR.search(definition)


def compound_entries(
    syn: Synsets, first: dict[str, str], defs: dict[str, str], under: dict[str, str], other: frozenset[str],
    colours: set[str],
) -> list[Entry]:  # fmt: skip
    """Chemical compounds WordNet files as substances under no material root ("zinc oxide: a white powder used as
    a pigment"), named by their compound name (:func:`is_compound`) where that sense is the name's first: a
    dielectric - clear (:data:`CRYSTAL_PARENT`) when the definition says transparent or colourless, else the
    opaque ceramic - with its gloss's colour. Only a compound its definition names as a solid (a powder, a
    crystal, a pigment...) names a surface; gases, liquids and solutions are left out."""
    out: list[Entry] = []
    for off, (lex, lemmas, _, _, gloss) in syn.items():
        if lex != SUBSTANCE_LEXNAME or off in under or FLUID.search(defs[off]) or not _SOLID.search(defs[off]):
            continue
        own = [clean(lem) for lem in lemmas if first.get(lem.lower()) == off]
        own = [n for n in own if re.fullmatch(r"[a-z][a-z -]*[a-z]", n)]
        if not any(" " in n and is_compound(n) for n in own):
            continue
        # its other names too ("zirconia"), a lone word only when it is no colour, adjective or verb
        names = [n for n in own if " " in n or (len(n) >= 4 and n not in colours and n not in other)]
        names = [n for n in names if not set(re.split(r"[ -]", n)) & PHRASE_WORDS]  # "flowers of zinc"
        material = CRYSTAL_PARENT if _CLEAR.search(defs[off]) else KIND_PARENT["dielectric"]
        note = f"WordNet definition: {defs[off][:100]} (a chemical compound: a dielectric)"
        source = f"WordNet 3.1 noun {lemmas[0]} ({off}): {gloss[:90]}; a chemical compound; values: '{material}'"
        # its look comes from the part of the definition that names the solid ("oxide of zinc; a white powder")
        solid = next(p for p in defs[off].split("; ") if _SOLID.search(p))
        out.append(Entry(names[0], names[1:], material, "", "material", "", source, solid, kind_note=note))
    return out


def _nearest_kb(off: str, syn: Synsets, first: dict[str, str],
                kb: set[str], under: dict[str, str], fallback: str) -> tuple[str, str]:  # fmt: skip
    """The first knowledge-base name among the synset's lemmas, then its hypernyms' (breadth first). A word whose
    usual sense is a plant names a material only as a substance (oak timber): the "leaf" of a book is not the
    knowledge base's leaf."""
    for o in _upwards(off, syn, under):
        for lemma in syn[o][1]:
            sense = first.get(lemma.lower())
            plant_word = sense is not None and sense != o and syn[sense][0] == PLANT_LEXNAME
            if clean(lemma) in kb and not (plant_word and syn[o][0] not in (SUBSTANCE_LEXNAME, PLANT_LEXNAME)):
                return clean(lemma), f"knowledge-base '{clean(lemma)}'" + ("" if o == off else " (a hypernym)")
    return fallback, f"knowledge-base '{fallback}' (the root's default)"


def _upwards(off: str, syn: Synsets, under: dict[str, str]) -> Iterator[str]:
    """The synset, then its hypernyms breadth first, each once, staying under the material roots."""
    seen, queue = {off}, deque([off])
    while queue:
        o = queue.popleft()
        yield o
        for h in syn[o][2]:
            if h in under and h not in seen:
                seen.add(h)
                queue.append(h)
