"""The translations build (training/translations_build.py) on small dictd dictionaries written here."""

from __future__ import annotations

import gzip
from pathlib import Path

from usd_text2mat.training import translations_build
from usd_text2mat.training.translations_build import dictionary_senses, translation_rows

_B64 = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/"


def _b64(n: int) -> str:
    out = ""
    while True:
        out = _B64[n % 64] + out
        n //= 64
        if not n:
            return out


def _dictionary(folder: Path, pair: str, entries: list[tuple[str, str]]) -> Path:
    """A dictd dictionary (``freedict-PAIR.index`` + ``.dict.dz``) of (headword, entry text)."""
    data, index = b"", []
    for head, text in [("00databaseshort", f"{pair} test dictionary ver. 1\n"), *entries]:
        raw = text.encode("utf-8")
        index.append(f"{head}\t{_b64(len(data))}\t{_b64(len(raw))}")
        data += raw
    (folder / f"freedict-{pair}.dict.dz").write_bytes(gzip.compress(data))
    path = folder / f"freedict-{pair}.index"
    path.write_text("\n".join(index) + "\n", encoding="utf-8")
    return path


def _wordnet(folder: Path, words: list[str]) -> Path:
    wn = folder / "wn"
    wn.mkdir()
    for pos in ("noun", "verb", "adj", "adv"):
        (wn / f"index.{pos}").write_text("  header line\n" + "".join(f"{w} n 1 0 1 0 00000000\n" for w in words))
    return wn


def test_only_an_entrys_first_line_or_numbered_senses_are_translations(tmp_path: Path) -> None:
    index = _dictionary(
        tmp_path,
        "nld-eng",
        [
            ("koper", "koper /kopər/\n1. buyer, client\n2. copper\n"),
            ("złoto", "złoto /ˈzwɔtɔ/ <n>\ngold 2.\n(chemia) pierwiastek chemiczny\n 3.\nstop\n"),
            ("lopen", "lopen /lopə(n)/ <v>\nto walk\n"),
        ],
    )
    senses = dict(dictionary_senses(index))
    assert senses["koper"] == [["buyer", "client"], ["copper"]]
    assert senses["złoto"] == [["gold"]]  # the next sense's number and the definitions below are no translation
    assert "lopen" not in senses  # verbs are left out


def test_rows_keep_foreign_words_that_name_what_we_know_and_nothing_english(tmp_path: Path) -> None:
    _dictionary(
        tmp_path,
        "deu-eng",
        [
            ("Messing", "Messing /mˈɛsɪŋ/ <neut, n, sg>\nbrass <n>\n"),
            ("Nussbaum", "Nussbaum <masc>\nwalnut tree <n>\n"),
            ("Klarglas", "Klarglas <neut>\nclear glass <n>\n"),
            ("Glas", "Glas <neut>\nglass <n>\n"),  # an English word in another language: never translated
            ("Tisch", "Tisch <masc>\ntable <n>\n"),  # no material, finish or colour
            ("poliert", "poliert\nfurbished\n"),
            ("poliert", "poliert\npolished\n"),
            ("Blech", "Blech\nsheet metal\n"),
        ],
    )
    _dictionary(tmp_path, "dan-eng", [("blech", "blech\ncopper\n")])  # two dictionaries disagree on blech
    rows = {r.word: r for r in translation_rows(_wordnet(tmp_path, ["glas", "tisch_top"]), tmp_path)}
    assert (rows["messing"].english, rows["messing"].role, rows["messing"].source) == ("brass", "material", "deu-eng")
    assert rows["nussbaum"].english == "walnut"  # a tree's name for its wood
    assert rows["klarglas"].english == "clear glass"
    assert (rows["poliert"].english, rows["poliert"].role) == ("polished", "finish")
    assert "glas" not in rows and "tisch" not in rows and "blech" not in rows


def test_the_command_writes_the_table_and_its_licence(tmp_path: Path, monkeypatch) -> None:  # noqa: ANN001
    _dictionary(tmp_path, "ita-eng", [("acciaio", "acciaio\nsteel\n")])
    out, licence = tmp_path / "translations.tsv", tmp_path / "freedict.txt"
    monkeypatch.setattr(translations_build, "OUT", out)
    monkeypatch.setattr(translations_build, "LICENSE_OUT", licence)
    assert translations_build.main([str(_wordnet(tmp_path, ["steel"])), str(tmp_path)]) == 0
    rows = out.read_text(encoding="utf-8").splitlines()[1:]
    assert rows == ["word\tenglish\trole\tsource", "acciaio\tsteel\tmaterial\tita-eng"]
    assert "ita-eng: ita-eng test dictionary ver. 1; licence GPL-2+" in licence.read_text(encoding="utf-8")
    assert translations_build.main([str(tmp_path), str(tmp_path)]) == 2  # no WordNet there
