"""The cache module: bounded tables, no WAL, a cross-process lock from a maintained library."""

from __future__ import annotations

import sqlite3
from pathlib import Path

from usd_text2mat.cache import SqliteCache, locked


def test_tables_are_bounded_oldest_first(tmp_path: Path) -> None:
    c = SqliteCache(tmp_path / "t.sqlite", "t", "k", "v", "test cache")
    c.max_rows = 10
    for i in range(25):
        c.put_many([(f"key{i}", str(i))])
    got = c.get_many([f"key{i}" for i in range(25)])
    assert sorted(got, key=lambda k: int(k[3:])) == [f"key{i}" for i in range(15, 25)]


def test_rollback_journal_not_wal(tmp_path: Path) -> None:
    path = tmp_path / "t.sqlite"
    old = sqlite3.connect(str(path))
    old.execute("PRAGMA journal_mode=WAL")  # as an earlier version left it
    old.close()
    c = SqliteCache(path, "t", "k", "v", "test cache")
    c.put_many([("a", "1")])
    mode = sqlite3.connect(str(path)).execute("PRAGMA journal_mode").fetchone()[0]
    assert mode == "delete" and c.get_many(["a"]) == {"a": "1"}


def test_lock_is_released_after_use(tmp_path: Path, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    monkeypatch.setenv("USD_TEXT2MAT_CACHE", str(tmp_path))
    with locked("x"):
        pass
    with locked("x"):  # released: a second holder gets it
        assert (tmp_path / "x.lock").exists()
