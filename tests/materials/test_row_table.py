"""A TSV table keyed by its first column (materials/row_table.py): rows parsed on lookup."""

from __future__ import annotations

import pytest

from usd_text2mat.materials.row_table import RowTable


def test_rows_are_keyed_by_their_first_field_and_parsed_when_looked_up() -> None:
    parsed: list[str] = []

    def parse(line: str) -> tuple[str, ...]:
        parsed.append(line)
        return tuple(line.split("\t"))

    table = RowTable(["oak\twood", "brass\tmetal"], parse)
    assert list(table) == ["oak", "brass"] and len(table) == 2 and not parsed
    assert table["brass"] == ("brass", "metal") and parsed == ["brass\tmetal"]
    assert table.get("steel") is None
    with pytest.raises(KeyError):
        table["steel"]
