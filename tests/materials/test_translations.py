"""The packaged translations table (materials/translations.py): words of other languages, each with its source."""

from __future__ import annotations

from usd_text2mat.materials import knowledge
from usd_text2mat.materials.lexicon import lexicon
from usd_text2mat.materials.translations import translations


def test_material_words_of_other_languages_mean_their_english_material() -> None:
    table = translations()
    assert (table["messing"].english, table["messing"].role) == ("brass", "material")
    assert table["acciaio"].english == "steel" and table["vetro"].english == "glass"
    assert table["blu"].role == "colour" and table["poliert"].role == "finish"
    assert table["messing"].source.startswith("FreeDict ") and "deu-eng" in table["messing"].dictionaries


def test_no_word_our_tables_know_is_translated() -> None:
    table = translations()
    vocab = lexicon().vocabulary(knowledge.material_nouns())
    assert not [w for w in table if w in vocab or w in knowledge.colors()]
    assert not {"glass", "steel", "or", "terra", "pur"} & set(table)  # English, or a word of a known name
    assert table.longest <= 3


def test_every_row_names_a_word_the_parser_knows() -> None:
    vocab = lexicon().vocabulary(knowledge.material_nouns())
    materials = [table_row for table_row in translations().values() if table_row.role == "material"]
    assert len(materials) > 5000
    assert all(r.english in vocab or r.english.split()[-1] in vocab for r in materials)
