from __future__ import annotations

import sqlite3
from pathlib import Path

import numpy as np
import pytest

from usd_text2mat.encode import CachedEncoder, MiniLMEncoder, OnnxMiniLMEncoder, default_encoder, model_dir
from usd_text2mat.errors import EncoderError

PROMPTS = ["polished brass", "dull plastic", "a worn oak table with brushed steel legs", "é€漢字 🙂", "x"]
_BACKENDS: dict[str, MiniLMEncoder | OnnxMiniLMEncoder] = {}


def backend(name: str) -> MiniLMEncoder | OnnxMiniLMEncoder:
    if name not in _BACKENDS:
        _BACKENDS[name] = OnnxMiniLMEncoder() if name == "onnx" else MiniLMEncoder()
    return _BACKENDS[name]


def test_unit_length_and_shape() -> None:
    e = default_encoder()
    v = e.encode(PROMPTS)
    assert v.shape == (len(PROMPTS), 384) and v.dtype == np.float32
    assert np.allclose(np.linalg.norm(v, axis=1), 1.0, atol=1e-5)
    assert e.encode([]).shape == (0, 384)


@pytest.mark.parametrize("name", ["numpy", "onnx"])
def test_batching_does_not_change_results(name: str) -> None:
    e = backend(name)
    together = e.encode(PROMPTS)
    alone = np.stack([e.encode([p])[0] for p in PROMPTS])
    assert np.allclose(together, alone, atol=1e-5)


def test_backends_agree_and_share_an_identity() -> None:
    a, b = backend("numpy"), backend("onnx")
    assert a.name == b.name  # same model: the Chroma store and learned models are shared
    cos = (a.encode(PROMPTS) * b.encode(PROMPTS)).sum(1)
    assert cos.min() >= 0.99999, cos


@pytest.mark.slow
@pytest.mark.parametrize("name", ["numpy", "onnx"])
def test_matches_sentence_transformers_reference(name: str) -> None:
    st = pytest.importorskip("sentence_transformers")
    ref = st.SentenceTransformer(str(model_dir()), device="cpu").encode(PROMPTS, normalize_embeddings=True)
    ours = backend(name).encode(PROMPTS)
    cos = (ref * ours).sum(1)
    assert cos.min() >= 0.999, cos


def test_embedding_cache_persists_and_survives_corruption(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("USD_TEXT2MAT_CACHE", str(tmp_path))
    inner = backend("numpy")
    calls: list[int] = []

    class Counting:
        name, dim = inner.name, inner.dim

        def encode(self, texts):  # type: ignore[no-untyped-def]
            calls.append(len(texts))
            return inner.encode(texts)

    first = CachedEncoder(Counting()).encode(["polished brass", "oak"])  # type: ignore[arg-type]
    again = CachedEncoder(Counting()).encode(["oak", "polished brass", "oak"])  # type: ignore[arg-type]
    assert calls == [2]  # the second process-like instance read the persisted rows
    assert np.array_equal(again[1], first[0]) and np.array_equal(again[0], again[2])
    db = next(tmp_path.glob("embeddings-*.sqlite"))
    for f in tmp_path.glob("embeddings-*"):
        f.write_bytes(b"garbage" * 64)
    with pytest.warns(UserWarning, match="corrupt"):
        out = CachedEncoder(Counting()).encode(["oak"])  # type: ignore[arg-type]
    assert np.allclose(out[0], first[1], atol=1e-6) and calls == [2, 1]
    assert sqlite3.connect(db).execute("select count(*) from emb").fetchone()[0] == 1


def test_missing_model_is_a_clear_error(tmp_path) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(EncoderError, match="lacks model.safetensors"):
        MiniLMEncoder(tmp_path)


def test_cached_graph_is_rebuilt_when_damaged_and_old_versions_removed(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from usd_text2mat.encode import GRAPH_VERSION

    monkeypatch.setenv("USD_TEXT2MAT_CACHE", str(tmp_path))
    ref = backend("numpy").encode(PROMPTS)
    safe = "".join(c if c.isalnum() else "-" for c in backend("numpy").name)
    stale = [tmp_path / f"{safe}.onnx", tmp_path / f"{safe}-g{GRAPH_VERSION - 1}.onnx"]
    for f in stale:
        f.write_bytes(b"an older graph")
    OnnxMiniLMEncoder()
    graph = tmp_path / f"{safe}-g{GRAPH_VERSION}.onnx"
    assert graph.is_file() and not any(f.exists() for f in stale)
    graph.write_bytes(b"not an onnx model")
    z = OnnxMiniLMEncoder().encode(PROMPTS)
    assert (z * ref).sum(1).min() >= 0.99999
    assert graph.stat().st_size > 10_000_000


