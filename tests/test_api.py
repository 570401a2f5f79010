"""The public API as DCC scripts use it: one interpreter, repeated calls, several stages."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

from pxr import Usd, UsdGeom

from .conftest import ROOT
from .helpers import cube_mesh

README = ROOT / "README.md"


def _readme_api_block() -> str:
    text = README.read_text(encoding="utf-8")
    section = text[text.index("## Python API at a glance") :]
    return re.search(r"```python\n(.*?)```", section, re.S).group(1)  # type: ignore[union-attr]


def _scene(folder: Path) -> None:
    folder.mkdir()
    stage = Usd.Stage.CreateNew(str(folder / "scene.usda"))
    world = UsdGeom.Xform.Define(stage, "/World")
    stage.SetDefaultPrim(world.GetPrim())
    cube_mesh(stage, "/World/Lamp")
    cube_mesh(stage, "/World/Vase", offset=(2, 0, 0))
    stage.GetRootLayer().Save()


def _run(code: str, cwd: Path, home: Path) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ, HOME=str(home), PYTHONDONTWRITEBYTECODE="1")
    return subprocess.run([sys.executable, "-c", code], cwd=cwd, env=env, capture_output=True, text=True, timeout=300)


def test_every_public_name_survives_repeated_access(tmp_path: Path) -> None:
    code = """
import importlib, json, pkgutil
import usd_text2mat as t2m
first = {n: getattr(t2m, n) for n in t2m.__all__}
for m in pkgutil.iter_modules(t2m.__path__):  # importing every submodule must not shadow an exported name
    if m.name not in ("train", "clip_backend", "evaluate", "dataset", "render", "preview"):
        importlib.import_module(f"usd_text2mat.{m.name}")
again = {n: getattr(t2m, n) for n in t2m.__all__}
a = t2m.predict(["polished brass"], predictor="retrieval")
b = t2m.predict(["polished brass"], predictor="retrieval")
print(json.dumps({"same": [n for n in t2m.__all__ if first[n] is again[n]], "n": len(t2m.__all__),
                  "callable": callable(t2m.predict), "equal": a[0].params == b[0].params}))
"""
    res = _run(code, tmp_path, tmp_path)
    assert res.returncode == 0, res.stderr
    doc = json.loads(res.stdout.splitlines()[-1])
    assert len(doc["same"]) == doc["n"] >= 14 and doc["callable"] and doc["equal"]


def test_readme_api_runs_as_a_dcc_script(tmp_path: Path) -> None:
    """The README's API block, executed twice per stage on two stages in one interpreter."""
    stages = [tmp_path / "shot_a", tmp_path / "shot_b"]
    for s in stages:
        _scene(s)
    home = tmp_path / "home"
    home.mkdir()
    block = _readme_api_block()
    code = f"""
import os
block = {block!r}
for folder in {[str(s) for s in stages]!r}:
    os.chdir(folder)
    for _ in range(2):
        exec(compile(block, "README.md", "exec"), {{}})
"""
    before = {p: p.read_bytes() for s in stages for p in s.iterdir()}
    res = _run(code, stages[0], home)
    assert res.returncode == 0, res.stderr
    lines = res.stdout.splitlines()
    assert lines.count("/World/Lamp <- brushed brass") == 4 and lines.count("/World/Vase <- frosted glass") == 4
    after = {p: p.read_bytes() for s in stages for p in s.iterdir()}
    assert after == before  # the API saved nothing; the stages are the users' to save
    # nothing written outside the cache folder (USD_TEXT2MAT_CACHE) - except onnxruntime's own device id, which
    # onnxruntime itself writes under ~/.cache/Microsoft when a session first starts (no public switch turns it off)
    written = sorted(str(p.relative_to(home)) for p in home.rglob("*") if p.is_file())
    assert [w for w in written if not w.startswith(".cache/Microsoft/DeveloperTools/.onnxruntime/")] == []
