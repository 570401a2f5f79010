"""Where a warm new prompt's time goes, through the learned predictor: cProfile of 100 new realistic prompts, or
(``--timers``) wall-clock totals of the main steps over 250 new prompts, without the profiler's overhead.

.venv/bin/python bench/profile_prompt.py           # the 20 most expensive calls, cumulative
.venv/bin/python bench/profile_prompt.py --timers  # ms per prompt in each step (steps nest: see the names)
"""

from __future__ import annotations

import argparse
import cProfile
import functools
import pstats
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))

from run import fresh_prompts  # noqa: E402

from usd_text2mat.predictors.registry import get_predictor  # noqa: E402
from usd_text2mat.text.encode import CachedEncoder, MiniLMEncoder, default_encoder  # noqa: E402


def timed_steps(n: int) -> dict[str, float]:
    """Seconds per prompt spent in each wrapped method over ``n`` new prompts (after 50 to warm up)."""
    pred: Any = get_predictor("learned")
    spent: dict[str, float] = {}

    def wrap(owner: Any, name: str, label: str) -> None:
        f: Callable[..., Any] = getattr(owner, name)

        @functools.wraps(f)
        def g(*a: Any, **k: Any) -> Any:
            t = time.perf_counter()
            try:
                return f(*a, **k)
            finally:
                spent[label] = spent.get(label, 0.0) + time.perf_counter() - t

        setattr(owner, name, g)  # this script's own process only
        spent[label] = 0.0  # (printed in this order)

    wrap(type(pred), "_predict", "predict (all)")
    wrap(type(pred), "_lookup", "  lookup: parse, embed, nearest materials")
    wrap(CachedEncoder, "encode", "    embed (cache and encoder)")
    wrap(MiniLMEncoder, "encode", "      MiniLM encoder (onnxruntime)")
    wrap(CachedEncoder, "_load", "      embedding cache read (SQLite)")
    wrap(CachedEncoder, "_store", "      embedding cache write (SQLite)")
    wrap(type(pred.db), "query", "  vector queries (all, 3 per prompt)")
    wrap(type(pred.model), "latent", "  the network")
    prompts = fresh_prompts(default_encoder(), n + 50, 778)
    for p in prompts[:50]:
        pred.predict([p])
    spent.update(dict.fromkeys(spent, 0.0))
    t = time.perf_counter()
    for p in prompts[50:]:
        pred.predict([p])
    out = {"wall (per prompt)": (time.perf_counter() - t) / n}
    out.update({k: v / n for k, v in spent.items()})
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--timers", action="store_true", help="wall-clock step totals instead of cProfile")
    a = ap.parse_args()
    if a.timers:
        for label, s in timed_steps(250).items():
            print(f"{label:<45} {1000 * s:6.2f} ms")
        return 0
    pred = get_predictor("learned")
    prompts = fresh_prompts(default_encoder(), 101, 777)
    pred.predict([prompts.pop()])  # a new prompt: loads the encoder before profiling
    prof = cProfile.Profile()
    prof.enable()
    for p in prompts:
        pred.predict([p])
    prof.disable()
    pstats.Stats(prof).sort_stats("cumulative").print_stats(20)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
