"""Colour nouns and objects' usual materials, from WordNet 3.1 and cited rows (developer tool, called by
:mod:`.lexicon_build`; the product reads what it writes: ``knowledge/data/colour_nouns.tsv`` through
:func:`usd_text2mat.materials.lexicon.colour_nouns`, ``knowledge/data/objects.tsv`` through
:mod:`usd_text2mat.materials.objects`)."""

from __future__ import annotations

import csv
import re
from pathlib import Path

from ..materials import knowledge
from .wordnet import METAL_ROOTS, Synsets, clean, definitions, read_wordnet, substance_meronyms

__all__ = ["BASIC_COLOURS", "SUBSTANCE_LEXNAMES", "THING_LEXNAMES", "colour_nouns", "object_rows", "substance_rows"]

KNOWLEDGE = Path(knowledge.__file__).resolve().parent
CURATED_OBJECTS = KNOWLEDGE / "curated_objects.tsv"
#: WordNet lexicographer file of man-made objects (noun.artifact): names a prompt may give without a material.
ARTIFACT_LEXNAME = 6
#: WordNet's noun.possession, where it files coins, banknotes and cards: an object only where a source names its
#: material ("coin: a flat metal piece", "credit card: a card (usually plastic)").
POSSESSION_LEXNAME = 21
OBJECT_LEXNAMES = frozenset({ARTIFACT_LEXNAME, POSSESSION_LEXNAME})
#: WordNet's natural objects (noun.object): a word filed there that is no material name is an object only where
#: its gloss opens with its material ("pebble: a small smooth rounded rock", "iceberg: a large mass of ice"). Not
#: substances or foods: what a gloss names there is what they contain or are made from ("air": neon, "copper
#: sulfate": copper, "ice cream"), not what they look like.
MADE_OF_LEXNAMES = frozenset({17})


#: WordNet lexicographer files of things (noun.animal, artifact, food, object, plant, substance): a colour name
#: whose first noun sense is filed there names the thing first ("olive", "rust", "slate", "salmon").
THING_LEXNAMES = frozenset({5, 6, 13, 17, 20, 27})
#: The basic colour terms of English (Berlin & Kay, *Basic Color Terms*, 1969): colours first, whatever else
#: they name ("orange", "white").
BASIC_COLOURS = frozenset("white black red green yellow blue brown purple pink orange grey gray".split())


def colour_nouns(folder: Path, colours: set[str]) -> list[list[str]]:
    """Rows (word, lexicographer file, synset, gloss) of the one-word colour names that name a thing first: its
    first WordNet noun sense is in :data:`THING_LEXNAMES`, and it is no basic colour term."""
    syn, first, _ = read_wordnet(folder)
    rows = []
    for word in sorted(c for c in colours if re.fullmatch(r"[a-z]+", c) and c not in BASIC_COLOURS):
        off = first.get(word)
        if off is not None and syn[off][0] in THING_LEXNAMES:
            rows.append([word, str(syn[off][0]), off, syn[off][4][:100]])
    return rows


def object_rows(folder: Path, names: set[str]) -> list[list[str]]:
    """Rows (object, material, colour, look, source): every one-sense-first WordNet artifact noun (and possession
    noun or natural object with a material: coins, cards, pebbles) with the material it
    is usually made of - a substance meronym that is a material name, else the first material name in the leading
    clause of its gloss ("sneaker: a canvas shoe with a pliable rubber sole" -> canvas), else its nearest
    hypernym's within :data:`HYPERNYM_STEPS` ("saucepan: a deep pan" -> pan: "a wide metal vessel") - or no
    material (blank: a neutral dielectric); curated rows (``curated_objects.tsv``, cited) first. Material names
    are never objects. ``look`` is "transparent" where the object's own gloss calls it so in its leading clause
    (:func:`gloss_transparent`: "cellophane: a transparent paperlike product", "lens: a transparent optical
    device"), else blank."""
    syn, first, _ = read_wordnet(folder)
    meronyms = substance_meronyms(folder)
    lines = [ln for ln in CURATED_OBJECTS.read_text(encoding="utf-8").splitlines() if ln and not ln.startswith("#")]
    rows = {r["object"]: [r["object"], r["material"], r["color"], "", "curated (curated_objects.tsv): " + r["source"]]
            for r in csv.DictReader(lines, delimiter="\t")}  # fmt: skip
    cited = dict(rows)

    def made_of(off: str, lemma: str, genus: bool = False) -> tuple[str, str]:
        """(material, source) that a synset's own entry names, or ("", ""); as a ``genus`` its curated row (by its
        first lemma) first, and no gloss material offered as one of several ("metal or earthenware")."""
        curated = cited.get(clean(syn[off][1][0])) if genus else None
        if curated is not None and curated[1]:
            return curated[1], curated[4]
        made = next((clean(m) for o in meronyms.get(off, ()) for m in syn[o][1] if clean(m) in names), "")
        if made:
            return made, f"WordNet 3.1 substance meronym of {lemma} ({off})"
        made = _gloss_material(syn[off][4], names)
        if made and genus and re.search(rf"\b{re.escape(made)} or |\bor {re.escape(made)}\b", syn[off][4].lower()):
            return "", ""
        return (made, f"WordNet 3.1 gloss of {lemma} ({off}): {syn[off][4][:80]}") if made else ("", "")

    for lemma, off in sorted(first.items()):
        obj = clean(lemma)
        lexname = syn[off][0]
        if lexname not in OBJECT_LEXNAMES | MADE_OF_LEXNAMES or obj in rows or obj in names:
            continue
        if not re.fullmatch(r"[a-z][a-z -]*", obj):
            continue
        look = "transparent" if gloss_transparent(syn[off][4]) else ""
        if lexname in MADE_OF_LEXNAMES:
            made = _gloss_material(syn[off][4], names, within=GENUS_WORDS, alone=True)
            if made:
                rows[obj] = [obj, made, "", look, f"WordNet 3.1 gloss of {lemma} ({off}): {syn[off][4][:80]}"]
            continue
        made, source = made_of(off, lemma)
        path, at = [obj], off
        while not made and len(path) <= HYPERNYM_STEPS and (up := _genus(syn, at)):
            path.append(clean(syn[up][1][0]))
            made, source = made_of(up, syn[up][1][0], genus=True)
            at = up
        if made and len(path) > 1:
            chain = path[0] + "".join(f" is {'an' if p[0] in 'aeiou' else 'a'} {p}" for p in path[1:])
            source = f"WordNet 3.1: {chain}; {source}"
        if made or lexname == ARTIFACT_LEXNAME or look:
            rows[obj] = [obj, made, "", look, source or f"artifact {off}"]  # short: most of the ~12,000 name none
    return [rows[k] for k in sorted(rows)]


#: How far into a natural object's gloss its genus may lie ("pebble: a small smooth rounded rock").
GENUS_WORDS = 5


def gloss_transparent(gloss: str) -> bool:
    """Whether a gloss's leading clause calls the thing transparent ("a transparent bowl in which small fish are
    kept"), not as one of several ("transparent or translucent"), nor of a part ("with a transparent front")."""
    toks = _gloss_words(gloss)
    for i, t in enumerate(toks):
        if t in GLOSS_CLAUSE_END:
            return False
        if t == "transparent":
            return i + 1 >= len(toks) or toks[i + 1] not in {"or", "and", "to"}
    return False


def _genus(syn: Synsets, off: str) -> str | None:
    """The object hypernym (an artifact, a possession) a synset's gloss names as its genus ("saucepan: a deep
    pan with a handle" -> pan), or None: a hypernym the gloss does not name is a class, not the kind of thing it is."""
    gloss = set(re.findall(r"[a-z]+", syn[off][4].lower()))
    for up in syn[off][2]:
        if syn[up][0] in OBJECT_LEXNAMES and any(clean(m).split()[-1] in gloss for m in syn[up][1]):
            return up
    return None


#: How many hypernym steps an object with no material of its own looks up for one ("church bell" -> bell, one;
#: "erlenmeyer flask" -> flask -> bottle, two). Further up, WordNet's classes (device, instrumentality, container)
#: name no material, and a material named there says little about a particular object.
HYPERNYM_STEPS = 2


#: Words that end a gloss's leading clause: what follows is a part or a use, not what the object is made of.
GLOSS_CLAUSE_END = frozenset("with having used for that which when where in into on to by at as or and than".split())


def _gloss_words(gloss: str) -> list[str]:
    """A gloss's words, lower case, possessives dropped."""
    return [t for t in re.findall(r"[a-z]+(?:-[a-z]+)*(?:'s)?", gloss.lower()) if not t.endswith("'s")]


def _gloss_material(gloss: str, names: set[str], within: int | None = None, alone: bool = False) -> str:
    """The first material name (of up to 3 words) in a gloss's leading clause, or "": among its first ``within``
    words when given (a natural object's genus: "pebble: a small smooth rounded rock"), and with ``alone`` not
    one offered as one of several ("acetate: a salt or ester")."""
    toks = _gloss_words(gloss)
    for i, t in enumerate(toks[:within]):
        if t in GLOSS_CLAUSE_END:
            return ""
        for n in (3, 2, 1):
            phrase = " ".join(toks[i : i + n])
            if phrase in names and phrase not in SKIP_OBJECT_WORDS:
                several = alone and toks[i + n : i + n + 1] in (["or"], ["and"])
                return "" if several or " ".join(toks[i : i + 2]) in NOT_MATERIAL_PHRASES else phrase
    return ""


#: Material names that a gloss uses for other things ("a piece of", "a set of", "a device"; "an oil lamp" burns
#: oil, "an oil well" yields it).
SKIP_OBJECT_WORDS = frozenset("piece set device thing part structure member oil".split())
#: Two-word phrases whose first word is a material name used for something else ("a work of plastic art").
NOT_MATERIAL_PHRASES = frozenset({"plastic art", "plastic arts"})


#: WordNet lexicographer files of stuff (noun.food, noun.substance): a word whose first sense is filed there and
#: is no metal names a material that is not a metal ("nitrile", "kaolin", "molasses").
SUBSTANCE_LEXNAMES = frozenset({13, 27})


#: Words in a substance's definition that make it a metal, an alloy of one or a chemical element (which may be a
#: metal WordNet files elsewhere: actinium, austenite "a solid solution of ... carbon in iron").
METALLIC_DEFINITION = re.compile(r"\b(metals?|metallic|iron|steel|alloy|element)\b")


#: A definition that says the element is no metal ("nitrogen: a common nonmetallic element").
NONMETALLIC_DEFINITION = re.compile(r"\bnon-?metallic\b")


def substance_rows(folder: Path, names: set[str]) -> list[list[str]]:
    """Rows (word, lexicographer file, synset, state) of the one-word WordNet noun lemmas whose first sense is a
    substance or a food not filed under a metal (:data:`METAL_ROOTS`, through any hypernym) nor defined as one
    (:data:`METALLIC_DEFINITION`, unless it says nonmetallic), and no lexicon name: what the learned model must
    not make a metal when it meets the word unknown (a prompt's unknown head noun is one word). ``state`` is
    "clear liquid" for one filed under WordNet's liquids (:data:`LIQUID_ROOTS`) or defined as a liquid or a
    solution (:data:`LIQUID_DEFINITION`) whose definition names nothing that clouds it
    (:data:`CLOUDED_DEFINITION`: "milk", "dark", "thick"), else ""."""
    syn, first, _ = read_wordnet(folder)
    defs = definitions(folder)

    def under(off: str, roots: frozenset[str]) -> bool:
        todo, seen = [off], set()
        while todo:
            o = todo.pop()
            if o in roots:
                return True
            if o not in seen:
                seen.add(o)
                todo.extend(syn[o][2])
        return False

    rows = []
    for lemma, off in sorted(first.items()):
        word = clean(lemma)
        if syn[off][0] in SUBSTANCE_LEXNAMES and word not in names and re.fullmatch(r"[a-z]+", word):
            metallic = METALLIC_DEFINITION.search(defs[off]) and not NONMETALLIC_DEFINITION.search(defs[off])
            if not under(off, METAL_ROOTS) and not metallic:
                liquid = under(off, LIQUID_ROOTS) or LIQUID_DEFINITION.search(defs[off]) is not None
                clear = liquid and not CLOUDED_DEFINITION.search(defs[off])
                rows.append([word, str(syn[off][0]), off, "clear liquid" if clear else ""])
    return rows


#: Words in a substance's definition that make it a liquid WordNet files elsewhere ("toluene: a colorless
#: flammable liquid", "saline: an isotonic solution of sodium chloride", "liquid nitrogen: nitrogen in a liquid
#: state").
LIQUID_DEFINITION = re.compile(r"\b(liquid|solution)\b")
#: WordNet 3.1's liquid synsets (noun.substance): "fluid matter having no fixed shape but a fixed volume", "a
#: substance that is liquid at room temperature and pressure" - water, spirits, solvents, brews.
LIQUID_ROOTS = frozenset({"14964238", "14964524"})
#: Words in a liquid's definition that make it no clear liquid: a milk or cream in it, a dark or black one, a
#: thick, cloudy, opaque or muddy one ("stout: a strong very dark heavy-bodied ale", "latte: ... frothed milk").
CLOUDED_DEFINITION = re.compile(
    r"\b(milk|milky|cream|creamy|dark|black|opaque|cloudy|turbid|muddy|thick|emulsion|paste|pulp|puree|egg|eggs"
    + r"|solid|sterol|steroid|printing)\b"
)
