"""Where a warm new prompt's time goes: cProfile of 100 new realistic prompts through the learned predictor.

.venv/bin/python bench/profile_prompt.py        # the 20 most expensive calls, cumulative
"""

from __future__ import annotations

import cProfile
import pstats
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))

from run import fresh_prompts  # noqa: E402

from usd_text2mat.encode import default_encoder  # noqa: E402
from usd_text2mat.registry import get_predictor  # noqa: E402


def main() -> int:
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
