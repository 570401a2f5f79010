from __future__ import annotations

import sqlite3
from pathlib import Path

import numpy as np
import pytest

from usd_text2mat.core.errors import EncoderError
from usd_text2mat.text.encode import GRAPH_VERSION, CachedEncoder, MiniLMEncoder, default_encoder, model_dir

PROMPTS = ["polished brass", "dull plastic", "a worn oak table with brushed steel legs", "é€漢字 🙂", "x"]
_ENCODER: list[MiniLMEncoder] = []


def encoder() -> MiniLMEncoder:
    if not _ENCODER:
        _ENCODER.append(MiniLMEncoder())
    return _ENCODER[0]


def test_unit_length_and_shape() -> None:
    e = default_encoder()
    v = e.encode(PROMPTS)
    assert v.shape == (len(PROMPTS), 384) and v.dtype == np.float32
    assert np.allclose(np.linalg.norm(v, axis=1), 1.0, atol=1e-5)
    assert e.encode([]).shape == (0, 384)


def test_batching_and_padding_do_not_change_results() -> None:
    e = encoder()
    together = e.encode(PROMPTS)  # padded to the longest prompt of the batch
    alone = np.stack([e.encode([p])[0] for p in PROMPTS])
    assert np.allclose(together, alone, atol=1e-5)


def test_matches_sentence_transformers_reference() -> None:
    st = pytest.importorskip("sentence_transformers")
    ref = st.SentenceTransformer(str(model_dir()), device="cpu").encode(PROMPTS, normalize_embeddings=True)
    cos = (ref * encoder().encode(PROMPTS)).sum(1)
    assert cos.min() >= 0.999, cos


def test_graph_comes_from_the_exporter_fused_for_bert() -> None:
    """torch.onnx.export + onnxruntime's BERT optimizer: one fused Attention per layer, no hand-built graph."""
    import onnx

    model = onnx.load(str(encoder().graph_path))
    ops = [n.op_type for n in model.graph.node]
    assert ops.count("Attention") == 6 and ops.count("SkipLayerNormalization") == 12, sorted(set(ops))
    assert model.producer_name == "onnxruntime.transformers", model.producer_name  # the optimizer wrote it
    assert {i.name for i in model.graph.input} == {"input_ids", "attention_mask"}


def test_embedding_cache_persists_and_survives_corruption(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("USD_TEXT2MAT_CACHE", str(tmp_path))
    inner = encoder()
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


def test_export_without_torch_is_a_clear_error(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import builtins

    from usd_text2mat.text.encode import export_onnx

    real = builtins.__import__

    def no_torch(name, *args, **kwargs):  # type: ignore[no-untyped-def]
        if name == "torch" or name.startswith("torch."):
            raise ImportError("No module named 'torch'")
        return real(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_torch)
    with pytest.raises(EncoderError, match=r"needs torch and transformers.*usd_text2mat\[export\]"):
        export_onnx(model_dir(), tmp_path / "g.onnx")
    assert not (tmp_path / "g.onnx").exists()


def test_cached_graph_is_rebuilt_when_damaged_and_old_versions_removed(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    ref = encoder().encode(PROMPTS)
    monkeypatch.setenv("USD_TEXT2MAT_CACHE", str(tmp_path))
    safe = "".join(c if c.isalnum() else "-" for c in encoder().name)
    stale = [tmp_path / f"{safe}.onnx", tmp_path / f"{safe}-g{GRAPH_VERSION - 1}.onnx"]
    for f in stale:
        f.write_bytes(b"an older graph")
    graph = tmp_path / f"{safe}-g{GRAPH_VERSION}.onnx"
    graph.write_bytes(b"not an onnx model")  # damaged: the session fails, the graph is exported again
    z = MiniLMEncoder().encode(PROMPTS)
    assert (z * ref).sum(1).min() >= 0.99999
    assert graph.stat().st_size > 10_000_000 and not any(f.exists() for f in stale)
    assert not list(tmp_path.glob("*.tmp"))
