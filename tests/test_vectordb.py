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
