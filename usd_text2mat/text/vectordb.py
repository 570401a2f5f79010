"""The knowledge base in Chroma: text -> value collections queried by embedding similarity.

Collections (all cosine space, embeddings passed explicitly so Chroma never loads its own model):

* ``materials`` - one document per material noun or alias; metadata ``entry`` indexes
  :func:`knowledge.index_entries`.
* ``colors`` - colour names; metadata ``r, g, b`` (linear Rec.709).
* ``ior`` - media and material nouns with a known IOR; metadata ``ior``.
* ``transparency`` - material nouns with their transmission weight; metadata ``transmission``.

By default the database is an embedded ``chromadb.PersistentClient`` under the user cache directory,
built on first use and rebuilt when the knowledge base or encoder changes (or the files are corrupt).
``USD_TEXT2MAT_CHROMA_URL`` / ``--chroma-url`` selects a Chroma server through its HTTP client instead.
"""

from __future__ import annotations

import hashlib
import json
import logging
import os
import shutil
import threading
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any
from urllib.parse import urlparse

import numpy as np

from ..core.cache import BoundedDict, SqliteCache, locked, writable_cache_dir
from ..core.errors import InputError, Text2MatError
from ..materials import knowledge
from .encode import Array, TextEncoder, encode_in_batches

__all__ = ["Hit", "KnowledgeDB", "memory_db", "open_db"]

log = logging.getLogger(__name__)
SCHEMA = 1
COLLECTIONS = ("materials", "colors", "ior", "transparency")


@dataclass(frozen=True, slots=True)
class Hit:
    """One nearest neighbour: the stored text, its cosine similarity and its metadata."""

    document: str
    similarity: float
    metadata: dict[str, Any]


def documents(
    entries: Sequence[knowledge.MaterialEntry] | None = None, exclude: frozenset[str] = frozenset()
) -> dict[str, tuple[list[str], list[dict[str, Any]]]]:
    """The documents of each collection: every entry's name and aliases, IOR and transparency by name, the
    IOR table, the colour names. With ``entries`` (evaluation): only theirs, and no IOR-table name that is
    another knowledge noun or holds a word of ``exclude``."""
    docs: dict[str, tuple[list[str], list[dict[str, Any]]]] = {c: ([], []) for c in COLLECTIONS}
    subset = entries is not None
    for i, e in enumerate(knowledge.index_entries() if entries is None else entries):
        for text in (e.name, *e.aliases):
            docs["materials"][0].append(text)
            docs["materials"][1].append({"entry": i, "name": e.name})
        docs["ior"][0].append(e.name)
        docs["ior"][1].append({"ior": e.params.specular_ior})
        docs["transparency"][0].append(e.name)
        docs["transparency"][1].append({"transmission": e.params.transmission_weight})
    names = {e.name for e in entries} if entries is not None else set()
    for name, ior in knowledge.ior_table().items():
        if subset and (name in knowledge.noun_names() and name not in names or set(name.split()) & exclude):
            continue  # a held-out material must not leak in through the IOR table
        docs["ior"][0].append(name)
        docs["ior"][1].append({"ior": ior})
    for name, (r, g, b) in knowledge.colors().items():
        docs["colors"][0].append(name)
        docs["colors"][1].append({"r": r, "g": g, "b": b})
    return docs


def content_hash(encoder_name: str) -> str:
    h = hashlib.sha256(f"schema={SCHEMA};encoder={encoder_name}".encode())
    for name in ("materials.json", "colors.tsv", "ior.tsv"):
        h.update(knowledge.data_path(name).read_bytes())
    return h.hexdigest()[:16]


class KnowledgeDB:
    """Query access to the knowledge collections, whichever Chroma client holds them."""

    def __init__(self, client: Any, prefix: str, encoder: TextEncoder) -> None:
        self.client = client
        self.prefix = prefix
        self.encoder = encoder
        self._cols = {c: client.get_collection(f"{prefix}{c}") for c in COLLECTIONS}

    def query(self, collection: str, embeddings: Array, k: int = 5) -> list[list[Hit]]:
        """k nearest documents for each embedding row, most similar first."""
        if collection not in self._cols:
            raise InputError(f"unknown knowledge collection {collection!r}; expected one of {list(COLLECTIONS)}")
        if len(embeddings) == 0:
            return []
        res = self._cols[collection].query(
            query_embeddings=np.asarray(embeddings, np.float32),
            n_results=k,
            include=["documents", "distances", "metadatas"],
        )
        out: list[list[Hit]] = []
        for docs, dists, metas in zip(res["documents"], res["distances"], res["metadatas"], strict=True):
            out.append([Hit(d, 1.0 - float(x), dict(m)) for d, x, m in zip(docs, dists, metas, strict=True)])
        return out


#: The (collection, k) lookups the predictors make per noun (retrieval: materials k=3; learned: k=4 in
#: three collections), answered ahead for the knowledge base's own vocabulary; tests/text/test_vectordb.py checks
#: that a prompt with a known noun then makes no live query.
VOCAB_QUERIES = (("materials", 3), ("materials", 4), ("transparency", 4), ("ior", 4))
_VOCAB_MARK = "vocabulary-prequeried"


def _dump(hits: Sequence[Hit]) -> str:
    return json.dumps([[h.document, h.similarity, h.metadata] for h in hits])


class CachedKnowledgeDB(KnowledgeDB):
    """A :class:`KnowledgeDB` that connects to Chroma on the first query it cannot answer from its cache.

    Results of real Chroma queries are kept in memory and, for the embedded store, persisted in SQLite next
    to it, keyed by the store's content tag, the collection, ``k`` and the exact query embedding; so a prompt
    seen before is answered without opening the store (the CLI's cold start). The first query of any
    embedding goes to Chroma, except for the knowledge base's own nouns, pre-queried in batches when the
    embedded store is first opened (:data:`VOCAB_QUERIES`), and persisted with the rest. Only chromadb's public
    clients are used (``PersistentClient``, ``HttpClient``, ``EphemeralClient``).
    """

    def __init__(self, connect: Callable[[], KnowledgeDB], encoder: TextEncoder, cache_file: Path | None) -> None:
        """``connect()`` opens the database."""
        self._connect = connect
        self._db: KnowledgeDB | None = None
        self.encoder = encoder
        self.prefix = ""
        self._mem: BoundedDict[str, list[Hit]] = BoundedDict()
        self._disk = SqliteCache(cache_file, "q", "key", "hits", "query cache") if cache_file else None
        self._lock = threading.Lock()

    @property
    def client(self) -> Any:  # type: ignore[override]
        return self.connected().client

    def connected(self) -> KnowledgeDB:
        with self._lock:
            if self._db is None:
                self._db = self._connect()
                self._prequery_vocabulary(self._db)
            return self._db

    def _prequery_vocabulary(self, db: KnowledgeDB) -> None:
        """Once per store: Chroma's answers for every material name and alias, in a few batched queries.

        A prompt whose noun the knowledge base knows then needs no live query (one costs about 1 ms, a
        batched row about 0.2 ms). Only for the embedded store, whose contents are fixed by its tag."""
        if self._disk is None or self._disk.get_many([_VOCAB_MARK]):
            return
        texts = list(dict.fromkeys(documents()["materials"][0]))
        emb = np.asarray(self.encoder.encode(texts), np.float32)
        for collection, k in VOCAB_QUERIES:
            got = db.query(collection, emb, k)
            items = [(self._key(collection, k, row), _dump(hs)) for row, hs in zip(emb, got, strict=True)]
            self._disk.put_many(items)
        self._disk.put_many([(_VOCAB_MARK, "1")])

    @staticmethod
    def _key(collection: str, k: int, row: Array) -> str:
        return hashlib.sha1(f"{collection}|{k}|".encode() + row.tobytes()).hexdigest()

    def prefetch(self) -> None:
        """Connect in a background thread (a cold CLI loads the text encoder meanwhile)."""
        if self._db is None and not self._lock.locked():
            threading.Thread(target=self._connect_quietly, name="connect-chroma", daemon=True).start()

    def _connect_quietly(self) -> None:
        try:
            self.connected()
        except Exception:  # noqa: BLE001 - the foreground query connects again and reports the error
            pass

    def query(self, collection: str, embeddings: Array, k: int = 5) -> list[list[Hit]]:
        if collection not in COLLECTIONS:
            raise InputError(f"unknown knowledge collection {collection!r}; expected one of {list(COLLECTIONS)}")
        emb = np.asarray(embeddings, np.float32)
        keys = [self._key(collection, k, row) for row in emb]
        # this call's answers are kept here: the bounded memory cache may drop some of a huge batch meanwhile
        got = {key: self._mem[key] for key in dict.fromkeys(keys) if key in self._mem}
        missing = [key for key in dict.fromkeys(keys) if key not in got]
        if missing and self._disk is not None:
            for key, text in self._disk.get_many(missing).items():
                self._mem[key] = got[key] = [Hit(d, float(sim), m) for d, sim, m in json.loads(text)]
        todo = [i for i, key in enumerate(keys) if key not in got]
        if todo:
            first: dict[str, int] = {}
            for i in todo:
                first.setdefault(keys[i], i)
            rows = list(first.values())
            answers = self.connected().query(collection, emb[rows], k)
            new = {keys[i]: hits for i, hits in zip(rows, answers, strict=True)}
            self._mem.update(new)
            got.update(new)
            if self._disk is not None:
                self._disk.put_many([(key, _dump(hs)) for key, hs in new.items()])
        return [got[key] for key in keys]


def _fill(
    client: Any,
    prefix: str,
    encoder: TextEncoder,
    progress: bool,
    entries: Sequence[knowledge.MaterialEntry] | None = None,
    exclude: frozenset[str] = frozenset(),
) -> None:
    docs = documents(entries, exclude)
    for name in COLLECTIONS:
        full = f"{prefix}{name}"
        try:
            client.delete_collection(full)
        except Exception:  # noqa: BLE001 - chroma raises different types for "does not exist" across versions
            pass
        col = client.create_collection(full, embedding_function=None, configuration={"hnsw": {"space": "cosine"}})
        texts, metas = docs[name]
        embs = encode_in_batches(encoder, texts, f"embedding {name}", progress)
        step = 2000
        for s in range(0, len(texts), step):
            col.add(
                ids=[f"{name}-{i}" for i in range(s, min(s + step, len(texts)))],
                embeddings=embs[s : s + step],
                documents=texts[s : s + step],
                metadatas=metas[s : s + step],
            )


def _chroma() -> Any:
    # Telemetry is off through each client's Settings (anonymized_telemetry=False); no environment writes.
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        import chromadb

    return chromadb


def _settings() -> Any:
    from chromadb.config import Settings

    return Settings(anonymized_telemetry=False, allow_reset=True)


def _probe(db: KnowledgeDB) -> None:
    """One query, so an unreadable store fails here (where it can be rebuilt) rather than mid-prediction."""
    probe = np.zeros((1, db.encoder.dim), np.float32)
    probe[0, 0] = 1.0
    db.query("materials", probe, k=1)


def open_db(encoder: TextEncoder, chroma_url: str | None = None, progress: bool | None = None) -> KnowledgeDB:
    """The knowledge collections for ``encoder``: connects (building on first use) at the first uncached query.

    See :class:`CachedKnowledgeDB`; the server path caches in memory only (the server's content may change).

    Args:
        encoder: the text encoder whose embeddings the collections hold.
        chroma_url: ``http://host:port`` of a Chroma server; default ``$USD_TEXT2MAT_CHROMA_URL`` or,
            when unset, the embedded persistent database in the user cache directory.
        progress: show a progress bar while building (default: when stderr is a terminal).
    """
    if progress is None:  # a progress bar while building the store, when someone is watching
        import sys

        progress = sys.stderr.isatty()
    # (the runtime too: the query cache is keyed by exact embedding bytes, which differ in the last bits
    # between graph versions)
    tag = content_hash(f"{encoder.name}|{getattr(encoder, 'runtime', '')}")
    chroma_url = chroma_url or os.environ.get("USD_TEXT2MAT_CHROMA_URL") or None
    if chroma_url:
        u = urlparse(chroma_url)
        if u.scheme not in {"http", "https"} or not u.hostname:
            raise InputError(f"--chroma-url: expected http://HOST:PORT, got {chroma_url!r}")
        return CachedKnowledgeDB(lambda: _connect(encoder, chroma_url, progress, tag), encoder, None)
    base = writable_cache_dir()
    return CachedKnowledgeDB(
        lambda: _connect(encoder, None, progress, tag), encoder, base / f"queries-{tag}.sqlite" if base else None
    )


def _connect(encoder: TextEncoder, chroma_url: str | None, progress: bool, tag: str) -> KnowledgeDB:
    if chroma_url:
        chromadb = _chroma()
        settings = _settings()
        u = urlparse(chroma_url)
        try:
            client = chromadb.HttpClient(
                host=u.hostname,
                port=u.port or (443 if u.scheme == "https" else 8000),
                ssl=u.scheme == "https",
                settings=settings,
            )
            prefix = f"t2m-{tag}-"
            have = {c.name if hasattr(c, "name") else str(c) for c in client.list_collections()}
            if not all(f"{prefix}{c}" in have for c in COLLECTIONS):
                _fill(client, prefix, encoder, progress)
            return KnowledgeDB(client, prefix, encoder)
        except Text2MatError:
            raise
        except Exception as e:  # noqa: BLE001 - network / server errors of many kinds
            raise InputError(f"Chroma server at {chroma_url}: {type(e).__name__}: {e}") from e

    base = writable_cache_dir()
    if base is None:  # (warned): the whole knowledge base in an in-memory store, built for this process
        return memory_db(encoder, None, progress=progress)
    root = base / f"chroma-{tag}"
    manifest = root / "usd_text2mat.json"
    with locked(f"chroma-{tag}"):
        chromadb = _chroma()
        settings = _settings()
        for attempt in (1, 2):
            try:
                if not manifest.is_file():
                    if root.exists():
                        shutil.rmtree(root)
                    client = chromadb.PersistentClient(path=str(root), settings=settings)
                    _fill(client, "", encoder, progress)
                    manifest.write_text(json.dumps({"content": tag, "encoder": encoder.name}))
                else:
                    client = chromadb.PersistentClient(path=str(root), settings=settings)
                db = KnowledgeDB(client, "", encoder)
                _probe(db)
                return db
            except Text2MatError:
                raise
            except Exception as e:  # noqa: BLE001 - a corrupt sqlite/HNSW store fails in many ways
                if attempt == 2:
                    raise InputError(f"knowledge database at {root} could not be built: {e}") from e
                warnings.warn(f"knowledge database at {root} is unreadable ({e}); rebuilding it", stacklevel=2)
                _drop(root, chromadb)
    raise AssertionError("unreachable")


def memory_db(
    encoder: TextEncoder,
    entries: Sequence[knowledge.MaterialEntry] | None,
    exclude: frozenset[str] = frozenset(),
    progress: bool = False,
) -> KnowledgeDB:
    """An in-memory Chroma database holding only ``entries`` (evaluation on held-out materials); IOR-table
    names holding a word of ``exclude`` are left out too (see :func:`documents`).

    Metadata ``entry`` then indexes ``entries``, not :func:`knowledge.index_entries`. ``entries=None``: the
    whole knowledge base, as the persistent store holds it (used when the cache folder is not writable).
    """
    chromadb = _chroma()
    client = chromadb.EphemeralClient(settings=_settings())
    listed = entries if entries is not None else knowledge.index_entries()
    key = "|".join(f"{e.name}:{','.join(e.aliases)}" for e in listed) + "|" + ",".join(sorted(exclude))
    key += "|all" if entries is None else ""
    prefix = "mem-" + hashlib.sha256(key.encode()).hexdigest()[:10] + "-"
    _fill(client, prefix, encoder, progress, entries, exclude)
    return KnowledgeDB(client, prefix, encoder)


def _drop(root: Path, chromadb: Any) -> None:
    try:
        chromadb.api.client.SharedSystemClient.clear_system_cache()
    except Exception:  # noqa: BLE001
        pass
    shutil.rmtree(root, ignore_errors=True)
