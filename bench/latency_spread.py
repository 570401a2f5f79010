"""Run-to-run spread of the warm-API latency: one process per run, 60 new realistic prompts each.

    .venv/bin/python bench/latency_spread.py                 # 6 runs per configuration, Markdown rows
    .venv/bin/python bench/latency_spread.py --child MODE SEED   # one run (what the parent starts)

Configurations: ``default`` (persistent embedding cache on: a new prompt's words were embedded before, only the
prompt runs through the encoder); ``no-embed-cache`` (``USD_TEXT2MAT_EMBED_CACHE=0``, as in the issue's report:
every word is embedded the first time it appears in the process); ``spinning`` (the default path with
onnxruntime's worker threads spinning between runs - what the encoder used to do).
A single run's median hides a slow mode that lasts a whole process; the spread over runs shows it.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))

MODES = ("default", "no-embed-cache", "spinning")


def child(mode: str, seed: int) -> float:
    from run import fresh_prompts

    from usd_text2mat.predictors.learned import LearnedPredictor
    from usd_text2mat.text.encode import CachedEncoder, MiniLMEncoder, default_encoder

    if mode == "spinning":
        enc = CachedEncoder(MiniLMEncoder(spinning=True))
        pred = LearnedPredictor("default", enc)
    else:
        from usd_text2mat.predictors.registry import get_predictor

        pred = get_predictor("learned")  # type: ignore[assignment]
        enc = default_encoder()  # type: ignore[assignment]
    pred.predict(["warm up oak"])
    prompts = fresh_prompts(enc, 60, seed)
    ts = []
    for p in prompts:
        t = time.perf_counter()
        pred.predict([p])
        ts.append(time.perf_counter() - t)
    return statistics.median(ts)


def spread(runs: int = 6) -> list[tuple[str, list[float]]]:
    """Per-run medians (seconds) for each configuration, runs interleaved so drift hits all alike."""
    out: dict[str, list[float]] = {m: [] for m in MODES}
    for i in range(runs):
        for mode in MODES:
            env = dict(os.environ)
            if mode == "no-embed-cache":
                env["USD_TEXT2MAT_EMBED_CACHE"] = "0"
            seed = time.time_ns() % 1_000_000_007 + i
            r = subprocess.run(
                [sys.executable, __file__, "--child", mode, str(seed)],
                capture_output=True,
                text=True,
                env=env,
                check=True,
            )
            out[mode].append(float(r.stdout.strip().splitlines()[-1]))
    return list(out.items())


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--child", nargs=2, metavar=("MODE", "SEED"))
    ap.add_argument("--runs", type=int, default=6)
    a = ap.parse_args()
    if a.child:
        print(child(a.child[0], int(a.child[1])))
        return 0
    print("| configuration | median of run medians | min | max | runs |\n|---|---|---|---|---|")
    for mode, xs in spread(a.runs):
        ms = [1000 * x for x in xs]
        print(f"| {mode} | {statistics.median(ms):.2f} ms | {min(ms):.2f} ms | {max(ms):.2f} ms | {len(ms)} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
