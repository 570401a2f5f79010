"""A prompt's words as the prompt parser reads them before it looks for the material's name: its tokens, a coat
named after a comma as a finish, numbers glued to a name apart, words of other languages as the English word they
mean, hyphenated names apart, and what follows "with" left out when it is a part (:func:`prompt_words`)."""

from __future__ import annotations

import re
import unicodedata

from ..core.explain import WordReading
from ..materials import knowledge
from ..materials.finishes import FinishLookup
from ..materials.substances import non_metal_substances
from ..materials.translations import translations

__all__ = ["named_in", "prompt_words", "tokens"]

_TOKEN = re.compile(r"[^\W_]+(?:[-'][^\W_]+)*")  # Unicode words: "زجاج" and "naïve" are words too
_GLUED_NUMBER = re.compile(r"([^\W\d_]{3,})(\d+)")


def tokens(prompt: str) -> list[str]:
    """The prompt's words, lower case, accents folded ("lamé" -> "lame", "curaçao" -> "curacao": the tables
    are written without them); other scripts are kept as they are."""
    folded = "".join(c for c in unicodedata.normalize("NFKD", prompt.lower()) if not unicodedata.combining(c))
    return _TOKEN.findall(unicodedata.normalize("NFC", folded).replace("\u2019", "'"))


def prompt_words(
    prompt: str, vocab: frozenset[str], finish_lookup: FinishLookup, reading: list[WordReading]
) -> list[str]:
    """The prompt's words as the parser reads them: coats after a comma as finishes, a catalogue's qualifiers
    after a comma before the name they qualify, numbers glued to a name
    apart, words of other languages in English, hyphenated names apart, and what follows "with" left out when
    it is a part."""
    parts = _coats_after_comma([tokens(p) for p in prompt.split(",")], vocab, finish_lookup, reading)
    raw = _digits_apart(_qualifiers_first(parts, vocab, reading), vocab)
    raw = _hyphens_apart(_translated(raw, vocab, reading), vocab, finish_lookup)
    return _before_with(raw, vocab, reading)


def _coats_after_comma(
    parts: list[list[str]], vocab: frozenset[str], finish_lookup: FinishLookup, reading: list[WordReading]
) -> list[list[str]]:
    """The comma-separated parts of a prompt, a coat named after a comma that follows a material read as that
    material's finish ("birch plywood, clear lacquer" -> "birch plywood" + "lacquered"; "steel, paint": painted
    steel): a coating noun whose participle is a finish word (lacquer, varnish, glaze, paint, enamel, patina), the
    part's colour and finish words kept but "clear", which a coat already is ("bronze statue, brown patina")."""
    out = parts[:1]
    for seg in parts[1:]:
        coat = _coat_finish(seg[-1], finish_lookup) if seg else None
        if coat is None or not named_in([t for p in out for t in p], vocab):
            out.append(seg)
            continue
        clear = finish_lookup("clear")
        kept = [t for t in seg[:-1] if t in knowledge.colors() or finish_lookup(t) not in (None, clear)]
        reading.append(WordReading(" ".join(seg), "finish", f"a coat over the material named before the comma: {coat}"))
        out.append([*kept, coat])
    return out


def _qualifiers_first(parts: list[list[str]], vocab: frozenset[str], reading: list[WordReading]) -> list[str]:
    """The prompt's words, the parts after its first comma before the first when the first names a material (or
    a substance WordNet files as no metal) and they name none: a catalogue writes the name, then what qualifies
    it ("acetone, hplc grade" is hplc-grade acetone, "glycerol, anhydrous" anhydrous glycerol) - the name, not the
    last qualifier, heads the phrase."""
    rest = [t for p in parts[1:] for t in p]
    first = parts[0]
    if not rest or named_in(rest, vocab) or not (named_in(first, vocab) or set(first) & non_metal_substances()):
        return [t for p in parts for t in p]
    reading.append(WordReading(" ".join(rest), "modifier", "after a comma: qualifies the name before it"))
    return [*rest, *first]


def _coat_finish(noun: str, finish_lookup: FinishLookup) -> str | None:
    """The finish word a coating noun's participle is ("lacquer" -> "lacquered", "enamel" -> "enamelled"), or None."""
    for form in (f"{noun}ed", f"{noun}d", f"{noun}led"):
        f = finish_lookup(form)
        if f is not None and (f.word == form or form in f.synonyms):
            return form
    return None


def _digits_apart(raw: list[str], vocab: frozenset[str]) -> list[str]:
    """A known material or colour name with a number glued on, as the name and the number (texture libraries'
    ids: "wood049" -> "wood 049", "marble006"); other words with digits ("c3", "ti6al4v") as they are."""
    out: list[str] = []
    for t in raw:
        m = _GLUED_NUMBER.fullmatch(t) if t not in vocab else None
        if m and (m.group(1) in vocab or m.group(1) in knowledge.colors()):
            out += [m.group(1), m.group(2)]
        else:
            out.append(t)
    return out


def _translated(raw: list[str], vocab: frozenset[str], reading: list[WordReading]) -> list[str]:
    """The words of another language that name a material, finish or colour as the English word they mean
    (:mod:`usd_text2mat.materials.translations`: "latón pulido" -> "brass polished"), the longest phrase first;
    a word the vocabulary knows is never translated, and a material word only in a prompt that names no material
    in English ("aluminium moka pot" stays aluminium), and only the first: other languages name the material
    before what qualifies it ("chêne massif huilé": oak, solid, oiled - not "huile", oil)."""
    table = translations()
    named = named_in(raw, vocab)
    out: list[str] = []
    i = 0
    while i < len(raw):
        n = next((n for n in range(min(table.longest, len(raw) - i), 0, -1) if " ".join(raw[i : i + n]) in table), 0)
        phrase = " ".join(raw[i : i + n])
        tr = table[phrase] if n and phrase not in vocab else None
        if tr is None or (named and tr.role == "material"):
            out.append(raw[i])
            i += 1
            continue
        named |= tr.role == "material"
        reading.append(WordReading(phrase, "translated", f"{tr.english!r}, a {tr.role} word ({tr.source})"))
        out += tr.english.split()
        i += n
    return out


def _hyphens_apart(raw: list[str], vocab: frozenset[str], finish_lookup: FinishLookup) -> list[str]:
    """A hyphenated word no table knows whose words apart are a colour or a material name, as those words
    ("off-white" -> "off white")."""
    out: list[str] = []
    cols = knowledge.colors()
    for t in raw:
        apart = t.replace("-", " ") if "-" in t else None  # the lookups below only for hyphenated words
        if apart and (apart in cols or apart in vocab) and not (t in vocab or t in cols or finish_lookup(t)):
            out += apart.split()
        else:
            out.append(t)
    return out


def _before_with(raw: list[str], vocab: frozenset[str], reading: list[WordReading]) -> list[str]:
    """The words before "with" when both they and the words after it name a material: what follows "with" is a
    part of the thing ("brass table lamp with linen shade": a brass lamp), not the material it is made of."""
    if "with" not in raw[1:]:
        return raw
    w = raw.index("with", 1)
    if not (named_in(raw[:w], vocab) and named_in(raw[w + 1 :], vocab)):
        return raw
    reading.append(WordReading(" ".join(raw[w:]), "object", "after 'with': a part of the thing, not its material"))
    return raw[:w]


def named_in(words: list[str], vocab: frozenset[str]) -> bool:
    """Whether a known material name lies among ``words``."""
    return any(" ".join(words[i : i + k]) in vocab for i in range(len(words)) for k in (1, 2, 3, 4))
