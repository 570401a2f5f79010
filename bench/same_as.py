"""Behaviour check for refactors: this checkout against another revision, on the same inputs.

    .venv/bin/python bench/same_as.py 6945b4d

Checks out REV in a git worktree (kept under the system temp folder) and runs each probe in both trees, in
separate interpreters, printing ``same`` or ``DIFF`` per probe:

* prompt parser: ``parse_prompt`` on 12 tricky and 4,000 random finish x colour x noun prompts;
* scene parser: ``parse_text``'s mentions and no-mention reasons on every text in tests/data/*.tsv and the
  sample's description;
* predictions: ``learned``, ``paper`` and ``retrieval`` on 610 prompts (params, source, and explain's reading,
  noun query, identity notes and ``values_from``: the parts every shape of explain has had);
* ball renders: 16 renders of the material-ball renderer and their gradients, bit for bit.

Both trees use one cache folder made for this run (``USD_TEXT2MAT_CACHE``), with embeddings not persisted
(``USD_TEXT2MAT_EMBED_CACHE=0``): each tree embeds every prompt itself, and both query the same freshly built
Chroma store and ONNX graph. (Two fresh builds of the store can break ties between entries of the same text
differently: the predictions probe run twice on this code, each with a fresh cache, gave a diamond-like prompt
IOR 2.4168 once and 2.419 the other time - so the store is shared, not rebuilt per tree.) Module names are
looked up in the layout each tree has (the flat package before issue 25, the layer subpackages after). Exit
status 1 when any probe differs.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

PROLOGUE = """
import hashlib, importlib, json, random, sys
def mod(*names):
    for n in names:
        try:
            return importlib.import_module(n)
        except ImportError:
            pass
    raise ImportError(names)
kn = mod("usd_text2mat.materials.knowledge", "usd_text2mat.knowledge")
fin = mod("usd_text2mat.materials.finishes", "usd_text2mat.finishes")
adjs = [f.word for f in fin.FINISHES]
cols = sorted(kn.colors())
nouns = sorted({e.name for e in kn.index_entries()})
def prompts(n, seed):
    rng = random.Random(seed)
    return [" ".join(rng.sample(adjs, rng.randint(0, 2)) + rng.sample(cols, rng.randint(0, 1)) + [rng.choice(nouns)])
            for _ in range(n)]
"""

PROBES = {
    "prompt parser": """
parse_prompt = mod("usd_text2mat.predictors.prompt", "usd_text2mat.predictors").parse_prompt
extra = ["a 14k gold ring", "gold-plated brass", "pink gold leaf", "shiny red", "copper kettle", "copper blue paint",
         "olive oil", "red wine", "3 mm velvet panel", "canvas with a frosted finish", "zebrawood", "polished"]
for p in extra + prompts(4000, 0):
    print(repr(parse_prompt(p)))
""",
    "scene parser": """
import glob
parse_text = mod("usd_text2mat.text.paragraph", "usd_text2mat.parse").parse_text
texts = []
for f in sorted(glob.glob(sys.argv[1] + "/tests/data/*.tsv")):
    for line in open(f, encoding="utf-8"):
        if not line.startswith("#"):
            texts += [c for c in line.rstrip("\\n").split("\\t") if len(c.split()) >= 3]
texts.append(open(sys.argv[1] + "/samples/kitchen/description.txt", encoding="utf-8").read())
for t in texts:
    r = parse_text(t)
    print(repr(r.mentions), [(s.index, s.reason) for s in r.without_mentions])
""",
    "predictions": """
reg = mod("usd_text2mat.predictors.registry", "usd_text2mat.registry")
fixed = ["a 14k gold ring", "gold-plated brass", "shiny red", "verdigris copper", "black anodized aluminium",
         "dark brass", "polished brass", "frosted glass", "maple syrup", "pink gold leaf"]
def explained(e):
    # the parts every shape of explain has had (a dict before the typed Explain, the record since)
    d = e.to_json_dict() if hasattr(e, "to_json_dict") else dict(e)
    ident = d.get("identity") or {}
    return {"reading": d.get("reading"), "noun_query": d.get("noun_query"), "kept": ident.get("kept"),
            "substance": ident.get("substance"), "values_from": d.get("values_from") if name != "retrieval" else None}
for name in ("learned", "paper", "retrieval"):
    for p in reg.predict(fixed + prompts(600, 1), predictor=name):
        print(json.dumps(dict(p.to_json_dict(), explain=explained(p.explain)), sort_keys=True))
""",
    "ball renders": """
import torch
ball = mod("usd_text2mat.render.ball", "usd_text2mat.render")
g = torch.Generator().manual_seed(0)
p = torch.rand(16, 13, generator=g); p[:, 12] = 1 + 2 * p[:, 12]
lobes = torch.rand(16, 19, generator=g); lobes[:, 17] = 1 + lobes[:, 17]
for lb in (None, lobes):
    for studio in (False, True):
        for size in (32, (24, 40)):
            q = p.clone().requires_grad_(True)
            img = ball.render(q, size, lb, studio)
            img.sum().backward()
            digest = hashlib.sha256(img.detach().numpy().tobytes() + q.grad.numpy().tobytes())
            print(size, studio, lb is not None, digest.hexdigest())
""",
}


def run_probe(tree: Path, code: str, cache: str) -> str:
    env = {**os.environ, "PYTHONPATH": str(tree), "USD_TEXT2MAT_CACHE": cache, "USD_TEXT2MAT_EMBED_CACHE": "0"}
    r = subprocess.run(
        [sys.executable, "-c", PROLOGUE + code, str(tree)],
        cwd=tempfile.gettempdir(),
        env=env,
        capture_output=True,
        text=True,
        check=False,
    )
    if r.returncode != 0:
        return f"FAILED ({r.returncode}): {r.stderr.strip().splitlines()[-1] if r.stderr.strip() else ''}"
    return r.stdout


def main(argv: list[str]) -> int:
    if len(argv) != 1:
        print(__doc__)
        return 2
    rev = subprocess.run(["git", "rev-parse", "--short", argv[0]], cwd=ROOT, capture_output=True, text=True)
    if rev.returncode != 0:
        print(f"unknown revision {argv[0]!r}")
        return 2
    other = Path(tempfile.gettempdir()) / f"usd_text2mat-same-as-{rev.stdout.strip()}"
    if not other.exists():
        subprocess.run(["git", "worktree", "add", "-q", "--detach", str(other), argv[0]], cwd=ROOT, check=True)
    differ = False
    with tempfile.TemporaryDirectory(prefix="usd_text2mat-same-as-cache-") as cache:
        for name, code in PROBES.items():
            mine, theirs = run_probe(ROOT, code, cache), run_probe(other, code, cache)
            same = mine == theirs and not mine.startswith("FAILED")
            differ |= not same
            lines = mine.count("\n")
            print(f"{name}: {'same' if same else 'DIFF'} ({lines} lines)")
            if not same:
                pairs = [(a, b) for a, b in zip(mine.splitlines(), theirs.splitlines(), strict=False) if a != b]
                print(f"  {len(pairs)} lines differ; the first: here {pairs[0][0][:300]!r}" if pairs else mine[:300])
                print(f"  there: {pairs[0][1][:300]!r}" if pairs else "")
    return 1 if differ else 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
