"""Where the tool keeps rebuildable state (Chroma database, embedding and query caches, ONNX graph), and a
cross-process lock.

Location: ``$USD_TEXT2MAT_CACHE``, else ``$XDG_CACHE_HOME/usd_text2mat``, else ``~/.cache/usd_text2mat``.
When that folder cannot be created or written (a read-only home, a locked-down render node), everything is
kept in memory for the process instead, with one warning: :func:`writable_cache_dir` is then ``None``.
Locks are ``filelock`` locks (Linux, macOS, Windows). The SQLite tables use a rollback journal (``PERSIST``),
not WAL (WAL needs shared memory, which network home folders do not provide), and hold at most
:data:`MAX_ROWS` rows each: the oldest are dropped first.
"""

from __future__ import annotations

import contextlib
import functools
import os
import tempfile
import threading
import warnings
from collections import OrderedDict
from collections.abc import Iterator, MutableMapping, Sequence
from pathlib import Path
from typing import Any, TypeVar

__all__ = ["MEMORY_ENTRIES", "BoundedDict", "SqliteCache", "cache_dir", "locked", "writable_cache_dir"]


def cache_dir() -> Path:
    """``$USD_TEXT2MAT_CACHE``, else ``$XDG_CACHE_HOME/usd_text2mat``, else ``~/.cache/usd_text2mat``
    (not created: see :func:`writable_cache_dir`)."""
    env = os.environ.get("USD_TEXT2MAT_CACHE")
    if env:
        return Path(env)
    xdg = os.environ.get("XDG_CACHE_HOME")
    return (Path(xdg) if xdg else Path.home() / ".cache") / "usd_text2mat"


def writable_cache_dir() -> Path | None:
    """The cache folder, created if needed, or ``None`` (one warning per folder and process) when it cannot be
    created or written: callers then keep their state in memory."""
    return _check_writable(cache_dir())


@functools.lru_cache(maxsize=16)
def _check_writable(base: Path) -> Path | None:
    try:
        base.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(prefix=".write-test-", dir=base)
        os.close(fd)
        os.unlink(probe)
        return base
    except OSError as e:
        warnings.warn(
            f"cache folder {base} is not writable ({e.strerror or e}); keeping caches in memory for this process"
            + " (set USD_TEXT2MAT_CACHE to a writable folder to keep them between runs)",
            stacklevel=3,
        )
        return None


#: Rows kept per cache table (embeddings are ~1.5 KB each as JSON; query results ~0.5 KB).
MAX_ROWS = 200_000


_MEMORY_LOCKS: dict[str, threading.Lock] = {}


@contextlib.contextmanager
def locked(name: str) -> Iterator[None]:
    """Hold an exclusive lock ``<cache>/<name>.lock`` across processes (``filelock``: any OS); a lock within
    this process only when the cache folder is not writable (nothing is shared on disk then)."""
    base = writable_cache_dir()
    if base is None:
        with _MEMORY_LOCKS.setdefault(name, threading.Lock()):
            yield
        return
    from filelock import FileLock

    with FileLock(str(base / f"{name}.lock")):
        yield


class SqliteCache:
    """A rebuildable key -> value table in one SQLite file (safe across threads and processes), at most
    :data:`MAX_ROWS` rows (past it, the oldest go until 90 % remain).

    Opened on first use. A corrupt file is replaced once, with a warning; if that fails too, or the file
    breaks later, the cache turns itself off for the process (lookups miss, stores do nothing).
    """

    def __init__(self, path: Path, table: str, key: str, value: str, what: str) -> None:
        self.path: Path | None = path
        self._sql = (table, key, value)
        self._what = what
        self._conn: Any = None
        self._lock = threading.Lock()
        self.max_rows = MAX_ROWS
        self._rows: int | None = None  # rows in the table as this connection counts them (see put_many)

    def _connection(self) -> Any:
        if self.path is None or self._conn is not None:
            return self._conn
        import sqlite3

        table, key, value = self._sql
        for attempt in (1, 2):
            try:
                conn = sqlite3.connect(str(self.path), timeout=30, check_same_thread=False)
                # A rollback journal kept between commits (no file created and deleted per store; turns a WAL
                # file of an earlier version back), and no fsync: a rebuildable cache that replaces itself
                # when damaged (each fsync cost ~0.9 ms per new prompt here).
                conn.execute("PRAGMA journal_mode=PERSIST")
                conn.execute("PRAGMA synchronous=OFF")
                conn.execute(f"CREATE TABLE IF NOT EXISTS {table} ({key} TEXT PRIMARY KEY, {value} NOT NULL)")
                conn.execute(f"SELECT count(*) FROM {table} LIMIT 1").fetchone()
                self._conn = conn
                return conn
            except sqlite3.DatabaseError as e:
                if attempt == 2:
                    warnings.warn(f"{self._what} {self.path} unusable ({e}); not persisting", stacklevel=3)
                    self.path = None
                    return None
                warnings.warn(f"{self._what} {self.path} is corrupt ({e}); rebuilding it", stacklevel=3)
                for suffix in ("", "-wal", "-shm"):
                    Path(str(self.path) + suffix).unlink(missing_ok=True)
        return None

    def get_many(self, keys: Sequence[str]) -> dict[str, Any]:
        """The stored values of those ``keys`` that are present."""
        import sqlite3

        table, key, value = self._sql
        out: dict[str, Any] = {}
        with self._lock:
            conn = self._connection() if keys else None
            if conn is None:
                return out
            try:
                for s in range(0, len(keys), 500):
                    chunk = list(keys[s : s + 500])
                    marks = ",".join("?" * len(chunk))
                    out.update(conn.execute(f"SELECT {key}, {value} FROM {table} WHERE {key} IN ({marks})", chunk))
            except sqlite3.DatabaseError:
                self.path, self._conn = None, None
        return out

    def put_many(self, items: Sequence[tuple[str, Any]]) -> None:
        """Store (key, value) pairs, replacing existing keys."""
        import sqlite3

        table, key, value = self._sql
        with self._lock:
            conn = self._connection() if items else None
            if conn is None:
                return
            try:
                with conn:
                    if self._rows is None:
                        (self._rows,) = conn.execute(f"SELECT count(*) FROM {table}").fetchone()
                    conn.executemany(f"INSERT OR REPLACE INTO {table} ({key}, {value}) VALUES (?, ?)", items)
                    # Counted only when this connection's running total passes the limit (a count scans the
                    # table: milliseconds per store at 80,000 rows, docs/benchmarks.md), then pruned to 90 %.
                    self._rows += len(items)
                    if self._rows > self.max_rows:
                        (n,) = conn.execute(f"SELECT count(*) FROM {table}").fetchone()
                        if n > self.max_rows:  # (else: replaced keys made the running total overshoot)
                            keep = self.max_rows - self.max_rows // 10
                            conn.execute(
                                f"DELETE FROM {table} WHERE rowid IN"
                                + f" (SELECT rowid FROM {table} ORDER BY rowid LIMIT ?)",
                                (n - keep,),
                            )
                            n = keep
                        self._rows = n
            except sqlite3.DatabaseError:
                self.path, self._conn = None, None


K = TypeVar("K")
V = TypeVar("V")

#: Entries each in-process cache keeps (embeddings ~1.5 KB each, query answers ~1 KB): a long-running service
#: keeps its memory flat, and the persisted SQLite caches hold the rest.
MEMORY_ENTRIES = 20_000


class BoundedDict(MutableMapping[K, V]):
    """A dict that keeps the ``maxsize`` most recently used entries (least recently used dropped first)."""

    def __init__(self, maxsize: int = MEMORY_ENTRIES) -> None:
        self.maxsize = maxsize
        self._d: OrderedDict[K, V] = OrderedDict()

    def __getitem__(self, key: K) -> V:
        value = self._d[key]
        self._d.move_to_end(key)
        return value

    def __setitem__(self, key: K, value: V) -> None:
        self._d[key] = value
        self._d.move_to_end(key)
        while len(self._d) > self.maxsize:
            self._d.popitem(last=False)

    def __delitem__(self, key: K) -> None:
        del self._d[key]

    def __contains__(self, key: object) -> bool:
        return key in self._d

    def __iter__(self) -> Iterator[K]:
        return iter(self._d)

    def __len__(self) -> int:
        return len(self._d)
