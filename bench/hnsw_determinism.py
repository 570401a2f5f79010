"""Is a Chroma nearest-neighbour query the same in every process? (``train.annotate`` used one to label each random
render with its nearest training prompt, which made full-scale training irreproducible; it now searches exactly.)

    for i in 1 2 3; do .venv/bin/python bench/hnsw_determinism.py; done

Builds an in-process (``EphemeralClient``) cosine collection of 8,308 random 384-d vectors - the size and width
of the shipped models' training prompts - and queries 2,000 random vectors for their nearest neighbour. Prints a
digest of the ids found and how many agree with the exact nearest neighbour. Different digests across runs mean
the labels, and so the trained weights, depend on the run.
"""

from __future__ import annotations

import hashlib

import numpy as np


def main() -> int:
    import chromadb
    from chromadb.config import Settings

    rng = np.random.default_rng(0)
    z = rng.standard_normal((8308, 384)).astype(np.float32)
    q = rng.standard_normal((2000, 384)).astype(np.float32)
    client = chromadb.EphemeralClient(settings=Settings(anonymized_telemetry=False, allow_reset=True))
    col = client.create_collection(
        "prompts-bench", embedding_function=None, configuration={"hnsw": {"space": "cosine"}}
    )
    for s in range(0, len(z), 2000):
        col.add(ids=[str(i) for i in range(s, min(s + 2000, len(z)))], embeddings=z[s : s + 2000])
    res = col.query(query_embeddings=q, n_results=1, include=[])
    ids = np.array([int(i[0]) for i in res["ids"]])
    zn = z / np.linalg.norm(z, axis=1, keepdims=True)
    qn = q / np.linalg.norm(q, axis=1, keepdims=True)
    exact = (qn @ zn.T).argmax(1)
    digest = hashlib.sha256(ids.tobytes()).hexdigest()[:12]
    print(f"ids digest {digest}; agree with the exact nearest neighbour: {100 * float((ids == exact).mean()):.1f} %")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
