"""The role grammar: which noun phrase is the object and which words its material (copula, made of,
participles, imperatives, prenominal, finish clauses)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

from ...materials.lexicon import FORMS
from ..inflection import singular
from .phrases import NP, count_plural, imperative_start, noun_phrases, prompt_of, split_prenominal, words_between
from .records import ObjectMention
from .vocabulary import (
    ADVERBS,
    COPULAS,
    DETERMINERS,
    EVERY,
    FINISH_NOUNS,
    JOINED,
    KEEP_VERBS,
    LINK_WORDS,
    LOOK_NOUNS,
    LOOK_VERBS,
    MATERIAL_PREPS,
    MATERIAL_VERBS,
    STOP_OBJECTS,
)
from .words import (
    Tok,
    head_before_link,
    is_colour,
    is_concrete,
    is_finish,
    is_known,
    is_noun,
    join_words,
    material_noun,
    material_word,
    unseen,
)


def _predicate(toks: list[Tok], i: int, nps_at: dict[int, NP]) -> tuple[str, int] | None:
    """The material prompt starting at token ``i`` (after a copula or a subject), and the token index after it."""
    n = len(toks)
    while i < n and (toks[i].low in ADVERBS or toks[i].tag == "RB" and toks[i].low in {"all", "both", "mostly"}):
        i += 1
    if i >= n:
        return None
    t = toks[i]
    verb = ""
    nxt_low = toks[i + 1].low if i + 1 < n else ""
    if t.low in MATERIAL_VERBS and (nxt_low in MATERIAL_PREPS or t.low in KEEP_VERBS or t.low == "made"):
        verb = t.low if t.low in KEEP_VERBS else ""
        i += 1
        while i < n and toks[i].low in ADVERBS | {"entirely", "wholly", "mainly", "mostly"}:
            i += 1
        if i < n and toks[i].low == "out" and i + 1 < n and toks[i + 1].low == "of":
            i += 2
        elif i < n and toks[i].low in MATERIAL_PREPS:
            i += 1
        np = nps_at.get(i)
        if np is None:
            adj = _adjectives(toks, i)
            if adj and verb:
                return prompt_of(adj[0], verb), adj[1]
            return None
        if np.det and not any(is_known(w) for w in np.words):
            return None
        if not verb and count_plural(np):
            return None  # "covered in posters"
        return prompt_of(np.words, verb), np.end
    if t.low == "in" and i + 1 < n:
        np = nps_at.get(i + 1)  # "the sofa is in green velvet" (not "in the corner")
        if np is not None and not np.det and not count_plural(np):
            return prompt_of(np.words), np.end
        return None
    np = nps_at.get(i)
    if np is not None:
        if np.det:
            known = [w for w in np.words if is_known(w, strong_only=True)]
            split = split_prenominal(np)
            if split is not None and split[0] and split[0][-1].low in FORMS:
                return prompt_of(np.words[:-1]), np.end  # "an oily concrete slab": a form of the material
            if not known or split is not None:
                return None  # "a gift from my aunt", "a brass lamp" (an object, not a material)
            return prompt_of(np.words), np.end
        if not any(is_noun(w) for w in np.words):
            if not any(is_known(w, strong_only=True) or unseen(w.low) for w in np.words):
                return None  # "the room is quiet" (but "the wall is tadelakt": a word the tagger never saw)
        elif count_plural(np):
            return None
        first = np.words[0]
        if first.tag.startswith("VB") and first.low not in MATERIAL_VERBS and not is_known(first):
            # "is sleeping", "is standing" - but a participle before a material describes it: "honed marble"
            if not (first.tag == "VBN" and any(is_known(w, strong_only=True) for w in np.words[1:])):
                return None
        return prompt_of(np.words), np.end
    adj = _adjectives(toks, i)
    if adj and any(is_known(w, strong_only=True) or unseen(w.low) for w in adj[0]):
        return prompt_of(adj[0]), adj[1]
    return None


def _adjectives(toks: list[Tok], i: int) -> tuple[list[Tok], int] | None:
    j = i
    while j < len(toks) and (toks[j].tag.startswith("JJ") or toks[j].tag == "VBN" or is_known(toks[j])):
        j += 1
    return (toks[i:j], j) if j > i else None


def _with_finish(toks: list[Tok], j: int) -> list[str]:
    """The words of a following "with a polished finish", "with a matte lacquer coat", "with a satin sheen": every
    word before the finish noun is kept (the predictor reads the ones the finish table does not know), at most
    four."""
    if j >= len(toks) or toks[j].low != "with":
        return []
    k, words = j + 1, list[str]()
    while k < len(toks) and toks[k].low not in FINISH_NOUNS and len(words) < 4:
        t = toks[k]
        if not t.low[:1].isalnum() or t.low in LINK_WORDS or t.low in COPULAS:
            return []
        if t.tag != "DT" and t.low not in DETERMINERS:
            words.append(t.low)
        k += 1
    return words if words and k < len(toks) and toks[k].low in FINISH_NOUNS else []


def finish_clause(toks: list[Tok]) -> tuple[list[Tok], list[str]]:
    """A catalogue item without its "with a satin sheen" (and those words): "polished steel with a satin sheen"
    -> (polished steel, [satin])."""
    for i, t in enumerate(toks):
        if t.low == "with" and i > 0:
            words = _with_finish(toks, i)
            if words:
                return toks[:i], words
    return toks, []


def _owner(words: list[Tok]) -> list[Tok]:
    """ "the lamp's surface", "the table's finish": the object is the owner, the finish noun says nothing more."""
    if len(words) >= 3 and words[-1].low in FINISH_NOUNS and words[-2].low == "'s":
        return words[:-2]
    return words


def object_ok(words: Sequence[Tok], any_tag: bool = False) -> bool:
    nouns = [w for w in words if (is_noun(w) or any_tag) and w.low != "'s"]
    if not nouns:
        return False
    head = nouns[-1].low
    return head not in STOP_OBJECTS and head not in FINISH_NOUNS and is_concrete(head)


@dataclass
class _Scan:
    """One sentence's noun phrases and what the rules have decided about them so far."""

    toks: list[Tok]
    nps: list[NP]
    found: dict[int, tuple[list[Tok], str]] = field(default_factory=dict)  # np index -> (object words, prompt)
    spans: dict[int, tuple[int, int]] = field(default_factory=dict)  # np index -> characters, when wider than it
    used: set[int] = field(default_factory=set)  # noun phrases that are a predicate (their words are the material)

    def __post_init__(self) -> None:
        self.nps_at = {np.start: np for np in self.nps}
        self.imperative = bool(self.toks) and imperative_start(self.toks)

    def joined(self, a: int, b: int) -> list[str]:
        return words_between(self.toks, self.nps[a], self.nps[b])


def _subject_group(s: _Scan, gi: int) -> list[int]:
    """A coordination of subjects: "the cups and plates", "the walls and the ceiling"."""
    group = [gi]
    while group[-1] + 1 < len(s.nps) and s.joined(group[-1], group[-1] + 1) in JOINED:
        group.append(group[-1] + 1)
    return group


def _qualified_subject(s: _Scan, group: list[int]) -> tuple[dict[int, list[Tok]], int]:
    """The subject words of each phrase of ``group`` and where its predicate may start. "the lamp on the desk is
    brass": a prepositional phrase qualifies the subject ("the pyramid without creases is marble": with /
    without too, when a copula follows the phrase)."""
    toks, nps, gi = s.toks, s.nps, group[0]
    subject_of = {g: _owner(nps[g].words) for g in group}
    j = nps[group[-1]].end
    if len(group) == 1 and j < len(toks) and toks[j].low in LINK_WORDS - {"and"}:
        nxt = s.nps_at.get(j + 1)
        after = toks[nxt.end] if nxt is not None and nxt.end < len(toks) else None
        if nxt is not None and after is not None and (after.low in COPULAS or after.tag == "MD"):
            subject_of = {gi: nps[gi].words + toks[j : nxt.end]}
            s.used.add(nps.index(nxt))
            j = nxt.end
    return subject_of, j


def _verb_predicate(s: _Scan, j: int) -> tuple[str, int] | None:
    """The material a verb at ``j`` gives its subject: "is brass", "will be oak", "looks like marble", "made of
    oak", "chairs in red velvet"."""
    toks, nps_at = s.toks, s.nps_at
    if j >= len(toks):
        return None
    t = toks[j]
    if t.tag == "MD" or t.low in {"has", "have", "had", "to"}:
        k = j + 1
        while k < len(toks) and toks[k].low in {"be", "been", "not"} | ADVERBS:
            k += 1
        if k > j + 1 and toks[k - 1].low in {"be", "been"}:
            return _predicate(toks, k, nps_at)
        if k + 1 < len(toks) and toks[k].low in LOOK_VERBS and toks[k + 1].low == "like":
            return _predicate(toks, k + 2, nps_at)  # "the vase should look like clear faceted crystal"
        return None
    if t.low in COPULAS or t.low == "'s" and t.tag == "VBZ":
        like = j + 1 < len(toks) and toks[j + 1].low == "like" and t.low in LOOK_VERBS
        return _predicate(toks, j + 2 if like else j + 1, nps_at)
    if t.low in MATERIAL_VERBS and t.tag in ("VBN", "VBD", "JJ"):
        return _predicate(toks, j, nps_at)  # "a table made of oak", "chairs painted pale blue"
    if t.low == "in" or t.low == "of" and j + 1 < len(toks):
        np = nps_at.get(j + 1)
        if np is not None and not np.det and is_known(np.words[-1], strong_only=True):
            return (prompt_of(np.words), np.end)  # "chairs in red velvet", "a bench of solid oak"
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
                return (prompt_of(nxt.words[:-1]), nxt.end)
            if nxt.end < len(toks) and toks[nxt.end].low in LOOK_NOUNS:  # "look" tagged a verb
                return (prompt_of(nxt.words), nxt.end + 1)
    if toks[0].low == "give":
        return None  # "give the van black rubber tyres": the tyres' look, read as prenominal
    if group[-1] + 1 < len(nps):
        nxt = nps[group[-1] + 1]
        if nxt.start == last.end or words_between(toks, last, nxt) in (["out", "of"], ["in"], ["into"]):
            if not (nxt.det and split_prenominal(nxt) is not None):
                return (prompt_of(nxt.words, verb), nxt.end)
    for g in group:
        split = object_then_material(nps[g].words, object_first=True)
        if split is not None and object_ok(split[0], any_tag=True):
            s.found[g] = (split[0], prompt_of(split[1], verb))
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
            if object_ok(words):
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
        split = object_then_material(np.words, object_first=True)
        nxt = s.nps[k + 1] if k + 1 < len(s.nps) else None
        if split is None and nxt is not None and nxt.start == np.end and not nxt.det:
            if all(material_word(t) for t in nxt.words) and any(is_known(t, strong_only=True) for t in nxt.words):
                split = (np.words, nxt.words)  # "... and the chairs pine": a plural ends its own phrase
                s.used.add(k + 1)
        if split is not None and object_ok(split[0]):
            s.found[k] = (split[0], prompt_of(split[1]))


def _prenominal(s: _Scan) -> None:
    """Prenominal materials: "a worn oak table", and the bare nouns coordinated with it: "copper pots and pans"."""
    nps = s.nps
    for k, np in enumerate(nps):
        if k in s.found or k in s.used:
            continue
        split = split_prenominal(np)
        if split is None:
            continue
        obj, material = split
        if not object_ok(obj):
            continue
        prompt = " ".join(_with_finish(s.toks, np.end) + [prompt_of(material)])
        s.found[k] = (obj, prompt)
        s.spans[k] = (np.words[0].start, np.words[-1].end)
        k2 = k
        while k2 + 1 < len(nps) and s.joined(k2, k2 + 1) in (["and"], [","], ["or"], [",", "and"]):
            nxt = nps[k2 + 1]
            if nxt.det or k2 + 1 in s.found or k2 + 1 in s.used or len(nxt.words) != 1 or not object_ok(nxt.words):
                break
            s.found[k2 + 1] = (nxt.words, prompt)
            k2 += 1


def read_mentions(toks: list[Tok], sent: int) -> tuple[list[ObjectMention], str]:
    s = _Scan(toks, noun_phrases(toks))
    _predicated(s)
    _gapped(s)
    _prenominal(s)
    nps = s.nps
    out = []
    for k, (words, prompt) in sorted(s.found.items()):
        nouns = [w for w in words if is_noun(w) and w.low != "'s"] or [words[-1]]
        head = nouns[-1] if not any(w.low in LINK_WORDS for w in words) else head_before_link(words)
        # "each teapot's spout", "every chair": a singular that means all of them
        every = k < len(nps) and any(t.low in EVERY for t in nps[k].toks[: len(nps[k].toks) - len(nps[k].words)])
        out.append(
            ObjectMention(
                join_words(words),
                singular(head.low),
                " ".join(prompt.split()),
                s.spans.get(k, (words[0].start, words[-1].end)),
                sent,
                singular(head.low) != head.low or every,
            )
        )
    if out:
        return out, ""
    if not nps or not any(object_ok(np.words) for np in nps):
        return [], "no object named"
    return [], "no material phrase"


def object_then_material(words: Sequence[Tok], object_first: bool = False) -> tuple[list[Tok], list[Tok]] | None:
    """(object, material) of a phrase written object first: "tires worn black rubber", "body cobalt blue glaze",
    "back wall bright red", "kitchen table walnut" - the shortest object (ending in a noun that is not a known
    material, or a plural one: "tires") after which every word describes the look and one of them is a
    material, colour or finish. The tagger's tag of the object's last word is not trusted ("lamp" as JJ)."""
    for first_known in (True, False):  # a look that starts with a known word first: "floor grid | dark grey"
        for i in range(1, len(words)):
            obj, mat = list(words[:i]), list(words[i:])
            end = obj[-1]
            if end.low in LINK_WORDS:
                continue  # "polished steel with | a satin sheen" names no object
            plural = end.tag == "NNS" and singular(end.low) != end.low
            # an object that is also a material's name ("make the rug oak") when the phrase is written object first
            named = object_first and i == 1 and is_noun(end) and not is_colour(end)
            if is_colour(end) or is_finish(end.low) or (is_known(end, strong_only=True) and not plural and not named):
                continue
            participle = end.low.endswith("ed") and len(end.low) >= 5 and not material_noun(end.low)
            if end.low in MATERIAL_VERBS or participle or (end.tag in ("VBN", "VBD", "VBG") and not is_noun(end)):
                continue  # a participle describes the look: "wrapped rattan", "galvanised steel" have no object
            if first_known and not is_known(mat[0]):
                continue
            if (
                len(mat) > 1
                and end.tag == "NN"
                and mat[0].tag == "NN"
                and not (is_colour(mat[0]) or is_finish(mat[0].low))
            ):
                continue  # two singular nouns run on: a compound ("candy apple red paint"), not object | material
            if all(material_word(t) for t in mat) and any(is_known(t, strong_only=True) for t in mat):
                return obj, mat
    return None
