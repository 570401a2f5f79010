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

from usd_text2mat.app.cli import main
from usd_text2mat.core.cache import cache_dir
from usd_text2mat.text.encode import default_encoder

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
    from usd_text2mat.text.vectordb import _chroma, _drop, open_db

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


def _letters() -> str:
    """A fresh made-up word (letters only: a token with a digit is a grade or quantity, neutral to the parser)."""
    return "".join(chr(ord("a") + int(d)) for d in str(time.time_ns()))


def _all_hits(db: object, enc: object) -> dict[str, list[list[tuple[str, float, dict[str, object]]]]]:
    from usd_text2mat.text.vectordb import COLLECTIONS

    z = enc.encode(["polished brass", "frosted glass", "water", "dark red", "worn oak"])  # type: ignore[attr-defined]
    return {
        c: [[(h.document, round(h.similarity, 5), h.metadata) for h in hs] for hs in db.query(c, z, k=6)]  # type: ignore[attr-defined]
        for c in COLLECTIONS
    }


def test_store_answers_are_stable_across_rounds_and_reopens() -> None:
    """The embedded store is read through chromadb's public PersistentClient; reopening gives the same hits."""
    from usd_text2mat.text.vectordb import open_db

    enc = default_encoder()
    first = open_db(enc).connected()
    a = _all_hits(first, enc)
    for _ in range(3):
        assert _all_hits(open_db(enc).connected(), enc) == a
    assert a["materials"][0][0][0] == "brass" and a["colors"][3][0][0] == "dark red"
    assert type(first.client).__module__.startswith("chromadb")


@pytest.mark.parametrize(("noun", "new"), [("plastic", False), ("zorbanite", True)])
def test_cold_prompt_opens_the_store_only_for_a_new_noun(noun: str, new: bool) -> None:
    """The CLI's cold path: a known noun's lookups come from the persisted query cache (chromadb is never
    imported, about 1 s); a noun the knowledge base lacks opens the store through chromadb's client."""
    default_encoder().encode(["probe"])
    main(["predict", "dull plastic"])  # the store and its vocabulary pre-query exist
    code = (
        "import sys; from usd_text2mat.app.cli import main; "
        + f"rc = main(['predict', 'dull teal {noun}{_letters() if new else ''} x{_letters()}']); "
        + "print(rc, 'chromadb' in sys.modules)"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=dict(os.environ))
    assert r.returncode == 0, r.stderr[-2000:]
    assert r.stdout.splitlines()[-1] == f"0 {new}", r.stdout[-500:]


def test_known_nouns_are_answered_without_a_live_query(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The store's own vocabulary is pre-queried once (VOCAB_QUERIES), so both predictors answer a prompt
    with a known material noun from the query cache; a new noun still goes to Chroma."""
    from usd_text2mat.predictors.learned import LearnedPredictor
    from usd_text2mat.predictors.retrieval import RetrievalPredictor
    from usd_text2mat.text import vectordb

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
    LearnedPredictor(db=db).predict([f"polished zorbanite{_letters()}"])
    assert sorted(set(live)) == ["ior", "materials", "transparency"]
