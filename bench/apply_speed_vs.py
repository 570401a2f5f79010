"""`apply` speed of this checkout against another revision, interleaved on the same machine and inputs.

    .venv/bin/python bench/apply_speed_vs.py ee1be3c [--runs 5]

Checks out REV in a git worktree (under the system temp folder) and runs the CLI of each tree in turn
(``python -m usd_text2mat.app.cli`` with ``PYTHONPATH`` set to the tree), ``--runs`` times each, alternating,
on two stages: the one-prim stage of bench/run.py (cold start dominates) and bench/synthetic.py's 10,000-mesh
stage with its 50-mention paragraph. Prints each tree's median wall time and the ratio this/REV. Both trees
share one cache folder made for this run, warmed once by each tree first (an ONNX export or a Chroma build is
not what is timed).
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "bench"))

ONE_PRIM = (
    '#usda 1.0\n(\n    defaultPrim = "World"\n)\ndef Xform "World"\n{\n    def Mesh "Table"\n    {\n'
    + "        int[] faceVertexCounts = [3]\n        int[] faceVertexIndices = [0, 1, 2]\n"
    + "        point3f[] points = [(0, 0, 0), (1, 0, 0), (0, 1, 0)]\n    }\n}\n"
)


def _run(tree: Path, args: list[str], env: dict[str, str]) -> float:
    t = time.perf_counter()
    subprocess.run(
        [sys.executable, "-m", "usd_text2mat.app.cli", *args],
        cwd=tree,
        env={**env, "PYTHONPATH": str(tree)},
        check=True,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    return time.perf_counter() - t


def compare(
    name: str, trees: dict[str, Path], args_of: Callable[[], list[str]], runs: int, env: dict[str, str],
    flip: bool = False,
) -> str:  # fmt: skip
    """Run the CLI of ``trees`` ("this" first, then the other revision) ``runs`` times each, taking a fresh
    argument list from ``args_of`` per run (``flip``: every other run in the other order), and the line that
    reports each tree's median, the ratio this/other and the ranges."""
    times: dict[str, list[float]] = {k: [] for k in trees}
    for i in range(runs):
        order = list(trees.items())
        for label, tree in order[::-1] if flip and i % 2 else order:
            times[label].append(_run(tree, args_of(), env))
    med = {k: statistics.median(v) for k, v in times.items()}
    this, other = list(trees)
    spread = ", ".join(f"{k} {min(v):.2f}-{max(v):.2f} s" for k, v in times.items())
    return (f"{name}: this {med[this]:.2f} s, {other} {med[other]:.2f} s (median of {runs}), "
            + f"ratio {med[this] / med[other]:.2f}; range {spread}")  # fmt: skip


def main() -> int:
    from synthetic import paragraph, write_stage

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("rev")
    ap.add_argument("--runs", type=int, default=5)
    a = ap.parse_args()
    tmp = Path(tempfile.mkdtemp(prefix="t2m-speed-"))
    other = tmp / "other"
    subprocess.run(["git", "worktree", "add", "-q", "--detach", str(other), a.rev], cwd=ROOT, check=True)
    env = {**os.environ, "USD_TEXT2MAT_CACHE": str(tmp / "cache")}
    one = tmp / "one.usda"
    one.write_text(ONE_PRIM)
    big = tmp / "set_10000.usdc"
    write_stage(big, 10_000)
    text = tmp / "text.txt"
    text.write_text(paragraph(50))
    cases = {
        "cold apply, one-prim stage": ["apply", str(one), "--text", "The table is oak.", "-o", str(tmp / "o1.usda")],
        "apply, 10,000 meshes, 50 mentions": ["apply", str(big), "--text-file", str(text), "-o", str(tmp / "o2.usda")],
    }
    trees = {"this": ROOT, a.rev: other}
    try:
        for tree in trees.values():
            _run(tree, cases["cold apply, one-prim stage"][:-2] + ["-o", str(tmp / "warm.usda")], env)
        for name, args in cases.items():
            print(compare(name, trees, lambda argv=args: argv, a.runs, env))
    finally:
        subprocess.run(["git", "worktree", "remove", "--force", str(other)], cwd=ROOT, check=False)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
