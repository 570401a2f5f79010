"""The material lexicon: names as people write them, and the words that never change what a material is.

``knowledge/data/lexicon.tsv`` (built by ``python -m usd_text2mat.training.lexicon_build``, sources in
``knowledge/data/SOURCES.md``) maps every name, alias and spelling variant - "pink gold", "zebrawood", "carbon
steel", "perspex", "silver fir", "ivory black" - to the knowledge-base material whose values it takes, the
colour word it implies ("pink gold" is gold tinted pink; blank: the material's own colour), its role
(``material``, or ``pigment``: a colour name that colours the material it is written with) and the name's own
look over its material's values - a colour word, a metal's measured F0 and a dielectric's IOR
(refractiveindex.info), finishes that are part of the name (a treated metal's film) - each with its source
(``training/appearance_build.py``; a value no source gives is the material's, and says so).
:func:`reads_as_colour` is the one reading of colour words that are also nouns ("olive", "rust", "ash"): the
prompt parser and the matcher's look-name rule share it.

:func:`neutral_words` finds the tokens that never change what a material *is* - grades and alloy numbers
("14k", "304", "6061-T6"), brands ("IKEA"), quantities and containers ("a sheet of", "10 kg of"), articles
("the") - which the prompt parser (:func:`usd_text2mat.predictors.prompt.parse_prompt`) drops before reading the
rest. :data:`CONDITIONS` and :data:`FORMS` name the other modifier classes of a reading.
"""

from __future__ import annotations

import csv
import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from functools import cache, cached_property

from . import knowledge
from .finishes import finish_for, makes_metal

__all__ = [
    "COMPOUND",
    "CONDITIONS",
    "FORMS",
    "Lexicon",
    "LexiconEntry",
    "LookSources",
    "alloy_base",
    "colour_nouns",
    "lexicon",
    "neutral_words",
    "reads_as_colour",
]

#: Condition words: the state a surface is in (wet, rusty, tarnished...), read as the finish of that name
#: where the finish table has one.
CONDITIONS = frozenset(
    (
        "wet damp rusty rusted tarnished scratched weathered worn aged faded dusty dirty greasy oxidised oxidized"
        + " patinated corroded bleached chipped cracked distressed battered dented stained muddy"
    ).split()
)
#: Form words: the shape a material comes in ("gold leaf", "oak veneer", "sheet steel"); the visible material
#: is the one they go with, and they do not change its look.
FORMS = frozenset(
    (
        "leaf foil veneer sheet sheets sheeting plate plating plated wire mesh slab plank planks board boards tube"
        + " tubing pipe pipes extrusion bar bars rod rods thread yarn cube cubes bead beads strip strips panel panels"
        + " offcut block blocks ingot nugget nuggets powder flakes flake chips granules pellets grain"
    ).split()
)

#: A word that names a chemical compound ("oxide", "dioxide", "nitride", "chloride"...): a name ending in one is
#: an ionic or covalent solid - a dielectric - never the metal it is made of ("chromium oxide", "zinc oxide").
COMPOUND = re.compile(
    r"[a-z]*(oxide|nitride|carbide|sulfide|sulphide|chloride|fluoride|bromide|iodide|sulfate|sulphate|carbonate"
    + r"|silicate|phosphate|nitrate|hydroxide|boride)"
)

_ARTICLES = frozenset("a an the some any this that these those my our your their its one".split())
_NUMBER_WORDS = frozenset(
    ("two three four five six seven eight nine ten twelve dozen half pair couple several few lots lot").split()
)
_CONTAINERS = frozenset(
    (
        "sheet sheets block blocks piece pieces slab slabs roll rolls bar bars length lengths pane panes sample samples"
        + " offcut offcuts strip strips bag bags box boxes can cans jar jars bottle bottles bucket buckets pot pots"
        + " tube tubes coil coils spool spools sack sacks lump lumps chunk chunks scrap scraps swatch swatches square"
        + " squares"
        + " tin tins cup cups drop drops layer layers coat bit bits kind sort type"
    ).split()
)
_UNITS = frozenset(
    (
        "kg g lb lbs oz m mm cm ft in inch inches metre meter metres meters litre liter litres liters ml gallon"
        + " gallons gauge ga gsm micron microns"
    ).split()
)
_GRADES = frozenset(
    (
        "grade graded type class no number premium standard commercial certified food-grade industrial quality"
        + " high-quality genuine authentic carat carats karat karats ct kt fine old spec"
    ).split()
)
_BRANDS = frozenset(
    (
        "ikea dulux behr valspar sherwin-williams benjamin-moore wickes homebase bosch philips acme 3m dupont"
        + " rust-oleum minwax ronseal sika kvadrat hermes b&q lowe's"
    ).split()
)
_BRAND_PHRASES = frozenset({"home depot", "benjamin moore", "farrow ball", "leroy merlin", "sherwin williams"})
_DIGIT = re.compile(r"\d")


@dataclass(frozen=True, slots=True)
class LookSources:
    """Where each value of a name's own look comes from (``parent``: the knowledge-base material's value)."""

    kind: str = "parent"
    color: str = "parent"
    ior: str = "parent"
    finishes: str = "parent"


@dataclass(frozen=True, slots=True)
class LexiconEntry:
    """One lexicon name: the knowledge-base ``material`` it takes its values from, its own look over them (a
    colour word, a metal's measured ``f0``, an ``ior``, ``finishes`` that are part of the name) and where each
    comes from (``look``; ``training/appearance_build.py``)."""

    name: str
    material: str
    color: str | None
    role: str  # "material" or "pigment"
    ior: float | None
    kind: str  # "metal", "dielectric", "transparent" or "pigment"
    source: str
    f0: tuple[float, float, float] | None = None
    finishes: tuple[str, ...] = ()
    look: LookSources = LookSources()


@dataclass(frozen=True)
class Lexicon:
    """Every name, alias and spelling variant -> its :class:`LexiconEntry`."""

    entries: dict[str, LexiconEntry]
    _merged: dict[frozenset[str], frozenset[str]] = field(default_factory=dict, compare=False, repr=False)

    @cached_property
    def names(self) -> frozenset[str]:
        """The material names (pigments are colour names, not materials)."""
        return frozenset(n for n, e in self.entries.items() if e.role == "material")

    @cached_property
    def pigments(self) -> dict[str, LexiconEntry]:
        return {n: e for n, e in self.entries.items() if e.role == "pigment"}

    def vocabulary(self, nouns: frozenset[str]) -> frozenset[str]:
        """``nouns`` and this lexicon's material names, merged once per vocabulary (the parser's hot path)."""
        got = self._merged.get(nouns)
        if got is None:
            got = self._merged[nouns] = nouns | self.names
        return got

    def restricted(self, materials: Iterable[str], banned: Iterable[str] = ()) -> Lexicon:
        """Only names whose material is in ``materials`` and that hold none of the ``banned`` words (held-out
        evaluation: the lexicon must not lead a predictor to a held-out material)."""
        allowed, ban = frozenset(materials), frozenset(banned)
        return Lexicon(
            {n: e for n, e in self.entries.items() if e.material in allowed and not (set(re.split(r"[ -]", n)) & ban)}
        )


@cache
def lexicon() -> Lexicon:
    """The packaged lexicon (``knowledge/data/lexicon.tsv``)."""
    with knowledge.data_path("lexicon.tsv").open(encoding="utf-8", newline="") as fh:
        lines = [ln for ln in fh if not ln.startswith("#")]
    out: dict[str, LexiconEntry] = {}
    for r in csv.DictReader(lines, delimiter="\t"):
        entry = LexiconEntry(
            r["name"],
            r["material"],
            r["color"] or None,
            r["role"],
            float(r["ior"]) if r["ior"] else None,
            r["kind"],
            r["source"],
            _rgb(r.get("f0") or ""),
            tuple(w for w in (r.get("finishes") or "").split("|") if w),
            LookSources(
                r.get("kind_source") or "parent",
                r.get("color_source") or "parent",
                r.get("ior_source") or "parent",
                r.get("finish_source") or "parent",
            ),
        )
        for name in (r["name"], *(a for a in r["aliases"].split("|") if a)):
            out.setdefault(name, entry)
    return Lexicon(out)


@cache
def colour_nouns() -> frozenset[str]:
    """One-word colour names that name a thing first - "olive", "lime", "salmon", "slate", "rust", "ash",
    "plum", "cream" (``knowledge/data/colour_nouns.tsv``: WordNet 3.1's first noun sense is a substance, food,
    plant, animal, artifact or object, and the word is no basic colour term)."""
    lines = knowledge.data_path("colour_nouns.tsv").read_text(encoding="utf-8").splitlines()
    return frozenset(ln.split("\t", 1)[0] for ln in lines[2:] if ln)


def reads_as_colour(words: Sequence[str], i: int, names: frozenset[str] | None = None) -> bool:
    """Whether ``words[i]``, a colour-table word, names a colour here (the prompt parser and the matcher's
    look-name rule share this reading). A colour noun (:func:`colour_nouns`) is a colour only where it modifies
    a material: the next word begins a material name of ``names`` (default: the knowledge base's and the
    lexicon's) that is not of the category it names ("metal copper", "wood oak": a library's label), is a
    finish that makes a surface metallic ("silver metallic car paint"), or is another colour word ("olive green
    leather"). Heading a phrase or naming a prim, it is
    the thing itself: "rust streaked chrome", "ash covered steel", a prim called ``Olive_tree``. Any other
    colour word is a colour wherever it stands."""
    word = words[i]
    if word not in colour_nouns():
        return word in knowledge.colors()
    if i + 1 >= len(words):
        return False
    nxt = words[i + 1]
    if makes_metal(finish_for(nxt)):
        return True  # "silver metallic car paint": the colour of a metallic finish
    vocab = names if names is not None else lexicon().vocabulary(knowledge.material_nouns())
    following = [" ".join(words[i + 1 : i + 1 + k]) for k in range(1, min(4, len(words) - i - 1) + 1)]
    if any(name in vocab for name in following):
        # a material library's category before a name of that category is a label: "metal copper", "wood oak"
        return not any(name in vocab and category(name) == word for name in following)
    return nxt in knowledge.colors() and nxt not in colour_nouns()


@cache
def _categories() -> dict[str, str]:
    return {n: e.category for e in knowledge.index_entries() for n in (e.name, *e.aliases) if e.category}


def category(name: str) -> str:
    """The knowledge base's category of a material name ("copper" -> metal, "oak" -> wood; a lexicon name: its
    material's), or ""."""
    entry = lexicon().entries.get(name)
    return _categories().get(entry.material if entry is not None else name, "")


def _rgb(text: str) -> tuple[float, float, float] | None:
    if not text:
        return None
    r, g, b = (float(x) for x in text.split())
    return (r, g, b)


#: The base metal of an alloy written in chemical notation: the base element's symbol, then alloying elements with
#: their percentages (ISO 209 aluminium "AlSi10Mg", EN 1412 copper "CuZn37", ASTM F136 "Ti-6Al-4V", "CoCr28Mo6",
#: solders "Sn63Pb37"), and EN 10027-1's high-alloy steels ("X5CrNi18-10") and the precipitation-hardening
#: stainless grades ("17-4PH"): stainless steel. Copper with zinc first is brass, with tin or aluminium bronze.
ALLOY_BASES = {
    "al": "aluminum", "ti": "titanium", "cu": "copper", "ni": "nickel", "mg": "magnesium", "zn": "zinc",
    "co": "cobalt", "sn": "tin", "pb": "lead",
}  # fmt: skip
_ALLOYING = "al|si|mg|v|zn|sn|ni|cr|mo|mn|cu|fe|ti|co|w|nb|zr|pb|ag|be|ta|bi|sb"
_DESIGNATION = re.compile(rf"({'|'.join(ALLOY_BASES)})(?:-?\d*(?:\.\d+)?(?:{_ALLOYING}))+-?\d*(?:\.\d+)?")
_HIGH_ALLOY_STEEL = re.compile(r"x\d+(?:cr|ni|mo|ti|mn|nb|v|w|co|cu|n|si)+\d+(?:-\d+)*|\d{2}-\d{1,2}-?ph")


def alloy_base(token: str) -> str | None:
    """The knowledge-base metal an alloy designation names (:data:`ALLOY_BASES`; "ti-6al-4v" -> titanium,
    "x5crni18-10" -> stainless steel), or None. A designation holds a digit: "also" and "tin" are words."""
    t = token.lower()
    if not _DIGIT.search(t):
        return None
    if _HIGH_ALLOY_STEEL.fullmatch(t):
        return "stainless steel"
    m = _DESIGNATION.fullmatch(t)
    if m is None:
        return None
    if m.group(1) == "cu":
        first = re.match(rf"cu-?\d*(?:\.\d+)?({_ALLOYING})", t)
        alloying = first.group(1) if first else ""
        return {"zn": "brass", "sn": "bronze", "al": "bronze"}.get(alloying, "copper")
    return ALLOY_BASES[m.group(1)]


def neutral_words(toks: Sequence[str], protected: Iterable[int] = ()) -> dict[int, str]:
    """Token index -> why it is neutral (never changes what the material is), for the tokens of a prompt.

    ``protected`` indices belong to a known name and are never neutral ("light bulb 2700 k").
    """
    keep = set(protected)
    out: dict[int, str] = {}
    n = len(toks)
    for i, t in enumerate(toks):
        if i in keep:
            continue
        nxt = toks[i + 1] if i + 1 < n else ""
        if _DIGIT.search(t):
            out[i] = "a grade, alloy number, size or quantity"
        elif t in _UNITS and i > 0 and _DIGIT.search(toks[i - 1]):
            out[i] = "a unit of a quantity"
        elif len(t) == 1 and t.isalpha() and i > 0 and _DIGIT.search(toks[i - 1]):
            out[i] = "a catalogue letter after a number ('485 C', 'grade 5 A')"
        elif t in _ARTICLES:
            out[i] = "an article or determiner"
        elif t in _NUMBER_WORDS:
            out[i] = "a quantity"
        elif t in _CONTAINERS and nxt == "of":
            out[i] = "a container or quantity ('a sheet of')"
            out[i + 1] = "a container or quantity ('a sheet of')"
        elif t in _GRADES:
            out[i] = "a grade or quality word" if t != "old" else "age, with no documented edit"
        elif t in _BRANDS or (i + 1 < n and f"{t} {nxt}" in _BRAND_PHRASES):
            out[i] = "a brand"
            if f"{t} {nxt}" in _BRAND_PHRASES:
                out[i + 1] = "a brand"
    # "of" after a unit or a quantity ("10 kg of", "two slabs of")
    for i, t in enumerate(toks):
        if t == "of" and i > 0 and i - 1 in out and i not in keep:
            out[i] = out[i - 1]
    return {i: why for i, why in out.items() if i not in keep}
