"""Scene paragraph -> ``list[ObjectMention]``: which objects are described with which material.

NLTK does sentence splitting (Punkt) and part-of-speech tagging (averaged perceptron), both vendored under
``knowledge/data/nltk_data`` (``nltk.download`` is never called). On the tagged tokens a small grammar
finds noun groups and the relations that tie a material phrase to an object:

* modifier:     "a worn oak table", "copper pots and pans" (bare coordinated nouns share the modifier)
* made of / in: "a table made of oak", "chairs in red velvet"
* copula:       "the fridge is brushed steel", "the cups and plates are glossy white porcelain"
* painted:      "chairs painted pale blue"
* finish:       "marble countertops with a polished finish" (adds "polished")

A word is material-like when it is a knowledge-base material noun, a material adjective ("wooden"), a
colour name or a finish adjective. Object nouns are screened for concreteness with the Lancaster
perceptual norms (visual strength >= ``MIN_VISUAL`` = 2.5 of 5), as the paper screens prompts, so "a sense of
warmth" yields nothing.
"""

from __future__ import annotations

import csv
import re
from dataclasses import dataclass
from functools import cache

from . import knowledge
from .finishes import finish_for

__all__ = ["MIN_VISUAL", "ObjectMention", "parse", "singular"]

MIN_VISUAL = 2.5
MAX_CHARS = 2 * 1024 * 1024  # the same 2 MiB the CLI accepts for --text-file
COPULAS = {"is", "are", "was", "were", "looks", "look", "seems", "seem", "appears", "appear", "'s", "be", "being"}
PREPS_MATERIAL = {"of", "in", "from"}
FINISH_NOUNS = {"finish", "coat", "coating", "sheen", "look", "surface", "texture", "glaze", "patina"}
MATERIAL_ADJ = {
    "wooden": "wood",
    "woolen": "wool",
    "woollen": "wool",
    "golden": "gold",
    "silken": "silk",
    "leathern": "leather",
    "earthen": "earthenware",
    "stony": "stone",
    "brazen": "brass",
    "glassy": "glass",
    "metal": "metal",
    "plastic": "plastic",
    "ceramic": "ceramic",
    "marble": "marble",
    "marbled": "marble",
    "copper": "copper",
    "iron": "iron",
    "steel": "steel",
    "velvet": "velvet",
    "tin": "tin",
    "rubber": "rubber",
    "paper": "paper",
    "oaken": "oak",
    "wicker": "wicker",
    "porcelain": "porcelain",
    "crystal": "crystal",
    "concrete": "concrete",
}
STOP_OBJECTS = {
    "thing",
    "things",
    "one",
    "ones",
    "kind",
    "sort",
    "lot",
    "piece",
    "pieces",
    "set",
    "color",
    "colour",
    "shade",
    "tone",
    "style",
    "way",
    "part",
    "side",
    "top",
}
_IRREGULAR = {
    "knives": "knife",
    "shelves": "shelf",
    "leaves": "leaf",
    "loaves": "loaf",
    "glasses": "glass",
    "dishes": "dish",
    "benches": "bench",
    "boxes": "box",
    "brushes": "brush",
    "matches": "match",
    "women": "woman",
    "men": "man",
    "feet": "foot",
    "teeth": "tooth",
    "mice": "mouse",
    "geese": "goose",
    "potatoes": "potato",
    "tomatoes": "tomato",
    "series": "series",
    "species": "species",
}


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
    """An object described with a material. ``span`` is (start, end) character offsets into the text."""

    object: str  # object phrase as written, e.g. "pots"
    head: str  # singular head noun, e.g. "pot"
    prompt: str  # material prompt, e.g. "copper"
    span: tuple[int, int]
    sentence: int
    plural: bool


@dataclass
class _Tok:
    text: str
    low: str
    tag: str
    start: int
    end: int
    kind: str = ""  # "M" material-like, "N" object noun, "" other


@cache
def _nltk() -> tuple[object, object]:
    import sys

    # nltk's package init imports scipy when present (for collocation statistics we do not use): about 2 s.
    block = "scipy" not in sys.modules
    if block:
        sys.modules["scipy"] = None  # type: ignore[assignment]
    try:
        import nltk
    finally:
        if block and sys.modules.get("scipy", 0) is None:
            del sys.modules["scipy"]

    root = str(knowledge.data_path("nltk_data"))
    if root not in nltk.data.path:
        nltk.data.path.insert(0, root)
    import json
    import zipfile

    from nltk.tag.perceptron import PerceptronTagger
    from nltk.tokenize import PunktTokenizer

    # Our own packaged tagger: read its three JSON files directly (nltk's guarded loader walks every value
    # of the 5.7 MB weights file for non-finite numbers, about half a second we need not spend).
    tagger = PerceptronTagger(load=False)
    name = "averaged_perceptron_tagger_eng"
    with zipfile.ZipFile(knowledge.data_path(f"nltk_data/taggers/{name}.zip").open("rb")) as z:
        tagger.decode_json_params(
            json.loads(z.read(f"{name}/{name}.{part}.json")) for part in ("weights", "tagdict", "classes")
        )
    return PunktTokenizer("english"), tagger


@cache
def _visual() -> dict[str, float]:
    with knowledge.data_path("perceptual_norms.tsv").open(encoding="utf-8", newline="") as fh:
        return {r["word"]: float(r["visual"]) for r in csv.DictReader(fh, delimiter="\t")}


@cache
def _material_vocab() -> tuple[frozenset[str], int]:
    words = set(knowledge.material_nouns()) | set(knowledge.colors())
    longest = max(len(w.split()) for w in words)
    return frozenset(words), min(longest, 3)


_WORD_RE = re.compile(r"[A-Za-z0-9]+(?:[-'][A-Za-z0-9]+)*|[^\sA-Za-z0-9]")


def _is_material_word(low: str) -> bool:
    vocab, _ = _material_vocab()
    return low in vocab or low in MATERIAL_ADJ or finish_for(low) is not None or singular(low) in vocab


def _colour_only(low: str) -> bool:
    vocab = knowledge.material_nouns()
    return low in knowledge.colors() and low not in vocab and low not in MATERIAL_ADJ and finish_for(low) is None


def _concrete(word: str) -> bool:
    v = _visual().get(word) if word in _visual() else _visual().get(singular(word))
    return v is None or v >= MIN_VISUAL


def _tokens(sentence: str, offset: int) -> list[_Tok]:
    _, tagger = _nltk()
    raw = [
        _Tok(m.group(), m.group().lower(), "", m.start() + offset, m.end() + offset)
        for m in _WORD_RE.finditer(sentence)
    ]
    # merge multi-word material names ("stainless steel", "pale blue", "cast iron") before tagging, and
    # show the tagger their last word so the words around them are tagged in a natural context
    vocab, longest = _material_vocab()
    out: list[_Tok] = []
    i = 0
    while i < len(raw):
        for n in range(longest, 1, -1):
            if i + n <= len(raw):
                phrase = " ".join(t.low for t in raw[i : i + n])
                if phrase in vocab:
                    out.append(_Tok(raw[i + n - 1].text, phrase, "", raw[i].start, raw[i + n - 1].end, "M"))
                    i += n
                    break
        else:
            out.append(raw[i])
            i += 1
    tags = tagger.tag([t.text for t in out]) if out else []  # type: ignore[attr-defined]
    for t, (_, tag) in zip(out, tags, strict=True):
        t.tag = tag
        if t.kind == "M":
            t.text = t.low
    for t in out:
        if t.kind:
            continue
        if not t.low[:1].isalnum():
            continue
        if _is_material_word(t.low) and t.low not in COPULAS:
            t.kind = "M"
        elif t.tag.startswith("NN") and t.low not in STOP_OBJECTS and t.low not in FINISH_NOUNS and _concrete(t.low):
            t.kind = "N"
    # A material-like noun directly before a copula or at a group end with no object noun after it is still
    # the object when it is the subject ("the glass is frosted"): handled in _mentions via groups.
    return out


@dataclass
class _Group:
    mods: list[_Tok]  # material-like words and other adjectives before the object
    objs: list[_Tok]  # object noun run (compound nouns: "tea kettle")
    start: int  # token index range in the sentence
    end: int
    has_det: bool


def _groups(toks: list[_Tok]) -> list[_Group]:
    groups: list[_Group] = []
    i = 0
    while i < len(toks):
        t = toks[i]
        if t.kind or t.tag in ("DT", "PRP$", "CD") or t.tag.startswith("JJ"):
            j = i
            mods: list[_Tok] = []
            objs: list[_Tok] = []
            has_det = False
            while j < len(toks):
                u = toks[j]
                if u.tag in ("DT", "PRP$", "CD") and not mods and not objs:
                    has_det = True
                elif u.kind == "M" and not objs:
                    mods.append(u)
                elif u.kind == "N":
                    if objs and objs[-1].tag == "NNS":
                        break  # plurals end a compound: "cabinets line the wall"
                    nxt_tag = toks[j + 1].tag if j + 1 < len(toks) else "."
                    if objs and u.tag == "NNS" and nxt_tag in ("IN", "DT", "RB", "RP", "TO"):
                        break  # a 3rd-person verb mis-tagged as a plural: "a sink sits under ..."
                    objs.append(u)
                elif u.tag.startswith("JJ") and not objs and u.low not in COPULAS:
                    mods.append(u)
                else:
                    break
                j += 1
            # A noun that is only a colour name right before the object is part of a compound ("tea kettle").
            while mods and objs and mods[-1].tag.startswith("NN") and _colour_only(mods[-1].low):
                objs.insert(0, mods.pop())
                objs[0].kind = "N"
            # A material noun that is the subject of a copula is the object: "the rug is red wool".
            if (
                mods
                and not objs
                and len(mods) > 0
                and mods[-1].tag.startswith("NN")
                and j < len(toks)
                and (toks[j].low in COPULAS or (toks[j].tag.startswith("VB") and len(mods) > 1))
            ):
                objs.append(mods.pop())
                objs[0].kind = "N"
            if mods or objs:
                groups.append(_Group(mods, objs, i, j, has_det))
                i = j
                continue
        i += 1
    return groups


def _prompt(mods: list[_Tok]) -> str:
    words = [MATERIAL_ADJ.get(m.low, m.low) for m in mods]
    return " ".join(words)


def _has_material(mods: list[_Tok]) -> bool:
    return any(m.kind == "M" for m in mods)


def _mentions(toks: list[_Tok], sent_idx: int) -> list[ObjectMention]:
    groups = _groups(toks)
    found: dict[int, tuple[_Group, str]] = {}  # group index -> (group, prompt)
    for gi, g in enumerate(groups):
        if g.objs and _has_material(g.mods):
            found[gi] = (g, _prompt(g.mods))
    for gi, g in enumerate(groups):
        nxt = groups[gi + 1] if gi + 1 < len(groups) else None
        between = [t.low for t in toks[g.end : nxt.start]] if nxt else []
        # coordination: "copper pots and pans", "oak tables, chairs and benches"
        if (
            gi in found
            and nxt
            and nxt.objs
            and not nxt.mods
            and not nxt.has_det
            and between in (["and"], [","], ["or"])
        ):
            found[gi + 1] = (nxt, found[gi][1])
        if not g.objs or nxt is None or not _has_material(nxt.mods + nxt.objs):
            continue
        material = nxt.mods + [o for o in nxt.objs if o.kind == "M"]
        if nxt.objs and any(o.kind == "N" for o in nxt.objs) and not _has_material(nxt.mods):
            continue
        # "made of oak", "in red velvet", "painted pale blue", copula "is brushed steel"
        if not between and not nxt.objs:  # post-modifier: "chairs painted pale blue"
            found.setdefault(gi, (g, _prompt(material)))
            continue
        rel = between[-2:] if between else []
        subjects = [gi]
        if between and between[0] in COPULAS | {
            "painted",
            "made",
            "in",
            "of",
            "from",
            "finished",
            "covered",
            "upholstered",
            "clad",
            "coated",
            "lacquered",
            "varnished",
        }:
            # collect coordinated subjects before the copula: "the cups and plates are ..."
            k = gi
            while k > 0:
                prev = groups[k - 1]
                glue = [t.low for t in toks[prev.end : groups[k].start]]
                if prev.objs and glue in (["and"], [","], ["or"]) and prev.start >= 0:
                    subjects.insert(0, k - 1)
                    k -= 1
                else:
                    break
            extra = [w for w in between if w in {"painted", "lacquered", "varnished", "coated"}]
            prompt = " ".join(extra + [_prompt(material)])
            for s in subjects:
                if s not in found:
                    found[s] = (groups[s], prompt)
        elif rel == ["made", "of"] or rel == ["made", "from"]:
            found.setdefault(gi, (g, _prompt(material)))
    # "with a polished finish": finish words after "with" join the preceding mention's prompt
    for gi, (g, prompt) in list(found.items()):
        j = g.end
        if j < len(toks) and toks[j].low == "with":
            k = j + 1
            words = []
            while k < len(toks) and (toks[k].tag in ("DT",) or finish_for(toks[k].low) or toks[k].low in FINISH_NOUNS):
                if finish_for(toks[k].low):
                    words.append(toks[k].low)
                if toks[k].low in FINISH_NOUNS:
                    break
                k += 1
            if words and k < len(toks) and toks[k].low in FINISH_NOUNS:
                found[gi] = (g, " ".join(words + [prompt]))
    out = []
    for _, (g, prompt) in sorted(found.items()):
        objs = [o for o in g.objs if o.kind == "N"]
        if not objs or not prompt.strip():
            continue
        head = objs[-1]
        obj_text = " ".join(o.text for o in objs)
        start = min([m.start for m in g.mods] + [objs[0].start])
        out.append(
            ObjectMention(
                obj_text.lower(),
                singular(head.low),
                " ".join(prompt.split()),
                (start, head.end),
                sent_idx,
                singular(head.low) != head.low,
            )
        )
    return out


def parse(text: str) -> list[ObjectMention]:
    """Object/material mentions in ``text``, in reading order.

    >>> [(m.object, m.prompt) for m in parse("A worn oak table and copper pots and pans.")]
    [('table', 'worn oak'), ('pots', 'copper'), ('pans', 'copper')]
    """
    if len(text) > MAX_CHARS:
        from .errors import InputError

        raise InputError(f"text is {len(text):,} characters; expected at most {MAX_CHARS:,}")
    splitter, _ = _nltk()
    mentions: list[ObjectMention] = []
    si = 0
    for c0, c1 in _chunks(text):
        for s, e in splitter.span_tokenize(text[c0:c1]):  # type: ignore[attr-defined]
            mentions.extend(_mentions(_tokens(text[c0 + s : c0 + e], c0 + s), si))
            si += 1
    return mentions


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
