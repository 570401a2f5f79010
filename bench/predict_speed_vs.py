"""Cold `predict` speed of this checkout against another revision, interleaved on the same machine.

    .venv/bin/python bench/predict_speed_vs.py 71c9798 [--runs 6]

Checks out REV in a git worktree and runs each tree's CLI in turn (as bench/apply_speed_vs.py does), ``--runs``
times each, alternating: ``predict`` of a prompt never embedded before - a finish, a colour and a known noun
("brushed teal walnut") - and of a made-up noun ("shiny zqxvbmk"), which also loads Chroma. Both trees
share one cache folder, warmed once by each tree first. Prints each tree's median wall time and the ratio this/REV
(issue 31: the lexicon's new names and rules must keep ``predict``'s speed).
"""

from __future__ import annotations

import argparse
import os
import random
import string
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "bench"))

from apply_speed_vs import _run, compare  # noqa: E402

FINISHES = "shiny matte brushed polished worn glossy rough satin hammered frosted".split()
COLOURS = "red teal amber olive navy ivory coral plum mauve ochre".split()
NOUNS = "oak steel marble brass leather glass copper walnut velvet granite".split()


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("rev")
    ap.add_argument("--runs", type=int, default=6)
    a = ap.parse_args()
    rng = random.Random(0)
    tmp = Path(tempfile.mkdtemp(prefix="t2m-predict-"))
    other = tmp / "other"
    subprocess.run(["git", "worktree", "add", "-q", "--detach", str(other), a.rev], cwd=ROOT, check=True)
    env = {**os.environ, "USD_TEXT2MAT_CACHE": str(tmp / "cache")}
    seen: set[str] = set()

    def known() -> str:  # a finish, a colour and a noun the package knows, never asked before in this run
        while True:
            p = " ".join(rng.choice(words) for words in (FINISHES, COLOURS, NOUNS))
            if p not in seen:
                seen.add(p)
                return p

    cases = {
        "cold predict, new prompt, known words": known,
        "cold predict, new prompt, made-up noun": lambda: "shiny " + "".join(rng.choices(string.ascii_lowercase, k=9)),
    }
    trees = {"this": ROOT, a.rev: other}
    try:
        for tree in trees.values():
            _run(tree, ["predict", "oak", "--json"], env)
        for name, prompt in cases.items():
            print(compare(name, trees, lambda make=prompt: ["predict", make(), "--json"], a.runs, env, flip=True))
    finally:
        subprocess.run(["git", "worktree", "remove", "--force", str(other)], cwd=ROOT, check=False)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
