"""The chunker: noun phrases of a tagged sentence, and the prompt a run of words makes."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

from ..inflection import singular
from .vocabulary import ADVERBS, COPULAS, DETERMINERS, IMPERATIVES, LINK_WORDS, MATERIAL_ADJ, TONE_WORDS
from .words import Tok, is_known, is_noun, join_words, material_noun, verb_form


@dataclass
class NP:
    toks: list[Tok]
    start: int  # token index range in the sentence
    end: int
    det: bool = False  # began with a determiner or possessive pronoun
    words: list[Tok] = field(default_factory=list)  # tokens without leading determiners

    @property
    def text(self) -> str:
        return join_words(self.words)


def _np_word(t: Tok, nxt: Tok | None) -> bool:
    """Whether ``t`` can be a word of a noun phrase (before its end)."""
    if not t.low[:1].isalnum() or t.low in COPULAS or t.low in LINK_WORDS or t.low in {"and", "or", "but"}:
        return False
    if t.tag.startswith(("NN", "JJ", "CD")) or t.merged or is_known(t):
        return True
    if t.tag in ("VBN", "VBG", "VBD") and nxt is not None and (is_noun(nxt) or nxt.tag.startswith("JJ")):
        return True  # "reclaimed pine", "hand-thrown stoneware"
    return t.tag == "RB" and nxt is not None and nxt.tag.startswith(("JJ", "NN", "VBN")) and t.low not in ADVERBS


def imperative_start(toks: Sequence[Tok]) -> bool:
    """The clause opens with an imperative: tagged a verb, or followed by a determiner ("... and paint the door
    red": a lowercase "paint" opening a clause is often tagged a noun)."""
    first = toks[0]
    if first.low not in IMPERATIVES:
        return False
    return first.tag.startswith("VB") or (len(toks) > 1 and toks[1].low in DETERMINERS)


def noun_phrases(toks: list[Tok]) -> list[NP]:
    nps: list[NP] = []
    i = 1 if toks and imperative_start(toks) else 0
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
            if k > j and is_noun(toks[k - 1]) and toks[k - 1].tag == "NNS" and not material_noun(toks[k - 1].low):
                break  # plurals end a compound: "cabinets line the wall"
            if (
                k > j
                and t.tag in ("NN", "NNS")
                and t.low.endswith("s")
                and nxt is not None
                and nxt.tag in ("IN", "DT", "RB", "RP", "TO", "PRP$")
            ):
                if toks[k - 1].tag == "NN" and verb_form(t.low):
                    break  # a 3rd-person verb mis-tagged as a plural: "a sink sits under ..."
            k += 1
        words = toks[j:k]
        while words and not (is_noun(words[-1]) or is_known(words[-1]) or words[-1].tag.startswith("JJ")):
            words.pop()  # a phrase ends in a noun or adjective
            k -= 1
        if words:
            nps.append(NP(toks[i:k], i, k, det, words))
            i = k
        else:
            i = max(i + 1, j)
    return nps


def words_between(toks: list[Tok], a: NP, b: NP) -> list[str]:
    return [t.low for t in toks[a.end : b.start]]


def split_prenominal(np: NP) -> tuple[list[Tok], list[Tok]] | None:
    """(object words, material words) of "a worn oak table", or None when no known material precedes a noun."""
    words = np.words
    last_pos = max((i for i, t in enumerate(words) if t.low == "'s"), default=-1)
    head_i = len(words) - 1
    if head_i <= last_pos + 1 or not is_noun(words[head_i]):
        return None
    # the object's nouns: the trailing run of nouns that are not known materials ("tea kettle")
    k = head_i
    while k - 1 > last_pos and is_noun(words[k - 1]) and not is_known(words[k - 1], strong_only=True):
        k -= 1
    head = words[head_i]
    if is_known(head, strong_only=True) and not (head.tag == "NNS" and singular(head.low) != head.low):
        return None  # the phrase ends in a material word: no object of its own
    mat_end = k
    mat_start = mat_end
    while mat_start - 1 > last_pos and is_known(words[mat_start - 1]):
        mat_start -= 1
    material = words[mat_start:mat_end]
    if not material or not any(is_known(t, strong_only=True) for t in material):
        return None
    return words[:mat_start] + words[mat_end:], material


def prompt_of(words: Sequence[Tok], verb: str = "") -> str:
    out = [MATERIAL_ADJ.get(t.low, t.low) for t in words if t.low not in DETERMINERS]
    return " ".join(([verb] if verb else []) + out)


def count_plural(np: NP) -> bool:
    """A bare plural count noun ("covered in posters") - unless a colour or finish word describes it as a
    material ("dark roasted seeds", "golden toasted grains")."""
    head = np.words[-1]
    if any(is_known(w, strong_only=True) or w.low in TONE_WORDS for w in np.words[:-1]):
        return False
    return head.tag == "NNS" and not is_known(head) and head.low != singular(head.low)
