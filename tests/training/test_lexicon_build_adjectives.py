"""Material adjectives from WordNet (training/lexicon_build/adjectives.py): an adjective whose first sense is
made of a knowledge-base material names that material."""

from __future__ import annotations

from pathlib import Path

from usd_text2mat.materials.lexicon import lexicon
from usd_text2mat.predictors.prompt import parse_prompt
from usd_text2mat.training.lexicon_build.adjectives import material_adjectives

# three adjectives in WordNet's file layout: a material first sense, a material second sense, no material
INDEX = """  1 license line
wooden a 2 2 & + 2 1 00000001 00000002
ashen a 2 1 & 2 1 00000003 00000004
quick a 1 1 & 1 0 00000005
"""
DATA = """  1 license line
00000001 00 s 01 wooden 0 000 | made or consisting of (entirely or in part) or employing wood; "a wooden box"
00000002 00 s 01 wooden 0 000 | lacking ease or grace; "a wooden smile"
00000003 00 s 01 ashen 0 000 | anemic looking from illness or emotion
00000004 00 s 01 ashen 0 000 | made of wood of the ash tree
00000005 00 a 01 quick 0 000 | accomplished rapidly
"""


def test_only_a_first_sense_made_of_a_material_names_it(tmp_path: Path) -> None:
    (tmp_path / "index.adj").write_text(INDEX, encoding="latin-1")
    (tmp_path / "data.adj").write_text(DATA, encoding="latin-1")
    got = material_adjectives(tmp_path, {"wood": "wood", "ash": "ash"}, taken=set())
    assert [(e.name, e.material) for e in got] == [("wooden", "wood")]
    assert "made or consisting of" in got[0].source
    assert material_adjectives(tmp_path, {"wood": "wood"}, taken={"wooden"}) == []  # a word taken already


def test_the_shipped_lexicon_reads_wooden_as_wood() -> None:
    entry = lexicon().entries["wooden"]
    assert entry.material == "wood" and entry.source.startswith("WordNet 3.1 adjective")
    assert parse_prompt("wooden train track").noun == "wood"
