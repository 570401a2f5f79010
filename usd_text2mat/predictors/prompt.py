"""Prompt -> :class:`PromptParts`: the one prompt parser - training, retrieval, the learned model and evaluation all
read prompts with :func:`parse_prompt` (identity first: what the material is, then colour, finishes, forms)."""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass

from ..core.errors import InputError
from ..core.explain import WordReading
from ..materials import knowledge
from ..materials.finishes import Finish, FinishLookup, finish_for
from ..materials.lexicon import (
    COMPOUND,
    CONDITIONS,
    FORMS,
    Lexicon,
    LexiconEntry,
    alloy_base,
    colour_nouns,
    lexicon,
    neutral_words,
)
from ..materials.objects import NEUTRAL, ObjectMaterial, object_materials
from ..text.inflection import singular
from .colour_words import colour_phrase
from .prompt_words import named_in, prompt_words, tokens

__all__ = [
    "GENERIC_NOUN",
    "MAX_PROMPT_CHARS",
    "STOPWORDS",
    "FinishLookup",
    "PromptParts",
    "WordReading",
    "check_prompt",
    "parse_prompt",
    "tokens",
]

MAX_PROMPT_CHARS = 1000
STOPWORDS = frozenset(
    (
        "a an the of with and in on made from finish finished look looking surface material texture some very"
        + " slightly quite rather bit kind sort like"
    ).split()
)
#: Words that end a prompt describing a finish ("brilliant finish", "satin look").
LOOK_WORDS = frozenset("finish finished look surface texture".split())
#: Noun used when a prompt names only colours and finishes ("shiny red").
GENERIC_NOUN = "paint"
#: The knowledge-base material a chemical compound of a named material takes ("chromium oxide", "iron oxide"):
#: an ionic or covalent solid, a dielectric - never the metal it is made of.
COMPOUND_MATERIAL = "ceramic"


@dataclass(frozen=True, slots=True)
class PromptParts:
    """A parsed prompt - the one parse that training, retrieval, the learned model and eval share.

    ``noun`` is the knowledge-base material to look up (a lexicon name resolves to its material: "zebrawood" ->
    "wood"); ``name`` the material name as written; ``named`` whether it is a known name (the knowledge base's or
    the lexicon's) rather than a guess at the last word; ``entry`` the lexicon row when the name came from it.
    ``modifiers`` are the words that modify it (finish adjectives and unknown adjectives such as "lustrous");
    ``finishes`` the known finishes among them; ``color`` a colour word of the colour table or None (written, or
    implied by the name: "pink gold"). ``text`` is what the learned model embeds: the prompt without its neutral
    words and the object it is on ("a 14k gold ring" -> "gold"). ``reading`` is every word's role, for
    ``--explain``.
    """

    tokens: tuple[str, ...]
    color: str | None
    finishes: tuple[Finish, ...]
    noun: str
    modifiers: tuple[str, ...] = ()
    name: str = ""
    named: bool = False
    entry: LexiconEntry | None = None
    text: str = ""
    reading: tuple[WordReading, ...] = ()


def check_prompt(prompt: object) -> str:
    if not isinstance(prompt, str):
        raise InputError(f"prompt: expected a string, got {type(prompt).__name__}")
    text = " ".join(prompt.split())
    if not text:
        raise InputError("prompt is empty; expected a material description such as 'polished brass'")
    if len(text) > MAX_PROMPT_CHARS:
        raise InputError(
            f"prompt is {len(text)} characters; expected at most {MAX_PROMPT_CHARS} (use 'apply' for paragraphs)"
        )
    if not tokens(text):
        raise InputError(f"prompt {text[:60]!r} has no words; expected a material description such as 'polished brass'")
    return text


def parse_prompt(
    prompt: str,
    finish_lookup: FinishLookup = finish_for,
    nouns: frozenset[str] | None = None,
    lex: Lexicon | None = None,
) -> PromptParts:
    """A prompt read identity first: neutral words dropped, the material's name read as a unit (longest known
    name wins), then the leftover words as colour, finishes, conditions, forms and other modifiers.

    ``nouns`` is the knowledge-base vocabulary the caller may use (default: every name and alias; evaluation
    passes the training vocabulary only) and ``lex`` the lexicon (default: the packaged one, restricted to
    ``nouns``' materials when ``nouns`` is given); ``finish_lookup`` the finish words it may use.

    * neutral: grades, alloy numbers, sizes, brands, quantities, containers and articles
      (:func:`usd_text2mat.materials.lexicon.neutral_words`) never change what the material is;
    * colour: the longest colour-table or pigment phrase that is not a lone finish word ("dark", "pale"), unless
      it is a material noun in head position ("lustrous copper", "orange") or before an object word ("copper
      kettle"), or lies inside a longer material name ("pink gold", "silver fir", "olive oil", "red wine");
      before another material ("gold paint") it names a colour. A colour noun ("olive", "rust", "ash") is a
      colour only where it modifies a material (:func:`usd_text2mat.materials.lexicon.reads_as_colour`);
    * material: the longest known name ending the prompt ("cast iron"), else the rightmost known name anywhere
      ("copper kettle", "glass 108"), else the last word with a letter in it; colour- or finish-only prompts
      ("shiny red") describe paint. "X-plated Y" shows X. A lexicon name takes its material's values and
      the colour it implies; a name followed by a compound word ("chromium oxide") is that compound, a
      dielectric (:data:`COMPOUND_MATERIAL`'s values). A colour phrase led by a finish that makes a surface
      metallic ("metallic blue") is that finish and the colour ("metallic blue car paint": blue metallic paint);
    * modifiers: the other words, except forms ("leaf", "veneer") and object words after the material noun
      ("kettle" in "copper kettle"): only finish words there count; finishes: the known finishes among them.
    """
    kb_vocab = knowledge.material_nouns() if nouns is None else nouns
    if lex is None:
        lex = lexicon() if nouns is None else lexicon().restricted(nouns)
    vocab = lex.vocabulary(kb_vocab)
    reading: list[WordReading] = []
    raw = prompt_words(prompt, vocab, finish_lookup, reading)
    kept = _without_neutral(raw, vocab, reading)
    toks = [t for t in kept if t not in STOPWORDS] or kept
    toks = _joined_finishes(toks, finish_lookup)
    toks, plated = _plating(toks, vocab, finish_lookup, reading)
    color, used = colour_phrase(toks, vocab, lex, finish_lookup, reading)
    rest = [t for j, t in enumerate(toks) if not used[j]] or ([] if color else toks)
    noun, mods, after, named = _material_name(rest, vocab, finish_lookup)
    if named or noun != GENERIC_NOUN:  # also "coffee mug": an object holding a material
        read = (noun, mods, after, named)
        noun, mods, after, named, color = _object(rest, vocab, finish_lookup, color, reading, read, raw)
    if color is None:
        color, mods = _left_colour(mods, vocab, finish_lookup, reading)
    name, entry = noun, None
    if named and after[:1] and after[0] in OXIDATION_STATES:  # "copper(ii) sulfate": the ion's charge
        after = after[1:] if after[1:2] and COMPOUND.fullmatch(after[1]) else after
    if named and after and COMPOUND.fullmatch(after[0]) and COMPOUND_MATERIAL in kb_vocab:
        # "chromium oxide", "red iron oxide": a compound of the named material, a dielectric
        name, noun, after = f"{noun} {after[0]}", COMPOUND_MATERIAL, after[1:]
        why = f"a chemical compound of {name.rsplit(' ', 1)[0]!r}: a dielectric, never the metal - values of {noun!r}"
        reading.append(WordReading(name, "material", why))
    else:
        if noun not in kb_vocab and noun in lex.entries:
            entry = lex.entries[noun]
            noun = entry.material
            if entry.color and color is None:
                color = entry.color
        _read_material(name, noun, named, entry, color, reading)
    _read_after(after, plated, finish_lookup, reading)
    fins, kept_mods = _modifiers(mods, finish_lookup, reading)
    if entry is not None:  # finishes that are part of the name's look ("blued steel": a coat over the steel)
        fins += [f for f in map(finish_lookup, entry.finishes) if f is not None and f not in fins]
    # what the learned model embeds: the prompt without its neutral words and without the object the material is
    # on ("a 3 mm velvet panel" -> "velvet"); the prompt itself when it has neither
    dropped = {t for t in after if finish_lookup(t) is None}
    words = [t for t in kept if t not in dropped]
    text = " ".join(words) if len(words) < len(raw) else prompt
    return PromptParts(
        tuple(toks), color, tuple(fins), noun, tuple(kept_mods), name, named, entry, text, tuple(reading)
    )


#: Roman numerals a chemical name writes between a metal and its compound word ("iron(iii) oxide").
OXIDATION_STATES = frozenset("i ii iii iv v vi vii".split())

_DIGIT_IN = re.compile(r"\d")  # a word with a digit ("4k-jpg", "c3") is a code, never the material's name


def _left_colour(
    mods: list[str], vocab: frozenset[str], finish_lookup: FinishLookup, reading: list[WordReading]
) -> tuple[str | None, list[str]]:
    """A colour word left beside a longer name ("pink gold leaf": leaf of pink gold), and the other modifiers."""
    left = [
        m for m in mods if m in knowledge.colors() and finish_lookup(m) is None and m not in vocab
        and m not in colour_nouns()
    ]  # fmt: skip
    if not left:
        return None, mods
    reading.append(WordReading(left[0], "colour", f"colour table: {knowledge.color_sources()[left[0]]}"))
    return left[0], [m for m in mods if m != left[0]]


def _without_neutral(raw: list[str], vocab: frozenset[str], reading: list[WordReading]) -> list[str]:
    """The tokens without the neutral words (grades, sizes, brands...), except inside a known name; an alloy
    designation is its base metal ("ti-6al-4v" -> titanium: :func:`usd_text2mat.materials.lexicon.alloy_base`)."""
    for i, t in enumerate(raw):
        base = alloy_base(t) if t not in vocab else None
        if base is not None and base in vocab:
            reading.append(WordReading(t, "alloy", f"an alloy designation in chemical notation: {base}"))
            raw = [*raw[:i], base, *raw[i + 1 :]]
    protected = {
        j
        for n in (4, 3, 2)
        for i in range(len(raw) - n + 1)
        if " ".join(raw[i : i + n]) in vocab
        for j in range(i, i + n)
    }
    neutral = neutral_words(raw, protected)
    for i, why in sorted(neutral.items()):
        reading.append(WordReading(raw[i], "neutral", why))
    return [t for i, t in enumerate(raw) if i not in neutral] or raw


def _joined_finishes(toks: list[str], finish_lookup: FinishLookup) -> list[str]:
    """Two words written apart that are one finish word closed or hyphenated ("sand blasted" -> "sandblasted",
    "powder coated" -> "powder-coated") as that word; a metal's colour word before "effect" is that colour and
    the metallic finish ("gold effect paint": metallic gold paint), "chrome effect" the chrome-plated finish."""
    out: list[str] = []
    i = 0
    toks = [w for j, t in enumerate(toks) for w in _effect(toks, j, finish_lookup)]
    while i < len(toks):
        pair = toks[i : i + 2]
        joined = next((w for w in ("".join(pair), "-".join(pair)) if len(pair) == 2 and finish_lookup(w)), None)
        out.append(joined or toks[i])
        i += 2 if joined else 1
    return out


#: Colour words that are metals' colours: before "effect" they name a metal-effect paint ("copper effect").
METAL_COLOURS = frozenset("gold silver copper bronze brass pewter steel platinum".split())
#: Words after a metal's colour that make it a metal-look finish: "copper effect paint", "gold-tone hardware" (a
#: plated or coated part that shows that metal's colour).
EFFECT_WORDS = frozenset({"effect", "tone", "toned"})
#: Words before "effect" that name a mirror: a chrome-effect paint's flat aluminium flakes read as chrome.
MIRROR_WORDS = frozenset({"chrome", "mirror"})


def _effect(toks: list[str], j: int, finish_lookup: FinishLookup) -> list[str]:
    """``toks[j]`` as it reads around "effect": a metal's colour word before it is the metallic finish and that
    colour ("copper effect paint" -> metallic copper paint, the finish first so the colour modifies what follows
    it); "chrome effect" / "mirror effect" is the chrome-plated finish."""
    t = toks[j]
    hyphen = t.endswith(tuple(f"-{w}" for w in EFFECT_WORDS))
    word = t.rsplit("-", 1)[0] if hyphen else t
    before_effect = hyphen or (j + 1 < len(toks) and toks[j + 1] in EFFECT_WORDS)
    if t in EFFECT_WORDS and j > 0 and toks[j - 1] in METAL_COLOURS | MIRROR_WORDS:
        return []
    if not before_effect or finish_lookup(t) is not None:
        return [t]
    if word in MIRROR_WORDS and finish_lookup("chrome-plated") is not None:
        return ["chrome-plated"]
    if word in METAL_COLOURS and finish_lookup("metallic") is not None:
        return ["metallic", word]
    return [t]


def _material_name(
    rest: list[str], vocab: frozenset[str], finish_lookup: FinishLookup
) -> tuple[str, list[str], list[str], bool]:
    """(noun, modifiers, words after the noun, whether the noun is a known name): the longest known name ending
    the words, else the rightmost known name, else the last word with a letter and no digit (or paint). A finish
    word that is also a material name (satin, plush, mirror) after another material name is that material's
    finish."""
    worded = [i for i, t in enumerate(rest) if any(c.isalpha() for c in t) and not _DIGIT_IN.search(t)]
    noun, mods, after, named = GENERIC_NOUN, list(rest), [], False
    if worded:
        last = worded[-1]
        noun, mods = rest[last], rest[:last] + rest[last + 1 :]
    for end in range(len(rest), 0, -1):  # the suffix first, then further left
        k = next((k for k in range(min(4, end), 0, -1) if " ".join(rest[end - k : end]) in vocab), 0)
        if k == 1 and finish_lookup(rest[end - 1]) is not None and named_in(rest[: end - 1], vocab):
            continue  # a finish word that is also a material, after a material: its finish ("brass satin")
        if k:
            # words after the material noun name the object it is on ("copper kettle"), not the material:
            # only finish words there are modifiers ("canvas ... frosted finish")
            after = rest[end:]
            noun, named = " ".join(rest[end - k : end]), True
            mods = rest[: end - k] + [t for t in after if finish_lookup(t) is not None]
            return noun, mods, after, named
    if worded and finish_lookup(noun) is not None:  # "shiny red", "polished": a finish, not a noun
        noun, mods = GENERIC_NOUN, list(rest)
    return noun, mods, after, named


def _object(
    rest: list[str],
    vocab: frozenset[str],
    finish_lookup: FinishLookup,
    color: str | None,
    reading: list[WordReading],
    read: tuple[str, list[str], list[str], bool],
    raw: Sequence[str] = (),
) -> tuple[str, list[str], list[str], bool, str | None]:
    """An object named without a material word ("tennis ball", "old sneaker"): the material it is usually made of
    (:mod:`usd_text2mat.materials.objects`; transparent where its source says so), else the neutral dielectric;
    ``read`` (noun, modifiers, words after it, whether named) as it was otherwise. After a material name, only an
    object whose name reaches back over that material word: one whose material a source names ("coffee mug" is
    stoneware, not coffee; "steel wool" is steel, not wool), or one with none whose material is named before it
    ("brass paper fastener": brass, not paper); a copper kettle stays copper. Without a material name, in a
    prompt (``raw``) ending in one of :data:`LOOK_WORDS`, an object before the finish's words names it ("cymbal
    brilliant finish": the cymbal's brass; not "kettle descaler", whose last word is another thing)."""
    noun, mods, after, named = read
    past = len(after) if named else 0
    anywhere = bool(raw) and raw[-1] in LOOK_WORDS
    table = object_materials()
    spans = [(len(rest) - n, n) for n in (3, 2, 1) if len(rest) >= n]
    if not named and anywhere:  # then further left: the rightmost object with a sourced material
        spans += [(i, n) for i in range(len(rest) - 2, -1, -1) for n in (3, 2, 1) if 0 <= i and i + n < len(rest)]
    for i, n in spans:
        words = rest[i : i + n]
        phrase = " ".join(words)
        # a two-word object WordNet writes closed ("wood screw": woodscrew)
        obj = (
            table.get(phrase)
            or (table.get("".join(words)) if n == 2 else None)
            or table.get(" ".join([*words[:-1], singular(words[-1])]))  # "razor blades", "pennies"
        )
        at_end = i + n == len(rest)
        if obj is None or (not at_end and not obj.material):
            continue
        if named and (n <= past or (not past and n <= len(noun.split()))):
            continue  # the object's name does not reach back over the material name ("window pane" is the name)
        if named and not obj.material:
            before = _material_name(rest[:i], vocab, finish_lookup) if i else None
            if before is None or not before[3] or before[2]:
                continue
            reading.append(WordReading(phrase, "object", f"{obj.why}; made of the material named before it"))
            return before[0], before[1] + _clear(obj), [], True, color
        material = obj.material if obj.material in vocab else NEUTRAL
        reading.append(WordReading(phrase, "object", obj.why))
        return material, rest[:i] + rest[i + n :] + _clear(obj), [], True, color or obj.color
    return noun, mods, after, named, color


def _clear(obj: ObjectMaterial) -> list[str]:
    """The finish word a transparent object's look adds ("cellophane": transparent plastic)."""
    return ["transparent"] if obj.transparent else []


def _read_material(
    name: str, noun: str, named: bool, entry: LexiconEntry | None, color: str | None, reading: list[WordReading]
) -> None:
    if named or noun == GENERIC_NOUN:
        why = f"lexicon: {entry.source} -> values of {noun!r}" if entry else "knowledge-base material name"
        if noun == GENERIC_NOUN and not named:
            why = "no material named: colour and finish words describe paint"
        reading.append(WordReading(name, "material", why))
    else:
        reading.append(WordReading(name, "material", "not a known name: the nearest knowledge-base material"))
    if entry and entry.color and color == entry.color:
        reading.append(WordReading(name, "colour", f"colour {color!r} implied by the name ({entry.look.color})"))
    if entry is not None:
        look = _look_why(entry, noun)
        if look:
            reading.append(WordReading(name, "look", look))


def _look_why(entry: LexiconEntry, noun: str) -> str:
    """Where the name's own look comes from, value by value (empty when it is all the parent's)."""
    src = entry.look
    parts = []
    if src.kind != "parent":
        parts.append(f"kind {entry.kind}: {src.kind}")
    if entry.f0 is not None:
        parts.append(f"F0 {tuple(round(x, 3) for x in entry.f0)}: {src.color}")
    if entry.ior is not None and src.ior != "parent":
        parts.append(f"IOR {entry.ior:g}: {src.ior}")
    if entry.finishes:
        parts.append(f"finishes {', '.join(entry.finishes)}: {src.finishes}")
    if not parts and entry.color is None:
        return ""
    return "; ".join(parts + [f"the rest: values of {noun!r}"])


def _read_after(after: list[str], plated: list[str], finish_lookup: FinishLookup, reading: list[WordReading]) -> None:
    for t in after:
        if t in FORMS:
            reading.append(WordReading(t, "form", "the form it comes in: does not change the look"))
        elif finish_lookup(t) is None:
            reading.append(WordReading(t, "object", "after the material: names the object it is on"))
    for t in plated:
        reading.append(WordReading(t, "object", "under the plating: not visible"))


def _modifiers(
    mods: list[str], finish_lookup: FinishLookup, reading: list[WordReading]
) -> tuple[list[Finish], list[str]]:
    """The known finishes among the modifiers (once each), and the modifiers the learned model reads."""
    fins: list[Finish] = []
    kept_mods: list[str] = []
    for m in mods:
        f = finish_lookup(m)
        if f is not None:
            if f not in fins:
                fins.append(f)
            kept_mods.append(m)
            role = "condition" if m in CONDITIONS else "finish"
            reading.append(WordReading(m, role, f"finish {f.word!r}: {f.why}"))
        elif m in FORMS:
            reading.append(WordReading(m, "form", "the form it comes in: does not change the look"))
        elif m in CONDITIONS:
            reading.append(WordReading(m, "condition", "no documented edit for this condition: ignored"))
        else:
            kept_mods.append(m)
            reading.append(WordReading(m, "modifier", "not in the finish table: the learned model reads it"))
    return fins, kept_mods


def _plating(
    toks: list[str], vocab: frozenset[str], finish_lookup: FinishLookup, reading: list[WordReading]
) -> tuple[list[str], list[str]]:
    """ "gold-plated brass" / "gold plated brass": the plating metal is what shows; the words naming the
    material under it are dropped (returned second). A plating the finish table knows ("chrome-plated") stays a
    finish."""
    out: list[str] = []
    for t in toks:
        m = re.fullmatch(r"([^\W\d_]+)-plated", t)
        if m and finish_lookup(t) is None and m.group(1) in vocab:
            out += [m.group(1), "plated"]
        else:
            out.append(t)
    if "plated" not in out:
        return out, []
    j = out.index("plated")
    if j == 0 or out[j - 1] not in vocab:
        return out, []
    under = [t for t in out[j + 1 :] if t in vocab]
    reading.append(WordReading("plated", "form", f"plated with {out[j - 1]!r}: the plating is what shows"))
    return [t for t in out[:j]] + [t for t in out[j + 1 :] if t not in vocab], under
