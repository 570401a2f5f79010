"""Each lexicon name's own appearance, every value with its source (developer tool, called by
:mod:`.lexicon_build`).

A value is taken from the most specific source that has it, in this order (``docs/lexicon.md``):

1. **measured optics** (:mod:`.optics_build`, the refractiveindex.info database): a metal's F0 tint from n, k at
   650/550/450 nm; a dielectric's IOR at 589 nm. The optics also type the name: a page that is a metal's makes a
   metal, one that is not makes a dielectric (a parent of the other kind is replaced: boron nitride is no metal);
2. **the colour tables**, when the name is itself a colour name ("mahogany", "jade", "cinnabar");
3. **the name's own WordNet gloss**: a colour phrase ("a heavy reddish mineral", "an azure blue semiprecious
   stone") and surface words that are finish words ("glossy", "translucent");
4. only then the **parent's** values (the knowledge-base material the name maps to) - and the record says so.

A colour is kept only where it keeps the name's kind: on a metal only a colour word with a metal tint (a
curated treated metal - blued steel - tints its coat instead).
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from ..core.params import MaterialParams
from ..materials import knowledge
from ..materials.finishes import finish_for
from ..materials.limits import compose, plausible
from .optics_build import Optics

__all__ = ["Look", "SURFACE_WORDS", "gloss_colour", "gloss_finishes", "look_of"]

#: Gloss words that describe a surface and are finish words (not "soft", "light", "hard": in a gloss they
#: are hardness and weight); "dark" and "pale" are the finish table's lightness edits ("very dark wood").
SURFACE_WORDS = frozenset("glossy shiny translucent transparent dull waxy silky velvety matte dark pale".split())
#: Basic colour terms: a gloss phrase is a colour only when its last word is one (or its -ish form).
HUES = frozenset(
    (
        "red orange yellow green blue purple violet pink brown black white grey gray tan beige ivory golden"
        + " silver silvery crimson scarlet azure maroon cream buff"
    ).split()
)
_ISH = {"reddish": "red", "greenish": "green", "bluish": "blue", "yellowish": "yellow", "brownish": "brown",
        "greyish": "grey", "grayish": "grey", "purplish": "purple", "pinkish": "pink", "whitish": "white",
        "blackish": "black", "orangish": "orange", "silvery": "silver"}  # fmt: skip
#: A gloss clause ends at these words: what follows describes something else ("tree having white flowers").
_CLAUSE_END = frozenset("with having used of from for that which when in containing consisting found yielding".split())
#: Material heads: a colour directly before one of these describes the material anywhere in a gloss.
_HEADS = frozenset(
    (
        "color colour colored coloured wood woods timber heartwood hardwood softwood metal mineral stone rock gem"
        + " gemstone crystal fabric cloth leather glass resin clay paper cheese wine beer marble granite"
        + " beryl garnet agate opal diamond quartz jasper chalcedony corundum silk wool cotton enamel porcelain"
        + " pottery sandstone limestone"
    ).split()
)


@dataclass(frozen=True, slots=True)
class Look:
    """A lexicon name's own look over its parent's values; each empty value is the parent's."""

    kind: str
    color: str  # a colour-table word ("" = the parent's colour)
    f0: tuple[float, float, float] | None  # a metal's measured F0 (linear R, G, B)
    ior: str  # its own IOR ("" = the parent's)
    finishes: tuple[str, ...]
    kind_source: str
    color_source: str
    ior_source: str
    finish_source: str


def gloss_colour(gloss: str, plant: bool, clause: bool = True) -> str | None:
    """The colour-table phrase a gloss gives the material: directly before a material head ("reddish wood"), or,
    unless the gloss is a plant's (whose colours are its flowers' and leaves'), the first in its leading
    clause ("a green or blue mineral"; ``clause`` False: anywhere - a colour adjective's gloss)."""
    cols = knowledge.colors()
    toks = re.findall(r"[a-z]+", gloss.lower().replace("-", " "))
    found: list[tuple[int, str]] = []
    for i in range(len(toks)):
        for n in (3, 2, 1):
            phrase = " ".join(toks[i : i + n])
            last = toks[i + n - 1] if i + n <= len(toks) else ""
            if i + n > len(toks) or not (last in HUES or last in _ISH):
                continue
            if phrase in cols:
                found.append((i + n, phrase))
                break
            if n == 1 and _ISH.get(phrase) in cols:  # "silvery", "purplish": the hue itself
                found.append((i + n, _ISH[phrase]))
                break
    for end, phrase in found:
        nxt = toks[end : end + 3]
        if any(t in (_WOOD if plant else _HEADS) for t in nxt):
            return phrase
    if plant:
        return None
    stop = next((i for i, t in enumerate(toks) if t in _CLAUSE_END and clause), len(toks))
    first = [phrase for end, phrase in found if end <= stop]
    return first[0] if first else None


def gloss_finishes(gloss: str, plant: bool = False) -> tuple[str, ...]:
    """Surface words of the gloss that are finish words (:data:`SURFACE_WORDS`), in order; in a plant's gloss
    only those directly before its wood ("pale soft wood", not "dark brown seed"). A gloss that says both
    translucent and transparent gives a range, and the name is the translucent one."""
    toks = re.findall(r"[a-z]+", gloss.lower())
    words = [t for i, t in enumerate(toks) if not plant or any(w in _WOOD for w in toks[i + 1 : i + 4])]
    found = tuple(dict.fromkeys(t for t in words if t in SURFACE_WORDS and finish_for(t) is not None))
    if "translucent" in found:  # "transparent or translucent", "translucent to transparent": a range - the
        found = tuple(t for t in found if t != "transparent")  # typical piece is the translucent one
    return found


_WOOD = frozenset("wood woods timber heartwood hardwood softwood".split())


def _keeps_kind(parent: MaterialParams, color: str, finishes: tuple[str, ...]) -> bool:
    """Whether the colour leaves the kind the name has with its own finishes ("a green transparent form of
    spodumene" is a green transparent gem)."""
    fins = [f for f in (finish_for(w) for w in finishes) if f is not None]
    return compose(parent, color or None, fins).kind == compose(parent, None, fins).kind


@dataclass(frozen=True, slots=True)
class Named:
    """What the build knows about one lexicon entry."""

    parent: MaterialParams
    color: str  # curated colour word ("" none)
    color_source: str  # its citation
    ior: str
    finishes: tuple[str, ...]  # curated treatment finishes
    gloss: str  # WordNet gloss ("" for curated rows)
    plant: bool
    own_colour: str = ""  # its name, when that is a colour-table name meaning this material first
    colour_gloss: str = ""  # the gloss of its name as a WordNet colour adjective


def look_of(entry: Named, optics: Optics | None) -> Look:
    """The entry's look, value by value from the most specific source (module doc)."""
    parent_kind = plausible(entry.parent, sourced_metal=True).kind
    kind, kind_src = parent_kind, "parent"
    f0: tuple[float, float, float] | None = None
    ior, ior_src = entry.ior, "curated (curated_lexicon.tsv)" if entry.ior else "parent"
    color, color_src = "", "parent"
    if optics is not None:
        kind = "metal" if optics.kind == "metal" else ("transparent" if parent_kind == "transparent" else "dielectric")
        kind_src = optics.page
        if optics.kind == "metal":
            f0, color_src = optics.f0, optics.page
        else:
            ior, ior_src = f"{optics.ior:g}", optics.page
    fins, fin_src = entry.finishes, "curated (curated_lexicon.tsv)" if entry.finishes else "parent"
    if not fins and entry.gloss:
        fins = gloss_finishes(entry.gloss, entry.plant)
        fin_src = f"WordNet gloss: {entry.gloss[:80]}" if fins else "parent"
    if f0 is None:
        own = entry.own_colour
        adj = gloss_colour(entry.colour_gloss, False, clause=False) if entry.colour_gloss else None
        if entry.color:
            color, color_src = entry.color, "curated (curated_lexicon.tsv): " + entry.color_source
        elif own:
            color, color_src = own, f"colour table: the name is a colour name ({knowledge.color_sources()[own]})"
        elif adj is not None:
            color, color_src = adj, f"WordNet colour adjective: {entry.colour_gloss[:80]}"
        elif entry.gloss:
            g = gloss_colour(entry.gloss, entry.plant)
            if g is not None:
                color, color_src = g, f"WordNet gloss: {entry.gloss[:80]}"
        if color and not entry.color and not _keeps_kind(entry.parent, color, fins):
            color, color_src = "", "parent (the colour would change the kind)"
        elif color and not entry.color and entry.parent.is_metal and color not in knowledge.metal_tints():
            color, color_src = "", "parent (no metal has that colour)"
    if color and fin_src.startswith("WordNet"):  # "a pale yellow color" is one colour, not pale twice
        fins = tuple(w for w in fins if w not in color.split())
        fin_src = fin_src if fins else "parent"
    treated = compose(entry.parent, None, [f for f in map(finish_for, fins) if f is not None]).kind
    # a curated treatment that is what is seen (weathering steel's rust), or a gloss that says the name is clear
    # ("a net of transparent fabric"); a gloss's lightness word never turns a metal into anything else
    if f0 is None and fins and treated != kind and (fin_src.startswith("curated") or treated == "transparent"):
        kind, kind_src = treated, f"its finishes ({', '.join(fins)}): {fin_src}"
    return Look(kind, color, f0, ior, fins, kind_src, color_src, ior_src, fin_src)
