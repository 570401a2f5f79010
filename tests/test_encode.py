from __future__ import annotations

import numpy as np
import pytest

from usd_text2mat.encode import MiniLMEncoder, default_encoder, model_dir
from usd_text2mat.errors import EncoderError

PROMPTS = ["polished brass", "dull plastic", "a worn oak table with brushed steel legs", "é€漢字 🙂", "x"]


def test_unit_length_and_shape() -> None:
    e = default_encoder()
    v = e.encode(PROMPTS)
    assert v.shape == (len(PROMPTS), 384) and v.dtype == np.float32
    assert np.allclose(np.linalg.norm(v, axis=1), 1.0, atol=1e-5)
    assert e.encode([]).shape == (0, 384)


def test_batching_does_not_change_results() -> None:
    e = default_encoder()
    together = e.encode(PROMPTS)
    alone = np.stack([e.encode([p])[0] for p in PROMPTS])
    assert np.allclose(together, alone, atol=1e-5)


@pytest.mark.slow
def test_matches_sentence_transformers_reference() -> None:
    st = pytest.importorskip("sentence_transformers")
    ref = st.SentenceTransformer(str(model_dir()), device="cpu").encode(PROMPTS, normalize_embeddings=True)
    ours = default_encoder().encode(PROMPTS)
    cos = (ref * ours).sum(1)
    assert cos.min() >= 0.999, cos


def test_missing_model_is_a_clear_error(tmp_path) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(EncoderError, match="lacks model.safetensors"):
        MiniLMEncoder(tmp_path)
