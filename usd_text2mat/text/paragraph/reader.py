"""The reader: a paragraph cut into chunks, sentences and clauses (asides, exceptions, "too"), each clause
read by the role grammar or as a catalogue line; the public ``parse_text`` and ``parse``."""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import replace

from ...core.errors import InputError
from ..inflection import singular
from ..tagger import sentence_spans
from .catalogue import LABEL, catalogue_mentions, only_look, verb_tagged
from .phrases import prompt_of
from .records import DroppedClause, ObjectMention, ParsedSentence, ParsedText
from .roles import object_ok, read_mentions
from .vocabulary import CLAUSE_VERBS, DETERMINERS, MAX_CHARS, PRO_FORMS, vocab
from .words import Tok, is_colour, is_finish, is_noun, join_words, material_noun, tokenize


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
        look = [] if inner else [t for t in tokenize(piece[a:b], at + a) if t.low[:1].isalnum()]
        if look and only_look(look):
            mentions = _aside_look(piece, a, at, si, look, mentions)  # "the vase is glass (frosted)"
        elif look and all(is_colour(t) or is_finish(t.low) or t.tag == "RB" for t in look) and mentions:
            mentions = _aside_look(piece, a, at, si, look, mentions)
        else:
            mentions += inner
            if not inner and _has_material_word(piece[a:b]):
                why = "an aside in parentheses names no object"
                dropped.append(DroppedClause(piece[a:b], (at + a, at + b), why))
    return mentions, "" if mentions else reason, tuple(dropped)


def _aside_look(
    piece: str, a: int, at: int, si: int, look: list[Tok], mentions: list[ObjectMention]
) -> list[ObjectMention]:
    """An aside that is only a look: it describes the look of the mention just before it ("the vase is glass
    (frosted)"), or gives the object just before it its look ("the handles (brushed brass) are on the doors")."""
    words = " ".join(t.low for t in look)
    before = [m for m in mentions if m.span[1] <= at + a]
    if before and not material_noun(look[-1].low):
        last = before[-1]
        return [replace(m, prompt=f"{words} {m.prompt}") if m is last else m for m in mentions]
    toks = [t for t in tokenize(piece[: a - 1], at) if t.low[:1].isalnum()]
    nouns = [t for t in toks if is_noun(t)]
    if not nouns or not object_ok(nouns[-1:]):
        return mentions
    head = nouns[-1]
    mention = ObjectMention(
        head.low, singular(head.low), prompt_of(look), (head.start, head.end), si, singular(head.low) != head.low
    )
    return [*mentions, mention]


def _read_piece(piece: str, at: int, si: int) -> tuple[list[ObjectMention], str]:
    toks = tokenize(piece, at)
    mentions, reason = read_mentions(toks, si)
    labelled = LABEL.match(piece) is not None
    if not mentions or labelled or not verb_tagged(toks):  # a catalogue line: "Spout: brushed copper."
        listed = catalogue_mentions(piece, at, si, toks)
        if len(listed) > len(mentions) or (listed and labelled and len(listed) == len(mentions)):
            mentions, reason = listed, ""
    return mentions, reason


_PAREN = re.compile(r"\(([^()]{1,300})\)")


#: "except (for) X, which is Y", "apart from X - Y", "but the lid, which is brass": an exception and its own look.
_EXCEPT = re.compile(
    r",?\s*\b(?:except(?:\s+for)?|apart\s+from|other\s+than|save\s+for|but)\s+(?=the\b|for\b|its\b|their\b)", re.I
)


_EXCEPT_LOOK = re.compile(r"\s*(?:,\s*(?:which|that|who)\s+(?:is|are)|\s(?:is|are)|\s[-\u2013\u2014:])\s+", re.I)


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
    words = [(owner.head + ("s" if PRO_FORMS[w.lower()] else "")) if w.lower() in PRO_FORMS else w for w in who.split()]
    span = (at + cut.end(), at + cut.end() + len(rest.rstrip(" .")))
    written = " ".join(w for w in who.split() if w.lower() not in DETERMINERS or w.lower() in PRO_FORMS)
    if what:
        got, _ = read_mentions(tokenize(f"{' '.join(words)} is {what}", at + cut.end()), si)
        return [replace(m, span=span, object=written.lower()) for m in got]  # "first one" as written
    toks = [t for t in tokenize(" ".join(words), at + cut.end()) if t.low[:1].isalnum() and t.low not in DETERMINERS]
    nouns = [t for t in toks if is_noun(t)]
    if not nouns:
        return []
    head = singular(nouns[-1].low)
    return [ObjectMention(written.lower(), head, "", span, si, head != nouns[-1].low, exclude=True)]


def _has_material_word(text: str) -> bool:
    nouns, colours, _ = vocab()
    return any(w in nouns or w in colours or is_finish(w) for w in re.findall(r"[a-z]+", text.lower()))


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
    toks = [t for t in tokenize(m.group("obj"), at + m.start("obj")) if t.low[:1].isalnum()]
    nouns = [t for t in toks if is_noun(t)]
    if not nouns or not object_ok(nouns[-1:]):
        return []
    head = singular(nouns[-1].low)
    span = (toks[0].start, toks[-1].end)
    return [ObjectMention(join_words(toks), head, before.prompt, span, si, head != nouns[-1].low)]


_AND_IMPERATIVE = re.compile(r"\s+and\s+(?=(?:make|paint|colour|color|turn|give|set)\s)", re.IGNORECASE)


_COORDINATION = re.compile(r",\s*(?:and|but|while|whereas)\s+", re.IGNORECASE)


def _has_verb(text: str) -> bool:
    words = re.findall(r"[a-z']+", text.lower().replace("\u2019", "'"))
    return any(w in CLAUSE_VERBS for w in words)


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
