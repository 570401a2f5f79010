"""Scene paragraph -> ``ParsedText``: which objects are described with which material, sentence by sentence.

Sentences are split by Punkt and words tagged by NLTK's averaged-perceptron tagger, its weights vendored under
``knowledge/data/nltk_data`` (``nltk.download`` is never called) and run by :mod:`usd_text2mat.text.tagger`, which
imports neither ``nltk`` nor ``scipy``. On the tagged tokens a small grammar
chunks noun phrases and then reads the *role* each phrase plays, so a material is recognised by the
sentence's structure, not by membership in our noun table:

* copula:        "the fridge is brushed steel", "the wall is tadelakt", "the cups and plates are ..."
  (the whole subject is the object: "the iron gate is wrought iron" -> 'iron gate' / 'wrought iron');
* made of / in:  "the pawns are made of wenge", "a table made from oak", "chairs upholstered in velvet";
* participles:   "chairs painted pale blue", "the island is topped with quartz";
* imperative:    "make the bookshelf walnut", "paint the shutters olive green";
* prenominal:    "a worn oak table", "copper pots and pans" (bare coordinated nouns share the material);
* finish:        "marble countertops with a polished finish" (adds "polished").

A predicate becomes a prompt whatever its words (open vocabulary); word knowledge - the knowledge base's
material nouns, colour names, finish adjectives - only breaks ties: a prenominal word is a material only
when it is known to be one, a predicate that is a bare plural count noun ("covered in posters") or a
plain adjective ("the room is quiet") is not. Subjects are screened for concreteness with the Lancaster
perceptual norms (visual strength >= ``MIN_VISUAL`` = 2.5 of 5), as the paper screens prompts.

Every sentence is kept in the result with its mentions, or with the reason it has none.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from functools import cache

from ..core.errors import InputError
from ..materials import knowledge
from ..materials.finishes import finish_for
from ..materials.lexicon import FORMS
from .tagger import sentence_spans, tagger

__all__ = [
    "MIN_VISUAL",
    "DroppedClause",
    "ObjectMention",
    "ParsedSentence",
    "ParsedText",
    "parse",
    "parse_text",
    "singular",
]

MIN_VISUAL = 2.5
MAX_CHARS = 2 * 1024 * 1024  # the same 2 MiB the CLI accepts for --text-file

COPULAS = {
    "is", "are", "was", "were", "be", "been", "being", "looks", "look", "seems", "seem", "appears", "appear",
    "becomes", "become", "remains", "remain", "feels", "feel",
}  # fmt: skip
#: Verbs whose object, after an optional preposition, is the material: "made of", "upholstered in".
MATERIAL_VERBS = {
    "made", "built", "crafted", "carved", "cast", "constructed", "fashioned", "formed", "hewn", "moulded",
    "molded", "woven", "knitted", "sewn", "blown", "turned", "forged", "covered", "clad", "coated", "upholstered",
    "finished", "done", "wrapped", "lined", "plated", "dipped", "topped", "tiled", "trimmed", "edged", "faced",
    "panelled", "paneled", "surfaced", "dressed", "encased", "cased", "framed", "painted", "lacquered",
    "varnished", "stained", "glazed", "enamelled", "enameled", "gilded", "dyed", "tinted", "caked", "crusted",
    "splattered", "spattered", "dusted", "streaked", "smeared",
}  # fmt: skip
#: Of those, the verbs that are part of the look and stay in the prompt ("painted pale blue").
KEEP_VERBS = {"painted", "lacquered", "varnished", "stained", "glazed", "enamelled", "enameled", "gilded", "dyed"}
MATERIAL_PREPS = {"of", "from", "in", "with", "out"}
IMPERATIVES = {"make", "paint", "colour", "color", "turn", "render", "finish", "do", "set", "give"}
#: The noun that ends "give the X a red rubber look": the words before it are the look.
LOOK_NOUNS = {"look", "finish", "colour", "color", "appearance", "coat", "coating", "sheen", "texture", "treatment"}
FINISH_NOUNS = {"finish", "coat", "coating", "sheen", "look", "surface", "texture", "glaze", "patina"}
#: Finish adjectives too generic to name a look on their own ("the room is quiet", "the table is old").
WEAK_FINISHES = {
    "old", "new", "clean", "bright", "dark", "light", "fresh", "soft", "flat", "deep", "used", "raw", "finished",
    "coated", "painted", "clear", "muted", "plush", "smooth", "vibrant", "vivid", "saturated", "dusky",
}  # fmt: skip
#: Colour names people use as adjectives; other colour names that are nouns ("tea", "coffee", "wine") form
#: compounds before a noun ("tea kettle", "coffee table") rather than naming a colour.
COLOUR_WORDS = {
    "red", "orange", "yellow", "green", "blue", "purple", "violet", "pink", "brown", "black", "white", "grey",
    "gray", "beige", "cream", "ivory", "navy", "teal", "turquoise", "maroon", "burgundy", "crimson", "scarlet",
    "magenta", "cyan", "lilac", "lavender", "mauve", "olive", "khaki", "tan", "taupe", "charcoal", "amber",
    "emerald", "indigo", "ochre", "rust", "sage", "mint", "coral", "salmon", "peach", "plum", "mustard", "aqua",
    "cobalt", "ruby", "sapphire", "jade", "bronze", "copper", "silver", "gold", "golden", "azure", "cerulean",
    "vermilion", "umber", "sienna", "sepia", "ebony", "pearl", "rose", "blush", "fuchsia", "lime",
}  # fmt: skip
MATERIAL_ADJ = {
    "wooden": "wood", "woolen": "wool", "woollen": "wool", "silken": "silk",
    "leathern": "leather", "earthen": "earthenware", "stony": "stone", "brazen": "brass", "glassy": "glass",
    "oaken": "oak", "marbled": "marble", "metal": "metal", "plastic": "plastic", "ceramic": "ceramic",
}  # fmt: skip
DETERMINERS = {
    "the", "a", "an", "this", "that", "these", "those", "my", "our", "your", "his", "her", "its", "their", "all",
    "both", "each", "every", "some", "any", "another", "one", "two", "three", "four", "several", "many",
}  # fmt: skip
#: Words that are never the object of a material phrase on their own.
STOP_OBJECTS = {
    "thing", "things", "kind", "sort", "lot", "color", "colour", "tone", "style", "way", "side", "pair",
    "everything", "something", "nothing", "anything", "rest", "material", "materials", "there", "it", "they",
}  # fmt: skip
_ADVERBS = {"all", "both", "each", "also", "mostly", "entirely", "completely", "fully", "now", "still", "too", "then"}
_IRREGULAR = {
    "knives": "knife", "shelves": "shelf", "leaves": "leaf", "loaves": "loaf", "glasses": "glass", "dishes": "dish",
    "benches": "bench", "boxes": "box", "brushes": "brush", "matches": "match", "women": "woman", "men": "man",
    "feet": "foot", "teeth": "tooth", "mice": "mouse", "geese": "goose", "potatoes": "potato",
    "tomatoes": "tomato", "series": "series", "species": "species", "furniture": "furniture",
}  # fmt: skip


def singular(word: str) -> str:
    """A light English singulariser for nouns (no dictionary needed): pots -> pot, shelves -> shelf."""
    w = word.lower()
    if w in _IRREGULAR:
        return _IRREGULAR[w]
    if len(w) <= 3 or w.endswith(("ss", "us", "is")):
        return w
    if w.endswith("ies") and len(w) > 4:
        return w[:-3] + "y"
    if w.endswith(("ches", "shes", "xes", "sses", "zes")):
        return w[:-2]
    if w.endswith("s"):
        return w[:-1]
    return w


@dataclass(frozen=True, slots=True)
class ObjectMention:
    """An object described with a material. ``span`` is (start, end) character offsets into the text.

    ``object`` is the object phrase without determiners ("iron gate", "upstairs lamps", "red team's
    helmets"); ``head`` its singular head noun; the other words of ``object`` are qualifiers the matcher
    looks for in prim and group names.
    """

    object: str
    head: str
    prompt: str
    span: tuple[int, int]
    sentence: int
    plural: bool
    #: An exception without a look of its own ("... except the middle one"): the prims it names keep what they
    #: had, whatever the mentions before it bind (``prompt`` is "").
    exclude: bool = False

    @property
    def qualifiers(self) -> tuple[str, ...]:
        """Words of the object phrase other than the head (hyphenated words split, no stop words)."""
        words = [w for part in self.object.replace("'s", " ").split() for w in part.split("-")]
        words = ["no" if w == "without" else w for w in words]  # "without creases" ~ a prim's "NoCreases"
        out = [singular(w) for w in words if w and w not in DETERMINERS and w not in _LINK_WORDS]
        if out and out[-1] == self.head:
            out.pop()
        elif self.head in out:
            out.remove(self.head)
        return tuple(out)


#: Determiners that make a singular mention mean every one ("each spout", "every chair").
_EVERY = {"each", "every"}
_LINK_WORDS = {"on", "in", "of", "at", "by", "near", "under", "above", "over", "for", "from", "with", "without", "and"}


@dataclass(frozen=True, slots=True)
class DroppedClause:
    """A clause of a sentence with mentions that gives none of its own, and why ("except the first one": an
    exclusion without a look of its own is not applied)."""

    text: str
    span: tuple[int, int]
    reason: str


@dataclass(frozen=True, slots=True)
class ParsedSentence:
    """One sentence: its character span, its mentions, and why it has none (``reason``, else ""); ``dropped``:
    clauses that gave no mention though the sentence has some."""

    index: int
    text: str
    span: tuple[int, int]
    mentions: tuple[ObjectMention, ...]
    reason: str = ""
    dropped: tuple[DroppedClause, ...] = ()


@dataclass(frozen=True, slots=True)
class ParsedText:
    sentences: tuple[ParsedSentence, ...] = ()

    @property
    def mentions(self) -> list[ObjectMention]:
        return [m for s in self.sentences for m in s.mentions]

    @property
    def without_mentions(self) -> list[ParsedSentence]:
        return [s for s in self.sentences if not s.mentions]


@dataclass
class _Tok:
    text: str
    low: str
    tag: str
    start: int
    end: int
    merged: bool = False  # a multi-word material or colour name ("stainless steel", "pale blue")


@dataclass
class _NP:
    toks: list[_Tok]
    start: int  # token index range in the sentence
    end: int
    det: bool = False  # began with a determiner or possessive pronoun
    words: list[_Tok] = field(default_factory=list)  # tokens without leading determiners

    @property
    def text(self) -> str:
        return _join(self.words)


@cache
def visual_norms() -> dict[str, float]:
    # 40k rows on every cold parse: split the lines directly (csv.DictReader costs 4x as much here)
    lines = knowledge.data_path("perceptual_norms.tsv").read_text(encoding="utf-8").splitlines()
    col = lines[0].split("\t").index("visual")
    return {f[0]: float(f[col]) for f in (ln.split("\t") for ln in lines[1:]) if len(f) > col}


@cache
def _vocab() -> tuple[frozenset[str], frozenset[str], int]:
    """(material nouns, colour names, longest multi-word name in words, at most 3)."""
    nouns = frozenset(knowledge.material_nouns())
    colours = frozenset(knowledge.colors())
    longest = max(len(w.split()) for w in nouns | colours)
    return nouns, colours, min(longest, 3)


_WORD_RE = re.compile(r"[A-Za-z0-9]+(?:[-'][A-Za-z0-9]+)*|[^\sA-Za-z0-9]")


def _join(toks: Sequence[_Tok]) -> str:
    out = ""
    for t in toks:
        out += t.low if t.low == "'s" or not out else " " + t.low
    return out


def _material_noun(low: str) -> bool:
    nouns, _, _ = _vocab()
    return low in nouns or singular(low) in nouns or low in MATERIAL_ADJ


def _colour(t: _Tok) -> bool:
    _, colours, _ = _vocab()
    if t.low in COLOUR_WORDS or (t.merged and t.low in colours):
        return True
    return t.low in colours and _unseen(t.low)  # a rare colour name: "cerise", "celadon"


def _finish(low: str) -> bool:
    return finish_for(low) is not None or (low.endswith("ed") and finish_for(low[:-1]) is not None)


def _known(t: _Tok, strong_only: bool = False) -> bool:
    """Whether ``t`` is known to describe a material: a material noun, colour or finish."""
    if _material_noun(t.low) or _colour(t):
        return True
    if _finish(t.low) or "-" in t.low and any(_finish(p) or _material_noun(p) for p in t.low.split("-")):
        return not (strong_only and t.low in WEAK_FINISHES)
    return False


def _unseen(low: str) -> bool:
    """Whether the tagger never saw ``low`` in training: a rare word, likely a noun (a trade or wood name)."""
    return not tagger().knows(low)


@cache
def _verb_form(low: str) -> bool:
    """Whether the tagger reads ``low`` as a verb after a pronoun ("it hangs"): "sits", not "countertops"."""
    return tagger().tag(["it", low])[1][1] == "VBZ"


def _concrete(word: str) -> bool:
    vis = visual_norms()
    v = vis.get(word, vis.get(singular(word)))
    return v is None or v >= MIN_VISUAL


def _tokens(sentence: str, offset: int) -> list[_Tok]:
    raw: list[_Tok] = []
    for m in _WORD_RE.finditer(sentence.replace("\u2019", "'")):
        s, e, text = m.start() + offset, m.end() + offset, m.group()
        if text.lower().endswith("'s") and len(text) > 2:  # the possessive is a token of its own
            raw.append(_Tok(text[:-2], text[:-2].lower(), "", s, e - 2))
            raw.append(_Tok("'s", "'s", "", e - 2, e))
        else:
            raw.append(_Tok(text, text.lower(), "", s, e))
    # Merge multi-word material and colour names ("stainless steel", "pale blue", "cast iron") before tagging,
    # and show the tagger their last word so the words around them are tagged in a natural context.
    nouns, colours, longest = _vocab()
    out: list[_Tok] = []
    i = 0
    while i < len(raw):
        for n in range(longest, 1, -1):
            if i + n <= len(raw):
                phrase = " ".join(t.low for t in raw[i : i + n])
                last = raw[i + n - 1].low
                known_last = last in nouns or singular(last) in nouns or last in COLOUR_WORDS or last in colours
                if (phrase in nouns or phrase in colours) and known_last:
                    out.append(_Tok(raw[i + n - 1].text, phrase, "", raw[i].start, raw[i + n - 1].end, True))
                    i += n
                    break
        else:
            out.append(raw[i])
            i += 1
    tags = tagger().tag([t.text for t in out]) if out else []
    for t, (_, tag) in zip(out, tags, strict=True):
        t.tag = tag
        if t.merged:
            t.text = t.low
            t.tag = "NN" if t.low in nouns else "JJ"
        elif t.low == "'s":
            t.tag = "POS" if tag == "POS" else "VBZ"
        elif t.low in COPULAS or t.low in _LINK_WORDS and tag.startswith("NN"):
            t.tag = "VBZ" if t.low in COPULAS else "IN"
        elif t.low.isalpha() and not tag.startswith(("NN", "JJ")) and _unseen(t.low):
            t.tag = "NN"  # a word the tagger never saw is most likely a noun: "the bench is purpleheart"
    for a, b in zip(out, out[1:], strict=False):
        if "-" in a.low and not a.merged and a.tag.startswith(("VB", "NN")) and b.tag.startswith(("JJ", "NN")):
            if not _material_noun(a.low):
                a.tag = "JJ"  # "see-through light blue glass", "bone-white colour": a compound adjective
    for a, b in zip(out, out[1:], strict=False):
        if b.low in ("one", "ones") and (a.tag.startswith("JJ") or a.low in _PLACE_WORDS):
            b.tag = "NN" if b.low == "one" else "NNS"  # "the upper left one": a pro-form that heads the phrase
    if out and out[0].low in IMPERATIVES:  # "paint the box walls off-white": "walls" is no verb there
        for a, b, c in zip(out, out[1:], out[2:], strict=False):
            if a.tag == "DT" and b.tag.startswith("NN") and c.tag == "VBZ" and c.low.endswith("s"):
                c.tag = "NNS"
    for i, (a, b, c) in enumerate(zip(out, out[1:], out[2:], strict=False)):
        ends = c.low in COPULAS or c.tag == "MD" or c.low in {"and", "or", ","}
        if a.tag in ("DT", "PRP$") and b.tag.startswith("JJ") and ends and not _known(b):
            b.tag = "NN"  # "the tabletop is ...", "its lid and ...": a subject's last word is a noun
        elif a.low in {"and", "or", ","} and b.tag.startswith("JJ") and (c.low in COPULAS or c.tag == "MD"):
            if i > 0 and out[i - 1].tag.startswith("NN") and not _known(b):
                b.tag = "NN"  # "... lid and handle are ...": the coordinated subject's second noun
    return out


#: Ordinals and positions before a pro-form ("the first one", "the lower right one").
_PLACE_WORDS = frozenset(
    "first second third fourth fifth last middle left right top bottom front back upper lower leftmost".split()
    + ["rightmost"]
)

#: Model codes that name an object ("4wd", "4x4", "f1"): nouns, though tagged as numbers.
_CODE = re.compile(r"\d+[a-z]+\d*|[a-z]+\d+|\d+x\d+")


def _is_noun(t: _Tok) -> bool:
    return t.tag.startswith("NN") or t.merged or _material_noun(t.low) or bool(_CODE.fullmatch(t.low))


def _np_word(t: _Tok, nxt: _Tok | None) -> bool:
    """Whether ``t`` can be a word of a noun phrase (before its end)."""
    if not t.low[:1].isalnum() or t.low in COPULAS or t.low in _LINK_WORDS or t.low in {"and", "or", "but"}:
        return False
    if t.tag.startswith(("NN", "JJ", "CD")) or t.merged or _known(t):
        return True
    if t.tag in ("VBN", "VBG", "VBD") and nxt is not None and (_is_noun(nxt) or nxt.tag.startswith("JJ")):
        return True  # "reclaimed pine", "hand-thrown stoneware"
    return t.tag == "RB" and nxt is not None and nxt.tag.startswith(("JJ", "NN", "VBN")) and t.low not in _ADVERBS


def _imperative_start(toks: Sequence[_Tok]) -> bool:
    """The clause opens with an imperative: tagged a verb, or followed by a determiner ("... and paint the door
    red": a lowercase "paint" opening a clause is often tagged a noun)."""
    first = toks[0]
    if first.low not in IMPERATIVES:
        return False
    return first.tag.startswith("VB") or (len(toks) > 1 and toks[1].low in DETERMINERS)


def _noun_phrases(toks: list[_Tok]) -> list[_NP]:
    nps: list[_NP] = []
    i = 1 if toks and _imperative_start(toks) else 0
    while i < len(toks):
        j, det = i, False
        while j < len(toks) and (toks[j].tag in ("DT", "PRP$", "PDT") or toks[j].low in DETERMINERS):
            if toks[j].low in {"that", "this"} and j + 1 < len(toks) and toks[j + 1].low in COPULAS:
                break  # "that is" is a pronoun subject, not a determiner
            det, j = True, j + 1
        k = j
        while k < len(toks):
            t, nxt = toks[k], toks[k + 1] if k + 1 < len(toks) else None
            if t.low == "'s" and t.tag == "POS" and k > j:
                k += 1  # a possessive continues the phrase: "the red team's helmets"
                while k < len(toks) and toks[k].tag in ("DT", "PRP$"):
                    k += 1
                continue
            if not _np_word(t, nxt):
                break
            if k > j and _is_noun(toks[k - 1]) and toks[k - 1].tag == "NNS" and not _material_noun(toks[k - 1].low):
                break  # plurals end a compound: "cabinets line the wall"
            if (
                k > j
                and t.tag in ("NN", "NNS")
                and t.low.endswith("s")
                and nxt is not None
                and nxt.tag in ("IN", "DT", "RB", "RP", "TO", "PRP$")
            ):
                if toks[k - 1].tag == "NN" and _verb_form(t.low):
                    break  # a 3rd-person verb mis-tagged as a plural: "a sink sits under ..."
            k += 1
        words = toks[j:k]
        while words and not (_is_noun(words[-1]) or _known(words[-1]) or words[-1].tag.startswith("JJ")):
            words.pop()  # a phrase ends in a noun or adjective
            k -= 1
        if words:
            nps.append(_NP(toks[i:k], i, k, det, words))
            i = k
        else:
            i = max(i + 1, j)
    return nps


def _between(toks: list[_Tok], a: _NP, b: _NP) -> list[str]:
    return [t.low for t in toks[a.end : b.start]]


def _split_prenominal(np: _NP) -> tuple[list[_Tok], list[_Tok]] | None:
    """(object words, material words) of "a worn oak table", or None when no known material precedes a noun."""
    words = np.words
    last_pos = max((i for i, t in enumerate(words) if t.low == "'s"), default=-1)
    head_i = len(words) - 1
    if head_i <= last_pos + 1 or not _is_noun(words[head_i]):
        return None
    # the object's nouns: the trailing run of nouns that are not known materials ("tea kettle")
    k = head_i
    while k - 1 > last_pos and _is_noun(words[k - 1]) and not _known(words[k - 1], strong_only=True):
        k -= 1
    head = words[head_i]
    if _known(head, strong_only=True) and not (head.tag == "NNS" and singular(head.low) != head.low):
        return None  # the phrase ends in a material word: no object of its own
    mat_end = k
    mat_start = mat_end
    while mat_start - 1 > last_pos and _known(words[mat_start - 1]):
        mat_start -= 1
    material = words[mat_start:mat_end]
    if not material or not any(_known(t, strong_only=True) for t in material):
        return None
    return words[:mat_start] + words[mat_end:], material


def _prompt(words: Sequence[_Tok], verb: str = "") -> str:
    out = [MATERIAL_ADJ.get(t.low, t.low) for t in words if t.low not in DETERMINERS]
    return " ".join(([verb] if verb else []) + out)


def _predicate(toks: list[_Tok], i: int, nps_at: dict[int, _NP]) -> tuple[str, int] | None:
    """The material prompt starting at token ``i`` (after a copula or a subject), and the token index after it."""
    n = len(toks)
    while i < n and (toks[i].low in _ADVERBS or toks[i].tag == "RB" and toks[i].low in {"all", "both", "mostly"}):
        i += 1
    if i >= n:
        return None
    t = toks[i]
    verb = ""
    nxt_low = toks[i + 1].low if i + 1 < n else ""
    if t.low in MATERIAL_VERBS and (nxt_low in MATERIAL_PREPS or t.low in KEEP_VERBS or t.low == "made"):
        verb = t.low if t.low in KEEP_VERBS else ""
        i += 1
        while i < n and toks[i].low in _ADVERBS | {"entirely", "wholly", "mainly", "mostly"}:
            i += 1
        if i < n and toks[i].low == "out" and i + 1 < n and toks[i + 1].low == "of":
            i += 2
        elif i < n and toks[i].low in MATERIAL_PREPS:
            i += 1
        np = nps_at.get(i)
        if np is None:
            adj = _adjectives(toks, i)
            if adj and verb:
                return _prompt(adj[0], verb), adj[1]
            return None
        if np.det and not any(_known(w) for w in np.words):
            return None
        if not verb and _count_plural(np):
            return None  # "covered in posters"
        return _prompt(np.words, verb), np.end
    if t.low == "in" and i + 1 < n:
        np = nps_at.get(i + 1)  # "the sofa is in green velvet" (not "in the corner")
        if np is not None and not np.det and not _count_plural(np):
            return _prompt(np.words), np.end
        return None
    np = nps_at.get(i)
    if np is not None:
        if np.det:
            known = [w for w in np.words if _known(w, strong_only=True)]
            split = _split_prenominal(np)
            if split is not None and split[0] and split[0][-1].low in FORMS:
                return _prompt(np.words[:-1]), np.end  # "an oily concrete slab": a form of the material
            if not known or split is not None:
                return None  # "a gift from my aunt", "a brass lamp" (an object, not a material)
            return _prompt(np.words), np.end
        if not any(_is_noun(w) for w in np.words):
            if not any(_known(w, strong_only=True) or _unseen(w.low) for w in np.words):
                return None  # "the room is quiet" (but "the wall is tadelakt": a word the tagger never saw)
        elif _count_plural(np):
            return None
        first = np.words[0]
        if first.tag.startswith("VB") and first.low not in MATERIAL_VERBS and not _known(first):
            # "is sleeping", "is standing" - but a participle before a material describes it: "honed marble"
            if not (first.tag == "VBN" and any(_known(w, strong_only=True) for w in np.words[1:])):
                return None
        return _prompt(np.words), np.end
    adj = _adjectives(toks, i)
    if adj and any(_known(w, strong_only=True) or _unseen(w.low) for w in adj[0]):
        return _prompt(adj[0]), adj[1]
    return None


def _adjectives(toks: list[_Tok], i: int) -> tuple[list[_Tok], int] | None:
    j = i
    while j < len(toks) and (toks[j].tag.startswith("JJ") or toks[j].tag == "VBN" or _known(toks[j])):
        j += 1
    return (toks[i:j], j) if j > i else None


#: Weak finish words that still describe a surface's tone before a plural ("dark roasted seeds").
_TONE_WORDS = frozenset({"dark", "light", "bright", "deep"})


def _count_plural(np: _NP) -> bool:
    """A bare plural count noun ("covered in posters") - unless a colour or finish word describes it as a
    material ("dark roasted seeds", "golden toasted grains")."""
    head = np.words[-1]
    if any(_known(w, strong_only=True) or w.low in _TONE_WORDS for w in np.words[:-1]):
        return False
    return head.tag == "NNS" and not _known(head) and head.low != singular(head.low)


def _with_finish(toks: list[_Tok], j: int) -> list[str]:
    """The words of a following "with a polished finish", "with a matte lacquer coat", "with a satin sheen": every
    word before the finish noun is kept (the predictor reads the ones the finish table does not know), at most
    four."""
    if j >= len(toks) or toks[j].low != "with":
        return []
    k, words = j + 1, list[str]()
    while k < len(toks) and toks[k].low not in FINISH_NOUNS and len(words) < 4:
        t = toks[k]
        if not t.low[:1].isalnum() or t.low in _LINK_WORDS or t.low in COPULAS:
            return []
        if t.tag != "DT" and t.low not in DETERMINERS:
            words.append(t.low)
        k += 1
    return words if words and k < len(toks) and toks[k].low in FINISH_NOUNS else []


def _finish_clause(toks: list[_Tok]) -> tuple[list[_Tok], list[str]]:
    """A catalogue item without its "with a satin sheen" (and those words): "polished steel with a satin sheen"
    -> (polished steel, [satin])."""
    for i, t in enumerate(toks):
        if t.low == "with" and i > 0:
            words = _with_finish(toks, i)
            if words:
                return toks[:i], words
    return toks, []


def _owner(words: list[_Tok]) -> list[_Tok]:
    """ "the lamp's surface", "the table's finish": the object is the owner, the finish noun says nothing more."""
    if len(words) >= 3 and words[-1].low in FINISH_NOUNS and words[-2].low == "'s":
        return words[:-2]
    return words


def _object_ok(words: Sequence[_Tok], any_tag: bool = False) -> bool:
    nouns = [w for w in words if (_is_noun(w) or any_tag) and w.low != "'s"]
    if not nouns:
        return False
    head = nouns[-1].low
    return head not in STOP_OBJECTS and head not in FINISH_NOUNS and _concrete(head)


#: What joins coordinated noun phrases: "the cups and plates", "walls, floors, or the ceiling".
_JOINED = (["and"], [","], ["or"], [",", "and"], [",", "or"])


@dataclass
class _Scan:
    """One sentence's noun phrases and what the rules have decided about them so far."""

    toks: list[_Tok]
    nps: list[_NP]
    found: dict[int, tuple[list[_Tok], str]] = field(default_factory=dict)  # np index -> (object words, prompt)
    spans: dict[int, tuple[int, int]] = field(default_factory=dict)  # np index -> characters, when wider than it
    used: set[int] = field(default_factory=set)  # noun phrases that are a predicate (their words are the material)

    def __post_init__(self) -> None:
        self.nps_at = {np.start: np for np in self.nps}
        self.imperative = bool(self.toks) and _imperative_start(self.toks)

    def joined(self, a: int, b: int) -> list[str]:
        return _between(self.toks, self.nps[a], self.nps[b])


def _subject_group(s: _Scan, gi: int) -> list[int]:
    """A coordination of subjects: "the cups and plates", "the walls and the ceiling"."""
    group = [gi]
    while group[-1] + 1 < len(s.nps) and s.joined(group[-1], group[-1] + 1) in _JOINED:
        group.append(group[-1] + 1)
    return group


def _qualified_subject(s: _Scan, group: list[int]) -> tuple[dict[int, list[_Tok]], int]:
    """The subject words of each phrase of ``group`` and where its predicate may start. "the lamp on the desk is
    brass": a prepositional phrase qualifies the subject ("the pyramid without creases is marble": with /
    without too, when a copula follows the phrase)."""
    toks, nps, gi = s.toks, s.nps, group[0]
    subject_of = {g: _owner(nps[g].words) for g in group}
    j = nps[group[-1]].end
    if len(group) == 1 and j < len(toks) and toks[j].low in _LINK_WORDS - {"and"}:
        nxt = s.nps_at.get(j + 1)
        after = toks[nxt.end] if nxt is not None and nxt.end < len(toks) else None
        if nxt is not None and after is not None and (after.low in COPULAS or after.tag == "MD"):
            subject_of = {gi: nps[gi].words + toks[j : nxt.end]}
            s.used.add(nps.index(nxt))
            j = nxt.end
    return subject_of, j


#: Verbs followed by "like" and the look: "looks like marble", "should look like crystal".
_LOOK_VERBS = frozenset({"looks", "look", "seems", "seem", "appears", "appear", "feels", "feel"})


def _verb_predicate(s: _Scan, j: int) -> tuple[str, int] | None:
    """The material a verb at ``j`` gives its subject: "is brass", "will be oak", "looks like marble", "made of
    oak", "chairs in red velvet"."""
    toks, nps_at = s.toks, s.nps_at
    if j >= len(toks):
        return None
    t = toks[j]
    if t.tag == "MD" or t.low in {"has", "have", "had", "to"}:
        k = j + 1
        while k < len(toks) and toks[k].low in {"be", "been", "not"} | _ADVERBS:
            k += 1
        if k > j + 1 and toks[k - 1].low in {"be", "been"}:
            return _predicate(toks, k, nps_at)
        if k + 1 < len(toks) and toks[k].low in _LOOK_VERBS and toks[k + 1].low == "like":
            return _predicate(toks, k + 2, nps_at)  # "the vase should look like clear faceted crystal"
        return None
    if t.low in COPULAS or t.low == "'s" and t.tag == "VBZ":
        like = j + 1 < len(toks) and toks[j + 1].low == "like" and t.low in _LOOK_VERBS
        return _predicate(toks, j + 2 if like else j + 1, nps_at)
    if t.low in MATERIAL_VERBS and t.tag in ("VBN", "VBD", "JJ"):
        return _predicate(toks, j, nps_at)  # "a table made of oak", "chairs painted pale blue"
    if t.low == "in" or t.low == "of" and j + 1 < len(toks):
        np = nps_at.get(j + 1)
        if np is not None and not np.det and _known(np.words[-1], strong_only=True):
            return (_prompt(np.words), np.end)  # "chairs in red velvet", "a bench of solid oak"
    return None


def _imperative(s: _Scan, gi: int, group: list[int]) -> tuple[str, int] | None:
    """An imperative's object and material: "paint the door red", "make the tires worn black rubber". When the
    material is chunked into the object's phrase ("make the bookshelf walnut", "make the lamp brass and the shade
    linen"), each phrase's last word is the material: recorded in ``s.found``, and None returned."""
    toks, nps = s.toks, s.nps
    after_and = gi > 0 and s.joined(gi - 1, gi) in (["and"], [","], [",", "and"])
    if not s.imperative or not (gi == 0 or after_and):
        return None
    verb = "painted" if toks[0].low == "paint" else ""
    last = nps[group[-1]]
    if group[-1] + 1 < len(nps):
        nxt = nps[group[-1] + 1]
        if toks[0].low == "give" and nxt.start == last.end:  # "give the figure a red rubber look"
            if len(nxt.words) > 1 and nxt.words[-1].low in LOOK_NOUNS:
                return (_prompt(nxt.words[:-1]), nxt.end)
            if nxt.end < len(toks) and toks[nxt.end].low in LOOK_NOUNS:  # "look" tagged a verb
                return (_prompt(nxt.words), nxt.end + 1)
    if toks[0].low == "give":
        return None  # "give the van black rubber tyres": the tyres' look, read as prenominal
    if group[-1] + 1 < len(nps):
        nxt = nps[group[-1] + 1]
        if nxt.start == last.end or _between(toks, last, nxt) in (["out", "of"], ["in"], ["into"]):
            if not (nxt.det and _split_prenominal(nxt) is not None):
                return (_prompt(nxt.words, verb), nxt.end)
    for g in group:
        split = _object_then_material(nps[g].words, object_first=True)
        if split is not None and _object_ok(split[0], any_tag=True):
            s.found[g] = (split[0], _prompt(split[1], verb))
    return None


def _predicated(s: _Scan) -> None:
    """Subjects with a predicate: copulas, material verbs, modals, imperatives (into ``s.found``)."""
    gi = 0
    while gi < len(s.nps):
        group = _subject_group(s, gi)
        last = s.nps[group[-1]]
        subject_of, j = _qualified_subject(s, group)
        pred = _verb_predicate(s, j)
        if pred is None:
            pred = _imperative(s, gi, group)
        if pred is None:
            gi += 1
            continue
        prompt, end = pred
        prompt = " ".join(_with_finish(s.toks, end) + [prompt])
        for g, words in subject_of.items():
            if _object_ok(words):
                s.found[g] = (list(words), prompt)
        for k2, np in enumerate(s.nps):
            if np.start >= last.end and np.end <= end:
                s.used.add(k2)
        gi = next((k2 for k2, np in enumerate(s.nps) if np.start >= end), len(s.nps))


def _gapped(s: _Scan) -> None:
    """A second subject whose verb is left out after "and": "the top-left strip should be gold and the
    bottom-right strip natural rubber" - a phrase with a determiner, written object then look, after a mention."""
    for k in range(1, len(s.nps)):
        np = s.nps[k]
        if k in s.found or k in s.used or not np.det or not (k - 1 in s.found or k - 1 in s.used):
            continue
        if s.joined(k - 1, k) not in (["and"], [","], [",", "and"]) or s.imperative:
            continue
        split = _object_then_material(np.words, object_first=True)
        nxt = s.nps[k + 1] if k + 1 < len(s.nps) else None
        if split is None and nxt is not None and nxt.start == np.end and not nxt.det:
            if all(_material_word(t) for t in nxt.words) and any(_known(t, strong_only=True) for t in nxt.words):
                split = (np.words, nxt.words)  # "... and the chairs pine": a plural ends its own phrase
                s.used.add(k + 1)
        if split is not None and _object_ok(split[0]):
            s.found[k] = (split[0], _prompt(split[1]))


def _prenominal(s: _Scan) -> None:
    """Prenominal materials: "a worn oak table", and the bare nouns coordinated with it: "copper pots and pans"."""
    nps = s.nps
    for k, np in enumerate(nps):
        if k in s.found or k in s.used:
            continue
        split = _split_prenominal(np)
        if split is None:
            continue
        obj, material = split
        if not _object_ok(obj):
            continue
        prompt = " ".join(_with_finish(s.toks, np.end) + [_prompt(material)])
        s.found[k] = (obj, prompt)
        s.spans[k] = (np.words[0].start, np.words[-1].end)
        k2 = k
        while k2 + 1 < len(nps) and s.joined(k2, k2 + 1) in (["and"], [","], ["or"], [",", "and"]):
            nxt = nps[k2 + 1]
            if nxt.det or k2 + 1 in s.found or k2 + 1 in s.used or len(nxt.words) != 1 or not _object_ok(nxt.words):
                break
            s.found[k2 + 1] = (nxt.words, prompt)
            k2 += 1


def _mentions(toks: list[_Tok], sent: int) -> tuple[list[ObjectMention], str]:
    s = _Scan(toks, _noun_phrases(toks))
    _predicated(s)
    _gapped(s)
    _prenominal(s)
    nps = s.nps
    out = []
    for k, (words, prompt) in sorted(s.found.items()):
        nouns = [w for w in words if _is_noun(w) and w.low != "'s"] or [words[-1]]
        head = nouns[-1] if not any(w.low in _LINK_WORDS for w in words) else _head_before_link(words)
        # "each teapot's spout", "every chair": a singular that means all of them
        every = k < len(nps) and any(t.low in _EVERY for t in nps[k].toks[: len(nps[k].toks) - len(nps[k].words)])
        out.append(
            ObjectMention(
                _join(words),
                singular(head.low),
                " ".join(prompt.split()),
                s.spans.get(k, (words[0].start, words[-1].end)),
                sent,
                singular(head.low) != head.low or every,
            )
        )
    if out:
        return out, ""
    if not nps or not any(_object_ok(np.words) for np in nps):
        return [], "no object named"
    return [], "no material phrase"


def _material_word(t: _Tok) -> bool:
    """A word that can only describe the look here: a material, colour or finish, or an adjective or participle."""
    participle = t.tag == "VBD" and t.low.endswith("ed")  # "honed" after a noun is tagged a past tense
    return _known(t) or t.tag.startswith("JJ") or t.tag in ("VBN", "VBG") or participle or t.low in FINISH_NOUNS


def _object_then_material(words: Sequence[_Tok], object_first: bool = False) -> tuple[list[_Tok], list[_Tok]] | None:
    """(object, material) of a phrase written object first: "tires worn black rubber", "body cobalt blue glaze",
    "back wall bright red", "kitchen table walnut" - the shortest object (ending in a noun that is not a known
    material, or a plural one: "tires") after which every word describes the look and one of them is a
    material, colour or finish. The tagger's tag of the object's last word is not trusted ("lamp" as JJ)."""
    for first_known in (True, False):  # a look that starts with a known word first: "floor grid | dark grey"
        for i in range(1, len(words)):
            obj, mat = list(words[:i]), list(words[i:])
            end = obj[-1]
            if end.low in _LINK_WORDS:
                continue  # "polished steel with | a satin sheen" names no object
            plural = end.tag == "NNS" and singular(end.low) != end.low
            # an object that is also a material's name ("make the rug oak") when the phrase is written object first
            named = object_first and i == 1 and _is_noun(end) and not _colour(end)
            if _colour(end) or _finish(end.low) or (_known(end, strong_only=True) and not plural and not named):
                continue
            participle = end.low.endswith("ed") and len(end.low) >= 5 and not _material_noun(end.low)
            if end.low in MATERIAL_VERBS or participle or (end.tag in ("VBN", "VBD", "VBG") and not _is_noun(end)):
                continue  # a participle describes the look: "wrapped rattan", "galvanised steel" have no object
            if first_known and not _known(mat[0]):
                continue
            if len(mat) > 1 and end.tag == "NN" and mat[0].tag == "NN" and not (_colour(mat[0]) or _finish(mat[0].low)):
                continue  # two singular nouns run on: a compound ("candy apple red paint"), not object | material
            if all(_material_word(t) for t in mat) and any(_known(t, strong_only=True) for t in mat):
                return obj, mat
    return None


#: Label words of a catalogue line that name no object ("Tractor notes:", "4x4 brief:", "Sedan, showroom spec:").
LABEL_TAGS = {
    "note", "notes", "brief", "spec", "specs", "showroom", "look", "looks", "lookdev", "material", "materials",
    "finish", "finishes", "shading", "palette", "sheet", "callout", "callouts", "breakdown",
}  # fmt: skip
_LABEL = re.compile(r"^\s*(?P<label>[^:;.]{1,60}?)\s*(?::|\s[-\u2013\u2014]\s)\s*(?P<rest>\S.*)$", re.S)
_ITEM_SPLIT = re.compile(r",\s*(?:and\s+)?|\s+and\s+")


def _catalogue(piece: str, offset: int, sent: int, piece_toks: list[_Tok]) -> list[ObjectMention]:
    """Catalogue and note lines that have no verb: "Spout: brushed copper.", "Van: rims brushed aluminium, tires
    black rubber.", "Rims - polished chrome", "Van body in pearlescent white paint, back lights in red glass",
    "olive drab paint on the body". A label before ":" or a spaced dash names the object of an item that is only a
    material ("Sedan: candy apple red paint, smoked glass windows"); after the label, a clause with its own verb
    is read as a sentence. Each comma item is "X in Y", "Y on X", object then material, or material then object.
    ``piece_toks``: the piece's tokens, as the sentence reading tagged them."""
    m = _LABEL.match(piece)
    label: list[_Tok] = []
    rest, at = piece, 0
    said = _tokens(m.group("label"), offset + m.start("label")) if m else []
    verbs = said[1:] if said and said[0].low in LABEL_TAGS else said  # "Look dev note": a label word, not "look"
    if m and (_verb_tagged(verbs) or any(t.tag == "MD" for t in verbs)):
        return []  # "The chairs are oak: the seats are velvet" is a sentence, not a label
    if m:
        label = [t for t in said if t.low[:1].isalnum()]
        label = [t for t in label if t.low not in LABEL_TAGS and t.low not in DETERMINERS]
        links = [i for i, t in enumerate(label) if t.low in _LINK_WORDS]
        label = label[links[-1] + 1 :] if links else label  # "Look dev note for the sedan": the sedan
        rest, at = m.group("rest"), m.start("rest")
        toks = _tokens(rest, offset + at)
        if _verb_tagged(toks):
            words = [t for t in toks if t.low[:1].isalnum()]
            owner = [t for t in label if _is_noun(t)][-1:]
            if owner and len(words) > 1 and words[0].low in IMPERATIVES and words[1].low in ("it", "them"):
                # "Look dev note for the sedan: make it green" - the pronoun is the label's object
                i = toks.index(words[1])
                toks = [*toks[:i], _Tok("the", "the", "DT", words[1].start, words[1].start), *owner, *toks[i + 1 :]]
            return [_owned(x, label) for x in _mentions(toks, sent)[0]]
    elif _verb_tagged(piece_toks):
        return []
    out: list[ObjectMention] = []
    pos = 0
    for sep in [*_ITEM_SPLIT.finditer(rest), None]:
        end = sep.start() if sep else len(rest)
        toks = [t for t in _tokens(rest[pos:end], offset + at + pos) if t.low[:1].isalnum() or t.low == "'s"]
        toks, finish = _finish_clause([t for t in toks if t.low not in DETERMINERS])
        pos = sep.end() if sep else len(rest)
        got = _catalogue_item(toks, label)
        if got is not None:
            obj, mat = got
            mat = [*(_Tok(w, w, "JJ", mat[0].start, mat[0].start) for w in finish), *mat]
            nouns = [w for w in obj if _is_noun(w) and w.low != "'s"] or [obj[-1]]
            head = singular(nouns[-1].low)
            span = (obj[0].start, obj[-1].end)
            mention = ObjectMention(_join(obj), head, _prompt(mat), span, sent, head != nouns[-1].low)
            out.append(mention if obj is label else _owned(mention, label))
    return out


def _owned(m: ObjectMention, label: Sequence[_Tok]) -> ObjectMention:
    """A mention under a catalogue label names the label's object as its owner: "Ambulance: the body is white"
    is the ambulance's body (the label's words are qualifiers the matcher looks for)."""
    words = [t.low for t in label if t.low[:1].isalnum()]
    if not words or all(w in m.object.split() for w in words):
        return m
    return ObjectMention(f"{' '.join(words)} {m.object}", m.head, m.prompt, m.span, m.sentence, m.plural)


def _verb_tagged(toks: Sequence[_Tok]) -> bool:
    """A clause verb the tagger reads as a verb ("paint" in "red paint" is a noun): a copula, an imperative that
    opens the clause, or a material verb after a subject ("Teapot handles: wrapped rattan" has none)."""
    words = [t for t in toks if t.low[:1].isalnum()]
    for i, t in enumerate(words):
        if t.low in COPULAS or (i == 0 and t.low in IMPERATIVES and t.tag == "VB"):
            return True
        if i > 0 and t.low in _CLAUSE_VERBS and t.tag.startswith("VB"):  # after a subject: "chairs painted blue"
            return True
    return False


def _only_look(toks: Sequence[_Tok]) -> bool:
    """Adjectives, participles, colours and finishes before a known material, no other noun: "glowing orange
    molten glass", "thick wool", "satin black plastic" (not "tires black rubber", "smoked glass windows")."""
    if not toks or not _known(toks[-1], strong_only=True):
        return False
    for t in toks[:-1]:
        adjective = t.tag.startswith("JJ") or t.tag in ("VBN", "VBG") or _colour(t) or _finish(t.low)
        if not adjective or (t.tag.startswith("NN") and not _colour(t) and not _finish(t.low)):
            return False
    return True


def _catalogue_item(toks: list[_Tok], label: list[_Tok]) -> tuple[list[_Tok], list[_Tok]] | None:
    if not toks:
        return None
    if label and _only_look(toks) and _object_ok(label, any_tag=True):
        return label, toks  # "Vase: glowing orange molten glass" - the adjectives describe the glass
    strong = [t for t in toks if _known(t, strong_only=True)]
    for i, t in enumerate(toks):  # "back lights in red glass" / "olive drab matte paint on the body"
        if t.low in ("in", "on") and 0 < i < len(toks) - 1:
            left, right = toks[:i], toks[i + 1 :]
            obj, mat = (left, right) if t.low == "in" else (right, left)
            if _is_noun(obj[-1]) and any(_known(x, strong_only=True) for x in mat) and _object_ok(obj, any_tag=True):
                return obj, mat
    split = _object_then_material(toks)
    if split is not None and _object_ok(split[0], any_tag=True):
        return split
    nps = _noun_phrases(toks)
    if len(nps) == 1 and nps[0].start == 0 and nps[0].end == len(toks):
        pre = _split_prenominal(nps[0])
        if pre is not None and _object_ok(pre[0]):
            return pre
    if strong and label and all(_material_word(t) or _is_noun(t) for t in toks) and _object_ok(label, any_tag=True):
        return label, toks  # an item that is only a look: the label's object takes it
    return None


def _head_before_link(words: Sequence[_Tok]) -> _Tok:
    """The head of "lamp on the desk": the last noun before the first linking preposition."""
    i = next(i for i, w in enumerate(words) if w.low in _LINK_WORDS)
    nouns = [w for w in words[:i] if _is_noun(w)]
    return nouns[-1] if nouns else words[0]


def parse_text(text: str) -> ParsedText:
    """Every sentence of ``text`` with its object/material mentions (or the reason it has none)."""
    if len(text) > MAX_CHARS:
        raise InputError(f"text is {len(text):,} characters; expected at most {MAX_CHARS:,}")
    sentences: list[ParsedSentence] = []
    for c0, c1 in _chunks(text):
        for s, e in sentence_spans(text[c0:c1]):
            si = len(sentences)
            chunk = text[c0 + s : c0 + e]
            for part_s, part_e in _clauses(chunk):
                piece = chunk[part_s:part_e]
                if not piece.strip():
                    continue
                at = c0 + s + part_s
                mentions, reason, dropped = _read_clause(piece, at, si)
                prev = sentences[-1] if sentences and sentences[-1].index == si else None
                if not mentions and prev is not None and prev.mentions:
                    mentions = _same_look(piece, at, si, prev.mentions[-1])  # "- the inside piece too"
                if not mentions and _has_material_word(piece):  # kept when another clause has mentions
                    span = (at, at + len(piece.rstrip()))
                    dropped += (DroppedClause(" ".join(piece.split()).strip(" ,;."), span, reason or "no mention"),)
                prev = sentences[-1] if sentences and sentences[-1].index == si else None
                if prev is not None:  # a second clause of the same sentence (after a ';')
                    merged = prev.mentions + tuple(mentions)
                    why = "" if merged else prev.reason
                    sentences[-1] = ParsedSentence(si, prev.text, prev.span, merged, why, prev.dropped + dropped)
                else:
                    text_ = " ".join(chunk.split())
                    sentences.append(ParsedSentence(si, text_, (c0 + s, c0 + e), tuple(mentions), reason, dropped))
    return ParsedText(tuple(_report_dropped(x) for x in sentences))


def _report_dropped(sentence: ParsedSentence) -> ParsedSentence:
    """Dropped clauses matter only beside mentions: a sentence without any is reported whole."""
    return sentence if sentence.mentions or not sentence.dropped else replace(sentence, dropped=())


def _read_clause(piece: str, at: int, si: int) -> tuple[list[ObjectMention], str, tuple[DroppedClause, ...]]:
    """One clause's mentions (its reason when none), reading asides in parentheses and "except ..., which is ..."
    on their own: "The lamp (the one by the window) is brass" is the lamp; "The boxes are grey plastic, except the
    first one, which is red enamel" is the boxes and the first box."""
    main, asides = _without_asides(piece)
    cut = _EXCEPT.search(main)
    end = len(main.rstrip().rstrip(".!?"))  # the full stop stays: the tagger reads "grey" before it as it should
    body = main[: cut.start()] + " " * (end - cut.start()) + main[end:] if cut else main
    mentions, reason = _read_piece(body, at, si)
    dropped: list[DroppedClause] = []
    if cut:
        got = _exception(main, cut, at, si, mentions)
        if got:
            mentions += got
        else:
            span = (at + cut.start(), at + len(main.rstrip(" .")))
            why = "an exception names no object of the mentions before it"
            dropped.append(DroppedClause(" ".join(main[cut.start() :].split()).strip(" ,."), span, why))
    for a, b in asides:
        inner, _ = _read_piece(piece[a:b], at + a, si)
        look = [] if inner else [t for t in _tokens(piece[a:b], at + a) if t.low[:1].isalnum()]
        if look and _only_look(look):
            mentions = _aside_look(piece, a, at, si, look, mentions)  # "the vase is glass (frosted)"
        elif look and all(_colour(t) or _finish(t.low) or t.tag == "RB" for t in look) and mentions:
            mentions = _aside_look(piece, a, at, si, look, mentions)
        else:
            mentions += inner
            if not inner and _has_material_word(piece[a:b]):
                why = "an aside in parentheses names no object"
                dropped.append(DroppedClause(piece[a:b], (at + a, at + b), why))
    return mentions, "" if mentions else reason, tuple(dropped)


def _aside_look(
    piece: str, a: int, at: int, si: int, look: list[_Tok], mentions: list[ObjectMention]
) -> list[ObjectMention]:
    """An aside that is only a look: it describes the look of the mention just before it ("the vase is glass
    (frosted)"), or gives the object just before it its look ("the handles (brushed brass) are on the doors")."""
    words = " ".join(t.low for t in look)
    before = [m for m in mentions if m.span[1] <= at + a]
    if before and not _material_noun(look[-1].low):
        last = before[-1]
        return [replace(m, prompt=f"{words} {m.prompt}") if m is last else m for m in mentions]
    toks = [t for t in _tokens(piece[: a - 1], at) if t.low[:1].isalnum()]
    nouns = [t for t in toks if _is_noun(t)]
    if not nouns or not _object_ok(nouns[-1:]):
        return mentions
    head = nouns[-1]
    mention = ObjectMention(
        head.low, singular(head.low), _prompt(look), (head.start, head.end), si, singular(head.low) != head.low
    )
    return [*mentions, mention]


def _read_piece(piece: str, at: int, si: int) -> tuple[list[ObjectMention], str]:
    toks = _tokens(piece, at)
    mentions, reason = _mentions(toks, si)
    labelled = _LABEL.match(piece) is not None
    if not mentions or labelled or not _verb_tagged(toks):  # a catalogue line: "Spout: brushed copper."
        listed = _catalogue(piece, at, si, toks)
        if len(listed) > len(mentions) or (listed and labelled and len(listed) == len(mentions)):
            mentions, reason = listed, ""
    return mentions, reason


_PAREN = re.compile(r"\(([^()]{1,300})\)")
#: "except (for) X, which is Y", "apart from X - Y", "but the lid, which is brass": an exception and its own look.
_EXCEPT = re.compile(
    r",?\s*\b(?:except(?:\s+for)?|apart\s+from|other\s+than|save\s+for|but)\s+(?=the\b|for\b|its\b|their\b)", re.I
)
_EXCEPT_LOOK = re.compile(r"\s*(?:,\s*(?:which|that|who)\s+(?:is|are)|\s(?:is|are)|\s[-\u2013\u2014:])\s+", re.I)
#: Words that stand for the object named before them ("the first one").
_PRO_FORMS = {"one": False, "ones": True}


def _without_asides(piece: str) -> tuple[str, list[tuple[int, int]]]:
    """The piece with each parenthesised aside blanked (offsets kept), and where the asides' texts are."""
    spans = [(m.start(1), m.end(1)) for m in _PAREN.finditer(piece)]
    out = piece
    for m in _PAREN.finditer(piece):
        out = out[: m.start()] + " " * (m.end() - m.start()) + out[m.end() :]
    return out, spans


def _exception(main: str, cut: re.Match[str], at: int, si: int, before: Sequence[ObjectMention]) -> list[ObjectMention]:
    """The mention of "except the first one, which is red enamel": the first of the objects just named (a pro-form
    "one" stands for their head noun), with its own look."""
    rest = main[cut.end() :]
    if not before:
        return []
    look = _EXCEPT_LOOK.search(rest)
    who, what = (rest[: look.start()], rest[look.end() :].rstrip(" .")) if look else (rest.rstrip(" ."), "")
    owner = before[-1]
    words = [
        (owner.head + ("s" if _PRO_FORMS[w.lower()] else "")) if w.lower() in _PRO_FORMS else w for w in who.split()
    ]
    span = (at + cut.end(), at + cut.end() + len(rest.rstrip(" .")))
    written = " ".join(w for w in who.split() if w.lower() not in DETERMINERS or w.lower() in _PRO_FORMS)
    if what:
        got, _ = _mentions(_tokens(f"{' '.join(words)} is {what}", at + cut.end()), si)
        return [replace(m, span=span, object=written.lower()) for m in got]  # "first one" as written
    toks = [t for t in _tokens(" ".join(words), at + cut.end()) if t.low[:1].isalnum() and t.low not in DETERMINERS]
    nouns = [t for t in toks if _is_noun(t)]
    if not nouns:
        return []
    head = singular(nouns[-1].low)
    return [ObjectMention(written.lower(), head, "", span, si, head != nouns[-1].low, exclude=True)]


def _has_material_word(text: str) -> bool:
    nouns, colours, _ = _vocab()
    return any(w in nouns or w in colours or _finish(w) for w in re.findall(r"[a-z]+", text.lower()))


def _clauses(sentence: str) -> list[tuple[int, int]]:
    """Split at semicolons and blank lines, and at ", and" / ", but" / ", while" between two clauses that each
    have their own verb ("The table is oak, and the lamp's surface is brass"; "Paint the walls off-white, and
    make the back wall red"): each part is read on its own (a single line break is not a break: descriptions
    wrap; "the cups, and the plates are white" is one clause: its first part has no verb)."""
    cuts = [(m.start(), m.end()) for m in re.finditer(r";|\n\s*\n", sentence)]
    for m in _DASH_CLAUSE.finditer(sentence):  # "The box is cast iron - the inside piece too"
        if _has_verb(sentence[: m.start()]):
            cuts.append((m.start(), m.end()))
    for m in _AND_IMPERATIVE.finditer(sentence):  # "paint the ambulance yellow and make its windows frosted glass"
        if _has_verb(sentence[: m.start()]):
            cuts.append((m.start(), m.end()))
    for m in _COORDINATION.finditer(sentence):
        left = sentence[max([0, *(e for _, e in cuts if e <= m.start())]) : m.start()]
        right = sentence[m.end() :]
        if _has_verb(left) and _has_verb(right.split(",")[0]):
            cuts.append((m.start(), m.end()))
    out, start = [], 0
    for a, b in sorted(cuts):
        out.append((start, a))
        start = b
    out.append((start, len(sentence)))
    return out


#: A spaced dash before a phrase with a determiner: a clause of its own when the part before it has a verb.
_DASH_CLAUSE = re.compile(r"\s[-\u2013\u2014]\s+(?=(?:the|its|their|and)\b)", re.IGNORECASE)
_TOO = re.compile(r"^\W*(?:and\s+)?(?:the|its|their)?\s*(?P<obj>[A-Za-z][\w' -]*?)\s+(?:too|as well)\b", re.IGNORECASE)


def _same_look(piece: str, at: int, si: int, before: ObjectMention) -> list[ObjectMention]:
    """ "..., the lid too", "- and the inside piece too": the object takes the look just named."""
    m = _TOO.match(piece)
    if m is None:
        return []
    toks = [t for t in _tokens(m.group("obj"), at + m.start("obj")) if t.low[:1].isalnum()]
    nouns = [t for t in toks if _is_noun(t)]
    if not nouns or not _object_ok(nouns[-1:]):
        return []
    head = singular(nouns[-1].low)
    span = (toks[0].start, toks[-1].end)
    return [ObjectMention(_join(toks), head, before.prompt, span, si, head != nouns[-1].low)]


_AND_IMPERATIVE = re.compile(r"\s+and\s+(?=(?:make|paint|colour|color|turn|give|set)\s)", re.IGNORECASE)
_COORDINATION = re.compile(r",\s*(?:and|but|while|whereas)\s+", re.IGNORECASE)
_CLAUSE_VERBS = COPULAS | MATERIAL_VERBS | IMPERATIVES | {"'s"}


def _has_verb(text: str) -> bool:
    words = re.findall(r"[a-z']+", text.lower().replace("\u2019", "'"))
    return any(w in _CLAUSE_VERBS for w in words)


def parse(text: str) -> list[ObjectMention]:
    """Object/material mentions in ``text``, in reading order.

    >>> [(m.object, m.prompt) for m in parse("A worn oak table and copper pots and pans.")]
    [('table', 'worn oak'), ('pots', 'copper'), ('pans', 'copper')]
    """
    return parse_text(text).mentions


#: Punkt runs on pieces of at most this many characters (its regexes have a time limit per call).
CHUNK_CHARS = 20_000
_BREAK = re.compile(r"\n\s*\n|(?<=[.!?])\s+")


def _chunks(text: str) -> list[tuple[int, int]]:
    """Split long text at paragraph or sentence breaks into spans of at most ~CHUNK_CHARS characters."""
    if len(text) <= CHUNK_CHARS:
        return [(0, len(text))]
    out, start = [], 0
    while len(text) - start > CHUNK_CHARS:
        window = text[start : start + CHUNK_CHARS]
        cut = None
        for m in _BREAK.finditer(window):
            cut = m.end()
        end = start + (cut if cut and cut > CHUNK_CHARS // 4 else CHUNK_CHARS)
        out.append((start, end))
        start = end
    out.append((start, len(text)))
    return out
