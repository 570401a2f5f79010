"""A packaged TSV table keyed by its first column, each row parsed only when it is looked up: a prompt looks up a
few words of tables of ~14,000 objects and ~20,000 translations (:mod:`.objects`, :mod:`.translations`)."""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping
from typing import Generic, TypeVar

__all__ = ["RowTable"]

T = TypeVar("T")


class RowTable(Mapping[str, T], Generic[T]):
    """``lines`` (data rows, tab-separated) by their first field; ``parse`` makes a row's record on lookup."""

    def __init__(self, lines: list[str], parse: Callable[[str], T]) -> None:
        self._rows = {ln.split("\t", 1)[0]: ln for ln in lines}
        self._parse = parse

    def __getitem__(self, key: str) -> T:
        return self._parse(self._rows[key])

    def __iter__(self) -> Iterator[str]:
        return iter(self._rows)

    def __len__(self) -> int:
        return len(self._rows)
