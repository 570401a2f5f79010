"""Build ``knowledge/data/translations.tsv``: material, finish and colour words of other languages and the English
word each one means, from the FreeDict bilingual dictionaries (X -> English) that Debian packages.

    python -m usd_text2mat.training.translations_build WORDNET_DICT FREEDICT_DIR

``FREEDICT_DIR`` holds dictd files (``freedict-deu-eng.index`` + ``.dict.dz``), for instance the
``usr/share/dictd`` folders of ``apt-get download dict-freedict-deu-eng ...`` unpacked with ``dpkg-deb -x``; the
languages and versions used are listed in ``SOURCES.md``. A headword is kept when the translations of its first
sense that names one (an entry's first line, or its numbered senses) include a word the product knows: a
material name (lexicon or knowledge base), a finish word or a colour name - the material first. Headwords that are
English words (any WordNet 3.1 lemma, its plural or past participle, or a word of a name our tables know)
are left out, and so is a headword whose
languages disagree on the material. Nothing is translated by hand; the source of every row names its dictionary.
"""

from __future__ import annotations

import csv
import gzip
import re
import sys
from collections import Counter
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path

from ..materials import knowledge
from ..materials.finishes import finish_for
from ..materials.lexicon import lexicon
from ..predictors.prompt import STOPWORDS, tokens
from .lexicon_build.sources import KNOWLEDGE

__all__ = ["TranslationRow", "dictionary_senses", "main", "translation_rows"]

OUT = KNOWLEDGE / "data" / "translations.tsv"
LICENSE_OUT = KNOWLEDGE / "data" / "licenses" / "freedict_SOURCE_AND_LICENSE.txt"

#: FreeDict's licence for each dictionary this build reads (Debian's ``copyright`` file of the packages).
LICENCES = {
    "ces-eng": "GPL-2+",
    "eng-ces": "GPL-2+",
    "eng-dan": "GPL-3+",
    "eng-deu": "GPL-3+",
    "eng-ell": "GPL-2+",
    "eng-fin": "CC-BY-SA-3.0",
    "eng-fra": "GPL-2+",
    "eng-hun": "GPL-2",
    "eng-ind": "CC-BY-SA-3.0",
    "eng-ita": "GPL-2+",
    "eng-jpn": "CC-BY-SA-3.0",
    "eng-nld": "GPL-2+",
    "eng-pol": "GPL-3+",
    "eng-por": "GPL-2+",
    "eng-rus": "GPL-2+",
    "eng-spa": "GPL-2+",
    "eng-swe": "GPL-2+",
    "eng-tur": "GPL-2+",
    "dan-eng": "GPL-3+",
    "deu-eng": "GPL-3+",
    "fin-eng": "CC-BY-SA-3.0",
    "fra-eng": "GPL-2+",
    "hun-eng": "GPL-2",
    "ita-eng": "GPL-2+",
    "nld-eng": "GPL-2+",
    "pol-eng": "CC-BY-SA-3.0",
    "por-eng": "GPL-2+",
    "spa-eng": "GPL-2+",
    "swe-eng": "GPL-2+",
    "tur-eng": "GPL-2+",
}

#: How many of a headword's first senses may give it a finish or colour meaning.
LEADING_SENSES = 3

#: The longest headword kept, in words (longer ones are phrases and examples, not names).
MAX_WORDS = 3

LICENCE_HEAD = """translations.tsv - words of other languages and the English word each means

Derived (by python -m usd_text2mat.training.translations_build) from the FreeDict project's bilingual
dictionaries, https://freedict.org/, as packaged by Debian (dict-freedict-XXX-eng and dict-freedict-eng-XXX,
versions 2022.04.21 and 2022.12.07). Each row's "source" column names the dictionaries it comes from; the rows
are distributed under the licence of those dictionaries (GNU GPL version 2 or later, GNU GPL version 3 or
later, or Creative Commons Attribution-ShareAlike 3.0, as listed below and in Debian's copyright file of each
package). The licence texts: https://www.gnu.org/licenses/ and https://creativecommons.org/licenses/by-sa/3.0/.

Dictionaries used:
"""

_B64 = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/"
_SENSE = re.compile(r"^\s*\d+\.\s*(.*)$")
_BRACKETED = re.compile(r"<[^>]*>|\[[^\]]*\]|\([^)]*\)|\{[^}]*\}|/[^/]*/")
_TRAILING_SENSE = re.compile(r"\s+\d+\.$")
_VERB = re.compile(r"<[^>]*\bv[tir]?\b[^>]*>|<adv>")


@dataclass(frozen=True, slots=True)
class TranslationRow:
    """A headword (folded as prompts are), the English word it means, that word's role (``material``,
    ``finish`` or ``colour``) and the FreeDict dictionaries that say so ("deu-eng nld-eng")."""

    word: str
    english: str
    role: str
    source: str


def _b64(text: str) -> int:
    n = 0
    for c in text:
        n = n * 64 + _B64.index(c)
    return n


def dictionary_senses(index: Path) -> Iterator[tuple[str, list[list[str]]]]:
    """(headword, senses) for each entry of a dictd dictionary but verbs': each sense the list of its English
    translations, brackets, pronunciations and part-of-speech tags removed; only an entry's first line of
    translations or its numbered senses (later lines are notes, examples and definitions in the source
    language)."""
    data = gzip.decompress(index.with_name(index.name.removesuffix(".index") + ".dict.dz").read_bytes())
    for line in index.read_text(encoding="utf-8").splitlines():
        parts = line.split("\t")
        if len(parts) < 3 or not parts[0].strip() or parts[0].startswith("00"):
            continue
        start, length = _b64(parts[1]), _b64(parts[2])
        header, *body = data[start : start + length].decode("utf-8", "replace").split("\n")
        if _VERB.search(header):
            continue
        first = [m.group(1) if (m := _SENSE.match(b)) else b for b in body[:1]]
        senses = first + [m.group(1) for b in body[1:] if (m := _SENSE.match(b)) and m.group(1).strip()]
        yield parts[0], [_translations(s) for s in senses]


def database_name(index: Path) -> str:
    """A dictd dictionary's own short description ("German - English Ding/FreeDict dictionary ver. 1.9-fd1")."""
    data = gzip.decompress(index.with_name(index.name.removesuffix(".index") + ".dict.dz").read_bytes())
    for line in index.read_text(encoding="utf-8").splitlines():
        parts = line.split("\t")
        if parts[0] == "00databaseshort" and len(parts) >= 3:
            start, length = _b64(parts[1]), _b64(parts[2])
            return data[start : start + length].decode("utf-8", "replace").strip()
    return index.name.removesuffix(".index")


def _translations(sense: str) -> list[str]:
    text = _TRAILING_SENSE.sub("", _BRACKETED.sub(" ", sense.replace("\u2010", "-")).strip())
    return [" ".join(tokens(t)) for t in re.split(r"[,;]", text) if tokens(t)]


def _english_words(wordnet: Path) -> set[str]:
    """Every WordNet 3.1 lemma (all parts of speech), spaces for underscores."""
    words: set[str] = set()
    for pos in ("noun", "verb", "adj", "adv"):
        for line in (wordnet / f"index.{pos}").read_text(encoding="utf-8").splitlines():
            if not line.startswith(" "):
                words.add(line.split(" ", 1)[0].replace("_", " "))
    return words


def _target(senses: list[list[str]], materials: frozenset[str], colours: frozenset[str]) -> tuple[str, str] | None:
    """What a headword means to us, with its role: the first sense whose first translation is a material name
    ("walnut tree" is walnut: a tree's name for its wood; "clear glass": finish or colour words before one),
    else the first of its :data:`LEADING_SENSES` senses whose first translation is a finish word or a colour name
    (further down a word's senses run to idioms: Hungarian "eg" is "to burn" first and "sky" ninth)."""
    firsts = [_named(s[0], materials) for s in senses if s]
    material = next((w for w in firsts if _is_material(w, materials, colours)), None)
    if material is not None:
        return material, "material"
    for role, known in (("finish", _is_finish), ("colour", colours.__contains__)):
        hit = next((w for w in firsts[:LEADING_SENSES] if known(w)), None)
        if hit is not None:
            return hit, role
    return None


def _named(words: str, materials: frozenset[str]) -> str:
    return words.removesuffix(" tree") if words.removesuffix(" tree") in materials else words


def _is_material(words: str, materials: frozenset[str], colours: frozenset[str]) -> bool:
    """A material name, or one led by finish and colour words ("clear glass", "white leather")."""
    *lead, last = words.split()
    return words in materials or (last in materials and all(_is_finish(w) or w in colours for w in lead))


def _inflected(word: str, english: set[str]) -> bool:
    """Whether ``word`` is an English lemma's plural, past participle or comparative ("planks", "rusted",
    "darker"): the forms a material's name and its adjectives take."""
    ends = (("ies", "y"), ("es", ""), ("s", ""), ("ed", ""), ("ed", "e"), ("er", ""), ("est", ""))
    return any(word.endswith(a) and word[: len(word) - len(a)] + b in english for a, b in ends)


def _is_finish(word: str) -> bool:
    return finish_for(word) is not None


def translation_rows(wordnet: Path, freedict: Path) -> list[TranslationRow]:
    """The rows of ``translations.tsv``: from every ``freedict-XXX-eng`` dictionary under ``freedict`` first,
    then, for words those lack, from the ``freedict-eng-XXX`` ones read backwards (the translations of an English
    material, finish or colour word's first senses: eng-spa "polished" -> "pulido")."""
    materials = lexicon().vocabulary(knowledge.material_nouns())
    colours = frozenset(knowledge.colors())
    known = _english_words(wordnet) | materials | colours | STOPWORDS
    known |= {w for name in materials | colours for w in name.split()}  # "terra" of terra cotta, "pur" of pur plastic

    def foreign(word: str) -> bool:
        short = bool(word) and word.count(" ") < MAX_WORDS
        return short and word not in known and not _is_finish(word) and not _inflected(word, known)

    into = _votes(
        (word, hit, pair)
        for pair, entries in _dictionaries(freedict, "freedict-*-eng.index", foreign)
        for word, senses in entries.items()
        if (hit := _target(senses, materials, colours))
    )
    back = _votes(
        (word, hit, pair)
        for pair, entries in _dictionaries(freedict, "freedict-eng-*.index", None)
        for head, senses in entries.items()
        if (hit := _target([[head]], materials, colours))
        for sense in senses
        for word in sense
        if foreign(word)
    )
    return [row for word, row in sorted({**back, **into}.items())]


def _dictionaries(
    freedict: Path, pattern: str, keep: Callable[[str], bool] | None
) -> Iterator[tuple[str, dict[str, list[list[str]]]]]:
    """(pair, headword -> its entries' senses in order) for each dictionary matching ``pattern``."""
    for index in sorted(freedict.glob(pattern)):
        entries: dict[str, list[list[str]]] = {}
        for head, senses in dictionary_senses(index):
            word = " ".join(tokens(head))
            if keep is None or keep(word):
                entries.setdefault(word, []).extend(senses)
        yield index.name.removeprefix("freedict-").removesuffix(".index"), entries


def _votes(hits: Iterable[tuple[str, tuple[str, str], str]]) -> dict[str, TranslationRow]:
    """One row per word: the meaning most dictionaries give it, a material before a finish or colour (none where
    two meanings of one role tie)."""
    found: dict[str, dict[tuple[str, str], set[str]]] = {}
    for word, hit, pair in hits:
        found.setdefault(word, {}).setdefault(hit, set()).add(pair)
    rows = {}
    for word, meanings in found.items():
        ranked = sorted(meanings.items(), key=lambda m: (-len(m[1]), m[0][1] != "material"))
        if len(ranked) > 1 and (len(ranked[1][1]), ranked[1][0][1]) == (len(ranked[0][1]), ranked[0][0][1]):
            continue  # the dictionaries disagree on what it means
        (english, role), pairs = ranked[0]
        rows[word] = TranslationRow(word, english, role, " ".join(sorted(pairs)))
    return rows


def main(argv: list[str]) -> int:
    if len(argv) != 2 or not (Path(argv[0]) / "index.noun").is_file():
        print("usage: python -m usd_text2mat.training.translations_build WORDNET_DICT FREEDICT_DIR")
        print("  WORDNET_DICT: a folder with index.noun; FREEDICT_DIR: a folder of freedict-*-eng.index/.dict.dz")
        return 2
    freedict = Path(argv[1])
    if not any(freedict.glob("freedict-*-eng.index")):
        print(f"no FreeDict dictionaries at {freedict}: expected freedict-XXX-eng.index and .dict.dz files there")
        return 2
    rows = translation_rows(Path(argv[0]), freedict)
    with OUT.open("w", encoding="utf-8", newline="") as fh:
        fh.write("# Words of other languages and the English word they mean (translations_build; see SOURCES.md)\n")
        w = csv.writer(fh, delimiter="\t", lineterminator="\n")
        w.writerow(["word", "english", "role", "source"])
        w.writerows([r.word, r.english, r.role, r.source] for r in rows)
    used = sorted({p for r in rows for p in r.source.split()})
    with LICENSE_OUT.open("w", encoding="utf-8") as fh:
        fh.write(LICENCE_HEAD)
        for pair in used:
            name = database_name(freedict / f"freedict-{pair}.index")
            fh.write(f"  {pair}: {name}; licence {LICENCES.get(pair, 'as stated by the dictionary')}\n")
    roles = Counter(r.role for r in rows)
    print(f"wrote {OUT}: {len(rows)} words ({', '.join(f'{n} {k}' for k, n in sorted(roles.items()))})")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
