"""What a prim is called: every naming signal a stage carries, read as words with a head.

A prim's own name is split into words (``Refridgerator_1`` -> ``refridgerator``; ``ChairB_1`` -> ``chair``;
``DiningTable_grp`` -> ``dining table``; ``pCube1`` -> ``cube``): CamelCase, snake_case and digit boundaries;
``grp``/``geo``/``mesh``/``submesh``-style tags, single letters and numbers are dropped; words are singularised.
Its *head* is the last word that is not an adjective (``wheelWide`` -> ``wheel``). Names that only describe a look
(``_7_redMax``, ``Material_003``) have no head (:func:`describes_look`).

Converters and DCCs often put the part's name somewhere else: glTF and DCC exports name meshes ``mesh_0``,
``Mesh_001``, ``node_3`` or ``submesh`` and carry the meaning on the bound material (``tyreRubber_mat``), on a
``displayName`` or in ``assetInfo``. :func:`prim_signals` reads each of them as a :class:`NameSignal` with a
weight the match report shows:

========================  ======  ===========================================================================
signal                    weight  read when
========================  ======  ===========================================================================
``name``                  1.00    always: the prim's own name
``displayName``           1.00    the prim has one that differs from its name
``assetInfo``             1.00    ``assetInfo["name"]`` or the identifier's file stem, when it differs
``object``                1.00    ``object_position`` names (``crate_top``): the object the part belongs to,
                                  when no ancestor is already named like it
``material``              0.95    the prim's own name has no head (generic): its bound material's name, its
                                  material words (``rubber``, ``leather``) and shader tags dropped
========================  ======  ===========================================================================

Spellings meet through :func:`canonical`: British and American forms (``tyre``/``tire``, ``colour``/``color``,
``aluminium``/``aluminum``: the ``breame`` package's table) and common object nouns of German, French, Spanish
and Italian exporters (:data:`FOREIGN_NOUNS`).
"""

from __future__ import annotations

import re
import unicodedata
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cache
from pathlib import PurePosixPath

from breame.spelling import get_american_spelling
from pxr import Sdf, Usd, UsdGeom, UsdShade

from ..materials import knowledge
from ..materials.finishes import finish_for
from ..materials.lexicon import reads_as_colour
from ..text.paragraph import singular, visual_norms
from ..text.tagger import tagger

__all__ = [
    "FOREIGN_NOUNS",
    "LOOK_TAGS",
    "POSITION_WORDS",
    "SIGNAL_WEIGHTS",
    "NameSignal",
    "canonical",
    "describes_look",
    "material_signals",
    "name_head",
    "name_words",
    "prim_head",
    "prim_signals",
    "sibling_variants",
]

_DROP = {
    "grp", "group", "set", "geo", "geom", "geometry", "mesh", "shape", "xform", "instance", "inst", "lod", "proxy",
    "render", "asset", "root", "model", "obj", "node", "null", "hi", "lo", "high", "low", "max", "mat", "full",
    "submesh", "subset", "primitive", "prim", "polysurface", "poly", "object",
}  # fmt: skip
#: Words of a prim name: CamelCase and snake_case parts and numbers; drive codes ("_4wd", "4x4") stay one word.
_SPLIT = re.compile(r"\d(?:wd|WD|x\d)|[A-Z]+(?=[A-Z][a-z])|[A-Z]?[a-z]+|[A-Z]+|\d+")

#: How much each kind of signal counts against a prim's own name (see the module docstring).
SIGNAL_WEIGHTS = {"name": 1.0, "displayName": 1.0, "assetInfo": 1.0, "object": 1.0, "material": 0.95}

#: Object nouns as German, French, Spanish and Italian exporters write them (lower case, accents folded by
#: :func:`name_words`), and the English noun they mean. Written by hand from bilingual dictionaries; only nouns
#: that name objects or parts a scene description mentions.
FOREIGN_NOUNS = {
    # German
    "tisch": "table", "stuhl": "chair", "lampe": "lamp", "leuchte": "lamp", "tuer": "door", "tur": "door",
    "fenster": "window", "rad": "wheel", "reifen": "tire", "felge": "rim", "wand": "wall", "boden": "floor",
    "decke": "ceiling", "dach": "roof", "schrank": "cabinet", "regal": "shelf", "sofa": "sofa", "bett": "bed",
    "kanne": "pot", "deckel": "lid", "griff": "handle", "tasse": "cup", "teller": "plate", "glas": "glass",
    "flasche": "bottle", "kiste": "crate", "fass": "barrel", "auto": "car", "wagen": "car", "sitz": "seat",
    "sattel": "saddle", "spiegel": "mirror", "treppe": "stair", "saeule": "pillar", "kuehlschrank": "fridge",
    # French
    "table": "table", "chaise": "chair", "porte": "door", "fenetre": "window", "roue": "wheel", "pneu": "tire",
    "jante": "rim", "mur": "wall", "sol": "floor", "plafond": "ceiling", "toit": "roof", "armoire": "cabinet",
    "etagere": "shelf", "theiere": "teapot", "couvercle": "lid", "poignee": "handle",
    "assiette": "plate", "verre": "glass", "bouteille": "bottle", "caisse": "crate",
    "tonneau": "barrel", "voiture": "car", "siege": "seat", "selle": "saddle", "miroir": "mirror",
    "escalier": "stair", "pilier": "pillar", "frigo": "fridge", "refrigerateur": "fridge", "vase": "vase",
    # Spanish
    "mesa": "table", "silla": "chair", "puerta": "door", "ventana": "window", "rueda": "wheel",
    "neumatico": "tire", "llanta": "rim", "pared": "wall", "suelo": "floor", "techo": "roof", "coche": "car",
    "asiento": "seat", "tapa": "lid", "botella": "bottle", "caja": "box", "barril": "barrel", "espejo": "mirror",
    # Italian
    "tavolo": "table", "sedia": "chair", "porta": "door", "finestra": "window", "ruota": "wheel",
    "gomma": "tire", "cerchio": "rim", "parete": "wall", "pavimento": "floor", "tetto": "roof",
    "macchina": "car", "sedile": "seat", "coperchio": "lid", "bottiglia": "bottle", "scatola": "box",
    "botte": "barrel", "specchio": "mirror",
}  # fmt: skip


@cache
def _english() -> frozenset[str]:
    return frozenset(visual_norms())


@cache
def _adjective(word: str) -> bool:
    """An adjective or adverb by the tagger's dictionary; a participle it lacks ("animated" of ``BoxAnimated``,
    "rigged", "textured") by how it tags the word before a noun."""
    tag = tagger().tagdict.get(word, "")
    if not tag and len(word) >= 6 and word.endswith("ed"):
        tag = tagger().tag(["the", word, "thing"])[1][1]
    return tag.startswith(("JJ", "RB"))


@cache
def canonical(word: str) -> str:
    """One spelling for a word's variants: an object noun of another language in English, a British spelling in
    American (``tyre`` -> ``tire``, ``aluminium`` -> ``aluminum``, ``reifen`` -> ``tire``), singular."""
    w = FOREIGN_NOUNS.get(word, word)
    return singular(get_american_spelling(w))


def _fold(name: str) -> str:
    """German umlauts as exporters write them (``Tür`` -> ``Tuer``), then ASCII (``fenêtre`` -> ``fenetre``)."""
    if name.isascii():
        return name
    for a, b in (("ä", "ae"), ("ö", "oe"), ("ü", "ue"), ("Ä", "Ae"), ("Ö", "Oe"), ("Ü", "Ue"), ("ß", "ss")):
        name = name.replace(a, b)
    return unicodedata.normalize("NFKD", name).encode("ascii", "ignore").decode("ascii")


@cache
def name_words(name: str) -> tuple[str, ...]:
    """Meaningful singular words of a prim name."""
    words = []
    for w in _SPLIT.findall(_fold(name)):
        low = w.lower()
        if low.isdigit() or len(low) == 1 or low in _DROP or (len(low) == 2 and low not in _english()):
            continue  # numbers, variant letters, tags, and position codes ("FL", "LR")
        words.append(singular(low))
    return tuple(words)


#: Words that place a part ("frontLight", "backLight", "topCoat"): after one, the next word is the noun even when
#: it is also a colour, finish or adjective ("light").
POSITION_WORDS = frozenset(
    "front back rear side top bottom left right upper lower inner outer centre center middle".split()
)


def colour_at(words: Sequence[str], i: int) -> bool:
    """Whether ``words[i]`` of a prim name names a colour there - the prompt parser's reading
    (:func:`~usd_text2mat.materials.lexicon.reads_as_colour`: a colour noun such as olive, rust or slate is the
    thing itself unless it modifies a material or another colour), and a colour noun before a shader tag
    (``rustMaterial``) is a colour too."""
    if reads_as_colour(words, i):
        return True
    return words[i] in knowledge.colors() and i + 1 < len(words) and words[i + 1] in LOOK_TAGS


def name_head(words: Sequence[str]) -> str:
    """The head word of a prim name: the last word that is not a colour, finish or adjective - unless a position
    word comes before it ("frontLight" is a light, "greyLight" a grey-light material)."""
    for i in range(len(words) - 1, -1, -1):
        w = words[i]
        if i > 0 and words[i - 1] in POSITION_WORDS:
            return w
        if not colour_at(words, i) and finish_for(w) is None and not _adjective(w):
            return w
    return words[-1]


#: A name segment beginning with one of these qualifies the kind before it ("Pyramid_NoCreases", "Cup_WithLid").
QUALIFIER_STARTS = frozenset({"no", "non", "with", "without", "w"})
#: Lone position words that say which one, not what ("Chair_Left"); "top" and "bottom" often name a part
#: ("Table_Top"), so they are not among them.
SIDE_WORDS = frozenset("left right front back rear upper lower inner outer".split())
#: Words that join several objects' names into one ("TeapotAndCup", "ChairsPlusTable"); not "with": "Cup_WithLid"
#: is a cup.
LISTING_WORDS = frozenset({"and", "plus"})
#: Position words that, after an object's name, name a part of it ("crate_top", "Box_Side", "Cabinet_Front").
PART_POSITIONS = frozenset("top bottom side front back base lid left right".split())

#: Words of shader and material names that say nothing about a part ("Material_003", "lambert2SG", "blinn1",
#: glTF's "Default_effect"), and "medium" of a tone ("greyMedium").
LOOK_TAGS = frozenset(
    "material materials mtl lambert blinn phong sg standard surface shader default look medium effect".split()
)


def describes_look(words: Sequence[str]) -> bool:
    """Whether a prim name's words only describe a look - colours, finishes, lightness, shader tags
    (`_7_redMax`, `_9_greyLightMax`, `Material_003`, `lambert2SG`): such a name has no part word, so no part
    mention matches it ("the tail lights" never bind a grey-light trim)."""
    if not words or any(w in POSITION_WORDS for w in words):
        return False
    return all(colour_at(words, i) or finish_for(w) is not None or w in LOOK_TAGS for i, w in enumerate(words))


Variants = dict[str, dict[str, set[str]]]


def sibling_variants(names: Sequence[str]) -> Variants:
    """For sibling prim names ``Kind_Variant``: kind -> last word of the variant -> the variants ending so
    (``Pyramid_EdgeCreases``, ``Pyramid_CornerCreases`` -> {"Pyramid": {"creases": {"EdgeCreases",
    "CornerCreases"}}}). Built once per parent."""
    out: Variants = {}
    for sib in names:
        parts = [x for x in sib.split("_") if x]
        if len(parts) >= 2:
            words = _SPLIT.findall(parts[1])
            if words:
                out.setdefault(parts[0], {}).setdefault(words[-1].lower(), set()).add(parts[1])
    return out


def prim_head(name: str, variants: Variants | None = None) -> str:
    """The head word of a prim name as a TD reads it. In ``Kind_Qualifier`` names the kind before the underscore
    is the head when every later segment is a qualifier: a lone side word ("Chair_Left"), a segment that
    begins "No"/"With"/"Without" ("Pyramid_NoCreases"), a variant whose last word its siblings share
    ("Pyramid_EdgeCreases" beside "Pyramid_CornerCreases": ``variants`` from :func:`sibling_variants`), or - among
    siblings of the same kind - a segment that only describes which one (``barrel_oak`` beside ``barrel_iron``:
    a material, colour or finish). A :func:`describes_look` name has no head (""). Otherwise :func:`name_head`."""
    segs = [x for x in name.split("_") if x]
    words = name_words(name)
    if describes_look(words):
        return ""
    if len(segs) >= 2 and segs[0].isalpha():
        kind = name_words(segs[0])
        shared = (variants or {}).get(segs[0], {})
        siblings = sum(len(v) for v in shared.values()) >= 2
        if len(kind) == 1 and all(_qualifier(seg, shared, siblings) for seg in segs[1:]):
            return kind[0]
    return name_head(words) if words else ""


def _qualifier(seg: str, shared: dict[str, set[str]], siblings: bool) -> bool:
    words = [w.lower() for w in _SPLIT.findall(seg)]
    if not words:
        return True
    if (len(words) == 1 and words[0] in SIDE_WORDS) or words[0] in QUALIFIER_STARTS:
        return True
    if siblings and all(_describes(w) for w in words):
        return True
    return bool(shared.get(words[-1], set()) - {seg})


def _describes(word: str) -> bool:
    """A word that says which one of several of a kind, not what: a material, colour or finish word."""
    return word in knowledge.material_nouns() or word in knowledge.colors() or finish_for(word) is not None


@dataclass(frozen=True, slots=True)
class NameSignal:
    """One name a prim answers to: where it comes from (``source``, a :data:`SIGNAL_WEIGHTS` key), the text as
    authored, its words and head, and its weight."""

    source: str
    text: str
    words: tuple[str, ...]
    head: str
    weight: float

    def describe(self) -> str:
        """How the report names it: ``material 'tyreRubber_mat'``."""
        return f"{self.source} {self.text!r}"


def material_signals(material_name: str) -> list[NameSignal]:
    """The parts a bound material's name tells (``tyreRubber_mat`` -> tyre, ``saddleLeather_mat`` -> saddle,
    ``cupGlaze`` -> cup or glaze, ``BackPlaneMat`` -> plane): a signal for each word that is no shader tag,
    colour, finish or position, the material words that end the name dropped (material names are written object
    first: "tyre" of "tyreRubber" stays though it is a material noun too); none for a name that is only a
    material or a look (``Chrome_mat``, ``Default_effect``, ``redMaterial``)."""
    nouns = knowledge.material_nouns()
    words = tuple(w for w in name_words(material_name) if w not in LOOK_TAGS)
    if not words or (len(words) == 1 and words[0] in nouns) or describes_look(words):
        return []
    while len(words) > 1 and words[-1] in nouns:
        words = words[:-1]
    cols = knowledge.colors()
    if all(w in POSITION_WORDS for w in words):  # glTF's "outer" / "inner": a qualifier's head ("the outer box")
        return [NameSignal("material", material_name, words, words[-1], SIGNAL_WEIGHTS["material"])]
    heads = [w for w in words if w not in cols and w not in POSITION_WORDS and finish_for(w) is None]
    heads = [w for w in heads if w not in nouns] or heads[:1]  # "Cesium_Man": the man; "tyreRubber": the tyre
    weight = SIGNAL_WEIGHTS["material"]
    return [NameSignal("material", material_name, words, h, weight) for h in dict.fromkeys(heads)]


def prim_signals(
    prim: Usd.Prim,
    variants: Variants | None = None,
    material: UsdShade.Material | None = None,
    ancestors: frozenset[str] = frozenset(),
) -> list[NameSignal]:
    """Every name ``prim`` answers to, its own name first (see the module docstring). ``material`` is its bound
    material (read only when the own name has no head); ``ancestors`` the name words above it."""
    name = prim.GetName()
    words = name_words(name)
    # a name that lists several objects ("TeapotAndCup", "table_and_chairs") is none of them: its words qualify
    head = prim_head(name, variants) if words and not LISTING_WORDS & set(words) else ""
    out = [NameSignal("name", name, words, head, SIGNAL_WEIGHTS["name"])] if words else []
    display = prim.GetDisplayName() if prim.HasMetadata("displayName") else ""
    info = prim.GetAssetInfo() or {}
    ident = info.get("identifier")
    stem = PurePosixPath(ident.path).stem if isinstance(ident, Sdf.AssetPath) and ident.path else ""
    for source, text in (("displayName", display), ("assetInfo", str(info.get("name") or stem))):
        alt = name_words(text) if text else ()
        if alt and alt != words:
            out.append(NameSignal(source, text, alt, name_head(alt), SIGNAL_WEIGHTS[source]))
    segs = [s for s in name.split("_") if s]
    if head and len(segs) == 2 and segs[1].lower() in PART_POSITIONS:
        kind = name_words(segs[0])
        if len(kind) == 1 and kind[0] != head and kind[0] not in ancestors:
            out.append(NameSignal("object", name, words, kind[0], SIGNAL_WEIGHTS["object"]))
    if not any(s.head for s in out) and material is not None:
        out += material_signals(material.GetPrim().GetName())
    return [s for s in out if s.head]


def bound_materials(prims: Sequence[Usd.Prim]) -> list[UsdShade.Material | None]:
    """The material each gprim or subset resolves to (full purpose), in one batched call."""
    if not prims:
        return []
    mats, _ = UsdShade.MaterialBindingAPI.ComputeBoundMaterials(list(prims))
    return [m if m and m.GetPrim() else None for m in mats]


def is_drawn(prim: Usd.Prim) -> bool:
    """A gprim or subset (what a material can be bound to and seen on)."""
    return prim.IsA(UsdGeom.Gprim) or prim.IsA(UsdGeom.Subset)


def english_word(word: str) -> bool:
    """A word of the Lancaster norms' 39,707 (misspellings and trade names are not)."""
    return word in _english()
