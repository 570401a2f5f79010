"""Tokens of a sentence, tagged, with multi-word material and colour names merged, and what each token is
(a material noun, a colour, a finish, a concrete word)."""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cache

from ...materials.finishes import finish_for
from ..inflection import singular
from ..tagger import tagger
from .vocabulary import (
    COLOUR_WORDS,
    COPULAS,
    FINISH_NOUNS,
    IMPERATIVES,
    LINK_WORDS,
    MATERIAL_ADJ,
    MIN_VISUAL,
    PLACE_WORDS,
    WEAK_FINISHES,
    visual_norms,
    vocab,
)


@dataclass
class Tok:
    text: str
    low: str
    tag: str
    start: int
    end: int
    merged: bool = False  # a multi-word material or colour name ("stainless steel", "pale blue")


_WORD_RE = re.compile(r"[A-Za-z0-9]+(?:[-'][A-Za-z0-9]+)*|[^\sA-Za-z0-9]")


def join_words(toks: Sequence[Tok]) -> str:
    out = ""
    for t in toks:
        out += t.low if t.low == "'s" or not out else " " + t.low
    return out


def material_noun(low: str) -> bool:
    nouns, _, _ = vocab()
    return low in nouns or singular(low) in nouns or low in MATERIAL_ADJ


def is_colour(t: Tok) -> bool:
    _, colours, _ = vocab()
    if t.low in COLOUR_WORDS or (t.merged and t.low in colours):
        return True
    return t.low in colours and unseen(t.low)  # a rare colour name: "cerise", "celadon"


def is_finish(low: str) -> bool:
    return finish_for(low) is not None or (low.endswith("ed") and finish_for(low[:-1]) is not None)


def is_known(t: Tok, strong_only: bool = False) -> bool:
    """Whether ``t`` is known to describe a material: a material noun, colour or finish."""
    if material_noun(t.low) or is_colour(t):
        return True
    if is_finish(t.low) or "-" in t.low and any(is_finish(p) or material_noun(p) for p in t.low.split("-")):
        return not (strong_only and t.low in WEAK_FINISHES)
    return False


def unseen(low: str) -> bool:
    """Whether the tagger never saw ``low`` in training: a rare word, likely a noun (a trade or wood name)."""
    return not tagger().knows(low)


@cache
def verb_form(low: str) -> bool:
    """Whether the tagger reads ``low`` as a verb after a pronoun ("it hangs"): "sits", not "countertops"."""
    return tagger().tag(["it", low])[1][1] == "VBZ"


def is_concrete(word: str) -> bool:
    vis = visual_norms()
    v = vis.get(word, vis.get(singular(word)))
    return v is None or v >= MIN_VISUAL


def tokenize(sentence: str, offset: int) -> list[Tok]:
    raw: list[Tok] = []
    for m in _WORD_RE.finditer(sentence.replace("\u2019", "'")):
        s, e, text = m.start() + offset, m.end() + offset, m.group()
        if text.lower().endswith("'s") and len(text) > 2:  # the possessive is a token of its own
            raw.append(Tok(text[:-2], text[:-2].lower(), "", s, e - 2))
            raw.append(Tok("'s", "'s", "", e - 2, e))
        else:
            raw.append(Tok(text, text.lower(), "", s, e))
    # Merge multi-word material and colour names ("stainless steel", "pale blue", "cast iron") before tagging,
    # and show the tagger their last word so the words around them are tagged in a natural context.
    nouns, colours, longest = vocab()
    out: list[Tok] = []
    i = 0
    while i < len(raw):
        for n in range(longest, 1, -1):
            if i + n <= len(raw):
                phrase = " ".join(t.low for t in raw[i : i + n])
                last = raw[i + n - 1].low
                known_last = last in nouns or singular(last) in nouns or last in COLOUR_WORDS or last in colours
                if (phrase in nouns or phrase in colours) and known_last:
                    out.append(Tok(raw[i + n - 1].text, phrase, "", raw[i].start, raw[i + n - 1].end, True))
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
        elif t.low in COPULAS or t.low in LINK_WORDS and tag.startswith("NN"):
            t.tag = "VBZ" if t.low in COPULAS else "IN"
        elif t.low.isalpha() and not tag.startswith(("NN", "JJ")) and unseen(t.low):
            t.tag = "NN"  # a word the tagger never saw is most likely a noun: "the bench is purpleheart"
    for a, b in zip(out, out[1:], strict=False):
        if "-" in a.low and not a.merged and a.tag.startswith(("VB", "NN")) and b.tag.startswith(("JJ", "NN")):
            if not material_noun(a.low):
                a.tag = "JJ"  # "see-through light blue glass", "bone-white colour": a compound adjective
    for a, b in zip(out, out[1:], strict=False):
        if b.low in ("one", "ones") and (a.tag.startswith("JJ") or a.low in PLACE_WORDS):
            b.tag = "NN" if b.low == "one" else "NNS"  # "the upper left one": a pro-form that heads the phrase
    if out and out[0].low in IMPERATIVES:  # "paint the box walls off-white": "walls" is no verb there
        for a, b, c in zip(out, out[1:], out[2:], strict=False):
            if a.tag == "DT" and b.tag.startswith("NN") and c.tag == "VBZ" and c.low.endswith("s"):
                c.tag = "NNS"
    for i, (a, b, c) in enumerate(zip(out, out[1:], out[2:], strict=False)):
        ends = c.low in COPULAS or c.tag == "MD" or c.low in {"and", "or", ","}
        if a.tag in ("DT", "PRP$") and b.tag.startswith("JJ") and ends and not is_known(b):
            b.tag = "NN"  # "the tabletop is ...", "its lid and ...": a subject's last word is a noun
        elif a.low in {"and", "or", ","} and b.tag.startswith("JJ") and (c.low in COPULAS or c.tag == "MD"):
            if i > 0 and out[i - 1].tag.startswith("NN") and not is_known(b):
                b.tag = "NN"  # "... lid and handle are ...": the coordinated subject's second noun
    return out


#: Model codes that name an object ("4wd", "4x4", "f1"): nouns, though tagged as numbers.
_CODE = re.compile(r"\d+[a-z]+\d*|[a-z]+\d+|\d+x\d+")


def is_noun(t: Tok) -> bool:
    return t.tag.startswith("NN") or t.merged or material_noun(t.low) or bool(_CODE.fullmatch(t.low))


def material_word(t: Tok) -> bool:
    """A word that can only describe the look here: a material, colour or finish, or an adjective or participle."""
    participle = t.tag == "VBD" and t.low.endswith("ed")  # "honed" after a noun is tagged a past tense
    return is_known(t) or t.tag.startswith("JJ") or t.tag in ("VBN", "VBG") or participle or t.low in FINISH_NOUNS


def head_before_link(words: Sequence[Tok]) -> Tok:
    """The head of "lamp on the desk": the last noun before the first linking preposition."""
    i = next(i for i, w in enumerate(words) if w.low in LINK_WORDS)
    nouns = [w for w in words[:i] if is_noun(w)]
    return nouns[-1] if nouns else words[0]
