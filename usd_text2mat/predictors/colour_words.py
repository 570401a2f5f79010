"""Where a colour word colours: the colour phrase of a prompt. A colour-table word that is also a thing (olive,
rust, mustard: :func:`usd_text2mat.materials.lexicon.colour_nouns`) is a colour where it modifies a material
(:func:`usd_text2mat.materials.lexicon.reads_as_colour`, shared with the matcher's look-name rule) and, in a
prompt, in three more places a catalogue or a person puts a colour: alone ("aubergine": the colour of the thing it
is named after, on an opaque surface), before a last word no table knows ("pistachio gelato"), and last, after a
material and the product it is ("nylon ripstop olive"). A material name after a tint word is the tint's colour
("glass - tinted bronze")."""

from __future__ import annotations

from collections.abc import Sequence

from ..core.explain import WordReading
from ..materials import knowledge
from ..materials.finishes import FinishLookup, makes_metal
from ..materials.lexicon import Lexicon, colour_nouns, reads_as_colour
from ..materials.objects import ObjectMaterial, object_materials
from ..text.inflection import singular

__all__ = ["TINT_WORDS", "colour_phrase"]

#: Words after which a colour word that is also a material is the tint of a material named before them ("glass -
#: tinted bronze": bronze-tinted glass).
TINT_WORDS = frozenset({"tinted", "tint"})


def _colour_noun_here(toks: Sequence[str], i: int, vocab: frozenset[str], finish_lookup: FinishLookup) -> str:
    """Why the colour noun ``toks[i]`` names a colour in this prompt, or "" (module doc): alone (every other word a
    finish), before a last word no table knows, or last after a material and another word; never a material name
    or a thing whose material a table names."""
    word, last = toks[i], len(toks) - 1
    thing = _object(word)
    if word in vocab or (thing is not None and thing.material):
        return ""  # a material, or a thing whose material a table names ("a pebble": rock)
    if all(finish_lookup(t) is not None for j, t in enumerate(toks) if j != i):
        return "alone: the colour of the thing it is named after, on an opaque surface"
    if i == last - 1 and _unknown(toks[last], vocab, finish_lookup):
        return f"before {toks[last]!r}, a word no table knows: its colour"
    after_material = any(" ".join(toks[a:b]) in vocab for a in range(i - 1) for b in range(a + 1, i))
    if i == last and i >= 2 and toks[i - 1] not in vocab and after_material:
        return "last, after the material and the product: the product's colour (catalogue order)"
    return ""


def _unknown(word: str, vocab: frozenset[str], finish_lookup: FinishLookup) -> bool:
    """A word no table reads: no material, colour, finish or object name."""
    known = word in vocab or word in knowledge.colors() or finish_lookup(word) is not None
    return not known and _object(word) is None


def _object(word: str) -> ObjectMaterial | None:
    """The objects table's row of ``word`` or of its singular ("pennies")."""
    table = object_materials()
    return table.get(word) or table.get(singular(word))


def colour_phrase(
    toks: list[str], vocab: frozenset[str], lex: Lexicon, finish_lookup: FinishLookup, reading: list[WordReading]
) -> tuple[str | None, list[bool]]:
    """The longest colour-table or pigment phrase that names a colour here, and which tokens it used."""
    cols = knowledge.colors()
    nouns = colour_nouns()
    pigments = lex.pigments
    used = [False] * len(toks)
    for n in (4, 3, 2, 1):
        # a plain colour word before a material name used as a colour ("copper blue paint" is blue)
        for i in sorted(range(len(toks) - n + 1), key=lambda i: " ".join(toks[i : i + n]) in vocab):
            phrase = " ".join(toks[i : i + n])
            if (phrase in cols or phrase in pigments) and not any(used[i : i + n]):
                tinted = i > 0 and toks[i - 1] in TINT_WORDS and any(t in vocab for t in toks[: i - 1])
                if phrase in vocab and not any(t in vocab for t in toks[i + n :]) and not tinted:
                    continue  # a material name heading the prompt; after a tint word, the tint's colour
                here = _colour_noun_here(toks, i, vocab, finish_lookup) if n == 1 and phrase in nouns else ""
                if n == 1 and phrase in nouns and not (reads_as_colour(toks, i, vocab) or here or tinted):
                    continue  # "rust streaked chrome", "ash covered steel": the thing, not its colour
                if n == 1 and finish_lookup(phrase) is not None:
                    continue  # "dark", "pale", "light": a finish on the material, not the colour of that name
                if n > 1 and makes_metal(finish_lookup(toks[i])) and " ".join(toks[i + 1 : i + n]) in cols:
                    continue  # "metallic blue car paint": the colour blue, and a metallic finish on the paint
                if _in_material_name(toks, i, i + n, vocab):
                    continue  # part of a material name ("pink gold", "olive oil", "red wine"), not a colour
                if phrase in pigments and phrase not in cols:
                    color = pigments[phrase].color
                    reading.append(WordReading(phrase, "pigment", f"colour {color!r} ({pigments[phrase].source})"))
                else:
                    color = phrase
                    why = f"colour table: {knowledge.color_sources()[phrase]}" + (f"; {here}" if here else "")
                    reading.append(WordReading(phrase, "colour", why))
                for j in range(i, i + n):
                    used[j] = True
                return color, used
    return None, used


def _in_material_name(toks: Sequence[str], start: int, end: int, vocab: frozenset[str]) -> bool:
    """Whether ``toks[start:end]`` lies inside a longer material name of up to 4 words."""
    for a in range(max(0, start - 3), start + 1):
        for b in range(end, min(len(toks), a + 4) + 1):
            if b - a > end - start and " ".join(toks[a:b]) in vocab:
                return True
    return False
