"""The cache module: bounded tables, no WAL, a cross-process lock from a maintained library."""

from __future__ import annotations

import json
import os
import sqlite3
import subprocess
import sys
import threading
from pathlib import Path

import pytest

from usd_text2mat.core.cache import SqliteCache, locked


def test_tables_are_bounded_oldest_first(tmp_path: Path) -> None:
    c = SqliteCache(tmp_path / "t.sqlite", "t", "k", "v", "test cache")
    c.max_rows = 10
    for i in range(25):
        c.put_many([(f"key{i}", str(i))])
        (n,) = sqlite3.connect(str(tmp_path / "t.sqlite")).execute("SELECT count(*) FROM t").fetchone()
        assert n <= 10
    got = c.get_many([f"key{i}" for i in range(25)])
    # past 10 rows the oldest go until 9 remain: after 25 stores, the newest 9 or 10 are kept
    assert sorted(got, key=lambda k: int(k[3:])) == [f"key{i}" for i in range(25 - len(got), 25)]
    assert len(got) in (9, 10)


def test_the_bound_counts_rows_other_processes_stored(tmp_path: Path) -> None:
    """Each connection keeps a running total; when it passes the bound the table is counted, so rows another
    connection (process) stored meanwhile are pruned too."""
    a = SqliteCache(tmp_path / "t.sqlite", "t", "k", "v", "test cache")
    b = SqliteCache(tmp_path / "t.sqlite", "t", "k", "v", "test cache")
    a.max_rows = b.max_rows = 10
    for i in range(8):
        a.put_many([(f"a{i}", "x")])
        b.put_many([(f"b{i}", "x")])
    b.put_many([("b-last", "x"), ("b-last2", "x"), ("b-last3", "x")])  # b's total passes 10: it counts 19
    (n,) = sqlite3.connect(str(tmp_path / "t.sqlite")).execute("SELECT count(*) FROM t").fetchone()
    assert n == 9 and b.get_many(["b-last3"]) and not a.get_many(["a0"])


def test_rollback_journal_not_wal(tmp_path: Path) -> None:
    path = tmp_path / "t.sqlite"
    old = sqlite3.connect(str(path))
    old.execute("PRAGMA journal_mode=WAL")  # as an earlier version left it
    old.close()
    c = SqliteCache(path, "t", "k", "v", "test cache")
    c.put_many([("a", "1")])
    mode = sqlite3.connect(str(path)).execute("PRAGMA journal_mode").fetchone()[0]
    assert mode != "wal" and c.get_many(["a"]) == {"a": "1"}  # a rollback journal (per connection), not WAL


def test_lock_excludes_other_holders_and_is_released_after_use(tmp_path: Path, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    from filelock import FileLock, Timeout

    monkeypatch.setenv("USD_TEXT2MAT_CACHE", str(tmp_path))
    with locked("x"):
        with pytest.raises(Timeout):  # another holder of the same file (as another process would be) waits
            FileLock(str(tmp_path / "x.lock")).acquire(timeout=0)
    other = FileLock(str(tmp_path / "x.lock"))
    other.acquire(timeout=0)  # released: a second holder gets it at once
    other.release()


def _held_elsewhere(name: str) -> bool:
    """Whether another thread entering ``locked(name)`` is kept out while this one holds it."""
    entered = threading.Event()
    t = threading.Thread(target=lambda: _enter(name, entered))
    with locked(name):
        t.start()
        kept_out = not entered.wait(timeout=0.5)
    t.join(timeout=30)
    return kept_out and entered.is_set()


def _enter(name: str, entered: threading.Event) -> None:
    with locked(name):
        entered.set()


def test_unwritable_cache_folder_warns_once_and_keeps_state_in_memory(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from usd_text2mat.core import cache

    blocker = tmp_path / "not-a-folder"
    blocker.write_text("a file where the cache folder would go")
    monkeypatch.setenv("USD_TEXT2MAT_CACHE", str(blocker / "usd_text2mat"))
    cache._check_writable.cache_clear()
    with pytest.warns(UserWarning, match="not writable.*in memory") as seen:
        assert cache.writable_cache_dir() is None
        assert cache.writable_cache_dir() is None
    assert len(seen) == 1
    assert _held_elsewhere("x")  # an in-process lock still keeps other threads out ...
    assert sorted(p.name for p in tmp_path.iterdir()) == ["not-a-folder"]  # ... and nothing is on disk
    cache._check_writable.cache_clear()


@pytest.mark.slow
def test_cli_predicts_with_a_read_only_cache_and_writes_nothing(tmp_path: Path) -> None:
    """A render node whose home is read-only: the first run builds everything in memory, says so once."""
    blocker = tmp_path / "home-file"
    blocker.write_text("x")
    env = {**os.environ, "USD_TEXT2MAT_CACHE": str(blocker / "cache")}
    exe = Path(sys.executable).with_name("usd-text2mat")
    r = subprocess.run(
        [str(exe), "predict", "polished brass", "--json"], env=env, capture_output=True, text=True, timeout=300
    )
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)[0]["params"]["base_metalness"] > 0.9
    assert r.stderr.count("not writable") == 1 and r.stderr.startswith("Warning: cache folder"), r.stderr
    assert "UserWarning" not in r.stderr and "Traceback" not in r.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["home-file"]


def test_in_process_caches_are_bounded() -> None:
    """Issue 23: the embedding and query caches a long-running service fills keep at most MEMORY_ENTRIES
    entries, least recently used dropped first."""
    from usd_text2mat.core.cache import BoundedDict

    d: BoundedDict[str, int] = BoundedDict(3)
    for i, k in enumerate("abcd"):
        d[k] = i
    assert list(d) == ["b", "c", "d"] and "a" not in d
    assert d["b"] == 1  # used: now the most recent
    d["e"] = 4
    assert list(d) == ["d", "b", "e"] and len(d) == 3
