"""Catalogue lines ("Kitchen: oak cabinets, steel fridge", "Floor - terrazzo"): a label and its items."""

from __future__ import annotations

import re
from collections.abc import Sequence

from ..inflection import singular
from .phrases import noun_phrases, prompt_of, split_prenominal
from .records import ObjectMention
from .roles import finish_clause, object_ok, object_then_material, read_mentions
from .vocabulary import CLAUSE_VERBS, COPULAS, DETERMINERS, IMPERATIVES, LINK_WORDS
from .words import Tok, is_colour, is_finish, is_known, is_noun, join_words, material_word, tokenize

#: Label words of a catalogue line that name no object ("Tractor notes:", "4x4 brief:", "Sedan, showroom spec:").
LABEL_TAGS = {
    "note", "notes", "brief", "spec", "specs", "showroom", "look", "looks", "lookdev", "material", "materials",
    "finish", "finishes", "shading", "palette", "sheet", "callout", "callouts", "breakdown",
}  # fmt: skip


LABEL = re.compile(r"^\s*(?P<label>[^:;.]{1,60}?)\s*(?::|\s[-\u2013\u2014]\s)\s*(?P<rest>\S.*)$", re.S)


_ITEM_SPLIT = re.compile(r",\s*(?:and\s+)?|\s+and\s+")


def catalogue_mentions(piece: str, offset: int, sent: int, piece_toks: list[Tok]) -> list[ObjectMention]:
    """Catalogue and note lines that have no verb: "Spout: brushed copper.", "Van: rims brushed aluminium, tires
    black rubber.", "Rims - polished chrome", "Van body in pearlescent white paint, back lights in red glass",
    "olive drab paint on the body". A label before ":" or a spaced dash names the object of an item that is only a
    material ("Sedan: candy apple red paint, smoked glass windows"); after the label, a clause with its own verb
    is read as a sentence. Each comma item is "X in Y", "Y on X", object then material, or material then object.
    ``piece_toks``: the piece's tokens, as the sentence reading tagged them."""
    m = LABEL.match(piece)
    label: list[Tok] = []
    rest, at = piece, 0
    said = tokenize(m.group("label"), offset + m.start("label")) if m else []
    verbs = said[1:] if said and said[0].low in LABEL_TAGS else said  # "Look dev note": a label word, not "look"
    if m and (verb_tagged(verbs) or any(t.tag == "MD" for t in verbs)):
        return []  # "The chairs are oak: the seats are velvet" is a sentence, not a label
    if m:
        label = [t for t in said if t.low[:1].isalnum()]
        label = [t for t in label if t.low not in LABEL_TAGS and t.low not in DETERMINERS]
        links = [i for i, t in enumerate(label) if t.low in LINK_WORDS]
        label = label[links[-1] + 1 :] if links else label  # "Look dev note for the sedan": the sedan
        rest, at = m.group("rest"), m.start("rest")
        toks = tokenize(rest, offset + at)
        if verb_tagged(toks):
            words = [t for t in toks if t.low[:1].isalnum()]
            owner = [t for t in label if is_noun(t)][-1:]
            if owner and len(words) > 1 and words[0].low in IMPERATIVES and words[1].low in ("it", "them"):
                # "Look dev note for the sedan: make it green" - the pronoun is the label's object
                i = toks.index(words[1])
                toks = [*toks[:i], Tok("the", "the", "DT", words[1].start, words[1].start), *owner, *toks[i + 1 :]]
            return [_owned(x, label) for x in read_mentions(toks, sent)[0]]
    elif verb_tagged(piece_toks):
        return []
    out: list[ObjectMention] = []
    pos = 0
    for sep in [*_ITEM_SPLIT.finditer(rest), None]:
        end = sep.start() if sep else len(rest)
        toks = [t for t in tokenize(rest[pos:end], offset + at + pos) if t.low[:1].isalnum() or t.low == "'s"]
        toks, finish = finish_clause([t for t in toks if t.low not in DETERMINERS])
        pos = sep.end() if sep else len(rest)
        got = _catalogue_item(toks, label)
        if got is not None:
            obj, mat = got
            mat = [*(Tok(w, w, "JJ", mat[0].start, mat[0].start) for w in finish), *mat]
            nouns = [w for w in obj if is_noun(w) and w.low != "'s"] or [obj[-1]]
            head = singular(nouns[-1].low)
            span = (obj[0].start, obj[-1].end)
            mention = ObjectMention(join_words(obj), head, prompt_of(mat), span, sent, head != nouns[-1].low)
            out.append(mention if obj is label else _owned(mention, label))
    return out


def _owned(m: ObjectMention, label: Sequence[Tok]) -> ObjectMention:
    """A mention under a catalogue label names the label's object as its owner: "Ambulance: the body is white"
    is the ambulance's body (the label's words are qualifiers the matcher looks for)."""
    words = [t.low for t in label if t.low[:1].isalnum()]
    if not words or all(w in m.object.split() for w in words):
        return m
    return ObjectMention(f"{' '.join(words)} {m.object}", m.head, m.prompt, m.span, m.sentence, m.plural)


def verb_tagged(toks: Sequence[Tok]) -> bool:
    """A clause verb the tagger reads as a verb ("paint" in "red paint" is a noun): a copula, an imperative that
    opens the clause, or a material verb after a subject ("Teapot handles: wrapped rattan" has none)."""
    words = [t for t in toks if t.low[:1].isalnum()]
    for i, t in enumerate(words):
        if t.low in COPULAS or (i == 0 and t.low in IMPERATIVES and t.tag == "VB"):
            return True
        if i > 0 and t.low in CLAUSE_VERBS and t.tag.startswith("VB"):  # after a subject: "chairs painted blue"
            return True
    return False


def only_look(toks: Sequence[Tok]) -> bool:
    """Adjectives, participles, colours and finishes before a known material, no other noun: "glowing orange
    molten glass", "thick wool", "satin black plastic" (not "tires black rubber", "smoked glass windows")."""
    if not toks or not is_known(toks[-1], strong_only=True):
        return False
    for t in toks[:-1]:
        adjective = t.tag.startswith("JJ") or t.tag in ("VBN", "VBG") or is_colour(t) or is_finish(t.low)
        if not adjective or (t.tag.startswith("NN") and not is_colour(t) and not is_finish(t.low)):
            return False
    return True


def _catalogue_item(toks: list[Tok], label: list[Tok]) -> tuple[list[Tok], list[Tok]] | None:
    if not toks:
        return None
    if label and only_look(toks) and object_ok(label, any_tag=True):
        return label, toks  # "Vase: glowing orange molten glass" - the adjectives describe the glass
    strong = [t for t in toks if is_known(t, strong_only=True)]
    for i, t in enumerate(toks):  # "back lights in red glass" / "olive drab matte paint on the body"
        if t.low in ("in", "on") and 0 < i < len(toks) - 1:
            left, right = toks[:i], toks[i + 1 :]
            obj, mat = (left, right) if t.low == "in" else (right, left)
            if is_noun(obj[-1]) and any(is_known(x, strong_only=True) for x in mat) and object_ok(obj, any_tag=True):
                return obj, mat
    split = object_then_material(toks)
    if split is not None and object_ok(split[0], any_tag=True):
        return split
    nps = noun_phrases(toks)
    if len(nps) == 1 and nps[0].start == 0 and nps[0].end == len(toks):
        pre = split_prenominal(nps[0])
        if pre is not None and object_ok(pre[0]):
            return pre
    if strong and label and all(material_word(t) or is_noun(t) for t in toks) and object_ok(label, any_tag=True):
        return label, toks  # an item that is only a look: the label's object takes it
    return None
