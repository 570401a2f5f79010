"""The knowledge base in Chroma: embedded store (rebuilt when corrupt) and a real Chroma server over HTTP."""

from __future__ import annotations

import json
import os
import shutil
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest

from usd_text2mat.cache import cache_dir
from usd_text2mat.cli import main
from usd_text2mat.encode import default_encoder

CHROMA = Path(sys.executable).parent / "chroma"


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@pytest.fixture(scope="module")
def chroma_server(tmp_path_factory: pytest.TempPathFactory):  # type: ignore[no-untyped-def]
    if not CHROMA.is_file():
        pytest.skip("the chroma CLI is not installed")
    port = _free_port()
    path = tmp_path_factory.mktemp("chroma-server")
    proc = subprocess.Popen(
        [str(CHROMA), "run", "--path", str(path), "--host", "127.0.0.1", "--port", str(port)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        env=dict(os.environ, ANONYMIZED_TELEMETRY="False"),
    )
    url = f"http://127.0.0.1:{port}"
    deadline = time.time() + 60
    while time.time() < deadline:
        try:
            with urllib.request.urlopen(f"{url}/api/v2/heartbeat", timeout=2):
                break
        except OSError:
            time.sleep(0.3)
    else:
        proc.kill()
        pytest.fail("chroma server did not start within 60 s")
    yield url
    proc.terminate()
    proc.wait(timeout=20)


@pytest.mark.parametrize("predictor", ["retrieval", "learned"])
def test_chroma_server_gives_the_same_answers(
    chroma_server: str, capsys: pytest.CaptureFixture[str], predictor: str
) -> None:
    prompts = ["polished brass", "frosted glass", "worn oak"]
    assert main(["predict", *prompts, "--json", "--predictor", predictor]) == 0
    local = json.loads(capsys.readouterr().out)
    assert main(["predict", *prompts, "--json", "--predictor", predictor, "--chroma-url", chroma_server]) == 0
    remote = json.loads(capsys.readouterr().out)
    for a, b in zip(local, remote, strict=True):
        assert a["name"] == b["name"]
        for k, v in a["params"].items():
            assert v == pytest.approx(b["params"][k], abs=1e-4), k


def test_unreachable_server_is_a_clear_error(capsys: pytest.CaptureFixture[str]) -> None:
    url = f"http://127.0.0.1:{_free_port()}"
    assert main(["predict", "brass", "--predictor", "retrieval", "--chroma-url", url]) == 4
    err = capsys.readouterr().err
    assert err.startswith("Error: Chroma server at") and err.count("\n") == 1
    assert main(["predict", "brass", "--chroma-url", "ftp://x"]) == 4


def test_corrupt_embedded_store_is_rebuilt_with_a_warning(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from usd_text2mat.vectordb import _chroma, _drop, open_db

    src = cache_dir()
    monkeypatch.setenv("USD_TEXT2MAT_CACHE", str(tmp_path))
    for f in src.glob("embeddings-*.sqlite"):  # reuse the embedding cache: the rebuild then costs seconds
        shutil.copy(f, tmp_path / f.name)
    enc = default_encoder()
    db = open_db(enc)
    root = Path(db.client.get_settings().persist_directory)
    del db
    _drop(root.parent / "nothing", _chroma())  # clear Chroma's client cache for this path
    for f in root.rglob("*.sqlite3"):
        f.write_bytes(b"this is not a database" * 100)
    with pytest.warns(UserWarning, match="rebuilding"):
        db = open_db(enc)
        hit = db.query("materials", enc.encode(["brass"]), k=1)[0][0]  # connects lazily: detects, rebuilds
    assert hit.document == "brass"


def _all_hits(db: object, enc: object) -> dict[str, list[list[tuple[str, float, dict[str, object]]]]]:
    from usd_text2mat.vectordb import COLLECTIONS

    z = enc.encode(["polished brass", "frosted glass", "water", "dark red", "worn oak"])  # type: ignore[attr-defined]
    return {
        c: [[(h.document, round(h.similarity, 5), h.metadata) for h in hs] for hs in db.query(c, z, k=6)]  # type: ignore[attr-defined]
        for c in COLLECTIONS
    }


def test_built_store_is_read_through_the_engine_with_the_public_clients_answers(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """A built store is queried through Chroma's Rust engine (no chromadb import); same hits as the client."""
    from usd_text2mat.vectordb import _EngineClient, open_db

    enc = default_encoder()
    open_db(enc).connected()  # built (or found) in the user cache
    monkeypatch.setenv("USD_TEXT2MAT_EMBED_CACHE", "0")
    fast = open_db(enc)
    assert isinstance(fast.connected().client, _EngineClient)
    monkeypatch.setenv("USD_TEXT2MAT_CHROMA_ENGINE", "0")
    slow = open_db(enc)
    assert not isinstance(slow.connected().client, _EngineClient)
    a, b = _all_hits(fast.connected(), enc), _all_hits(slow.connected(), enc)
    assert a == b
    for _ in range(3):  # indexes stay loadable across rounds (a too-small engine cache failed on round two)
        assert _all_hits(fast.connected(), enc) == a
    assert a["materials"][0][0][0] == "brass" and a["colors"][3][0][0] == "dark red"


@pytest.mark.parametrize(("noun", "engine"), [("plastic", False), ("zorbanite", True)])
def test_cold_new_prompt_does_not_import_chromadb(noun: str, engine: bool) -> None:
    """The CLI's cold path for a new prompt: encoder, plus Chroma's engine only when the noun is new
    (a known noun's lookups are cached); never chromadb's Python API (~1 s to import)."""
    default_encoder().encode(["probe"])
    main(["predict", "dull plastic"])  # the store exists
    code = (
        "import sys; from usd_text2mat.cli import main; "
        + f"rc = main(['predict', 'dull teal {noun}{time.time_ns() if engine else ''} x{time.time_ns()}']); "
        + "print(rc, 'chromadb' in sys.modules, 'chromadb_rust_bindings' in sys.modules)"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=dict(os.environ))
    assert r.returncode == 0, r.stderr[-2000:]
    assert r.stdout.splitlines()[-1] == f"0 False {engine}", r.stdout[-500:]


def test_engine_failure_mid_session_falls_back_to_the_public_client(monkeypatch: pytest.MonkeyPatch) -> None:
    import numpy as np

    from usd_text2mat import vectordb

    enc = default_encoder()
    db = vectordb.open_db(enc)
    assert isinstance(db.connected().client, vectordb._EngineClient)

    def broken(*args: object, **kwargs: object) -> None:
        raise vectordb.EngineError("Internal error: Nothing found on disk")

    monkeypatch.setattr(vectordb._EngineCollection, "query", broken)
    z = np.random.default_rng(time.time_ns()).standard_normal((1, enc.dim)).astype(np.float32)  # misses every cache
    z /= np.linalg.norm(z)
    with pytest.warns(UserWarning, match="using the chromadb client"):
        hits = db.query("ior", z, k=3)[0]
    assert not isinstance(db.connected().client, vectordb._EngineClient)
    monkeypatch.setenv("USD_TEXT2MAT_CHROMA_ENGINE", "0")
    assert hits == vectordb.open_db(enc).connected().query("ior", z, k=3)[0]


def test_known_nouns_are_answered_without_a_live_query(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The store's own vocabulary is pre-queried once (VOCAB_QUERIES), so both predictors answer a prompt
    with a known material noun from the query cache; a new noun still goes to Chroma."""
    from usd_text2mat import vectordb
    from usd_text2mat.learned import LearnedPredictor
    from usd_text2mat.predictors import RetrievalPredictor

    src = cache_dir()
    monkeypatch.setenv("USD_TEXT2MAT_CACHE", str(tmp_path))
    for f in src.glob("embeddings-*.sqlite"):
        shutil.copy(f, tmp_path / f.name)
    enc = default_encoder()
    db = vectordb.open_db(enc)
    db.connected()  # builds the store in tmp_path, then pre-queries its vocabulary
    live: list[str] = []
    real = vectordb.KnowledgeDB.query

    def counting(self: vectordb.KnowledgeDB, collection: str, embeddings: object, k: int = 5) -> object:
        live.append(collection)
        return real(self, collection, embeddings, k)  # type: ignore[arg-type]

    monkeypatch.setattr(vectordb.KnowledgeDB, "query", counting)
    for pred in (RetrievalPredictor(db=db), LearnedPredictor(db=db)):
        pred.predict(["scratched teal brass", "glossy walnut", "frosted glass"])
    assert live == []
    LearnedPredictor(db=db).predict([f"polished zorbanite{time.time_ns()}"])
    assert sorted(set(live)) == ["ior", "materials", "transparency"]
