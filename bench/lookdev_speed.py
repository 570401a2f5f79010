"""The lookdev page's speed, measured in a real browser (issue 33): Debian's Chromium, headless, WebGL 2 through
SwiftShader (software, on the CPU), driven by Playwright against ``usd-text2mat lookdev``.

    .venv/bin/python bench/lookdev_speed.py              # ~2 minutes; prints a Markdown table

For each stage - a one-cube stage (the same-run baseline: the page's fixed cost), the kitchen sample, the intent-vfx
teapot layout (../shared, when present) and a generated 10,000-mesh stage (bench/synthetic.py) - the seconds from
opening the page to its first frame in a service whose workers have started (the scene read, sent and built, and
its ratio to the baseline's), where they went (the page's module, the 3D view, waiting for the scene, building and
drawing it), and the median milliseconds one frame takes at full and at quick resolution. Every frame is timed to
a pixel read back (a finish() returns before a software GL in the GPU process has drawn). On the kitchen sample, a
part is picked and, once the programs its looks may need have compiled in the background (the time is reported:
a person moves from the click to the keyboard meanwhile), prompts are typed into the page: the milliseconds from
the last keystroke to the new look drawn (for a new prompt the page's 10 ms debounce and the request; a prompt
seen before is shown at once from the page's own answers; both a preview frame at a sixteenth of the pixels),
with the request and the drawing apart, median of 15 prompts never asked before and of the same 15 asked again.
"""

from __future__ import annotations

import json
import shutil
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any
from urllib.error import HTTPError
from urllib.request import Request, urlopen

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "bench"))

from synthetic import write_stage  # noqa: E402

EXE = Path(sys.executable).with_name("usd-text2mat")
PROMPTS = [
    "brushed copper", "glossy red enamel", "worn oak", "frosted glass", "matte black rubber", "polished brass",
    "green velvet", "white marble", "rough concrete", "blue ceramic", "chrome", "dark walnut", "pink silk",
    "rusty iron", "clear acrylic",
]  # fmt: skip


def _serve(stage: Path, root: Path) -> tuple[subprocess.Popen[str], str]:
    argv = [str(EXE), "lookdev", str(stage), "--root", str(root), "--port", "0", "--json"]
    proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert proc.stdout is not None
    return proc, json.loads(proc.stdout.readline())["page"]


def _warm(page_url: str, stage: str) -> None:
    """Wait until the service's worker processes have loaded (a dry-run apply): the page's first frame then
    measures the scene, not the service's start."""
    base = page_url.split("/lookdev")[0]
    body = json.dumps({"stage": stage, "text": "The table is oak.", "dry_run": True}).encode()
    req = Request(base + "/v1/apply", data=body, headers={"content-type": "application/json"}, method="POST")
    try:
        urlopen(req, timeout=300).read()
    except HTTPError:
        pass  # "nothing to bind" is an answer too: the worker is warm


def _open(browser: Any, page_url: str) -> tuple[Any, float]:
    page = browser.new_page(viewport={"width": 1280, "height": 760})
    t = time.perf_counter()
    page.goto(page_url)
    page.wait_for_function("() => window.lookdev && (window.lookdev.ready || window.lookdev.error)", timeout=300_000)
    first = time.perf_counter() - t
    error = page.evaluate("window.lookdev.error")
    if error:
        raise RuntimeError(error)
    return page, first


def _type(page: Any, text: str) -> tuple[float, float, float]:
    """(keystroke to pixels, of which the request, of which the look set and drawn) in ms."""
    page.fill("#prompt", text)
    page.wait_for_function("(t) => window.lookdev.prompt === t", arg=text, timeout=60_000)
    got = page.evaluate("[window.lookdev.keyToPixelsMs, window.lookdev.askMs, window.lookdev.paintMs]")
    return float(got[0]), float(got[1]), float(got[2])


BASELINE = "baseline: one-cube stage"


def main() -> int:
    from playwright.sync_api import sync_playwright

    tmp = Path(tempfile.mkdtemp(prefix="t2m-lookdev-"))
    big = tmp / "set_10000.usdc"
    write_stage(big, 10_000)
    one = tmp / "one_cube.usdc"
    write_stage(one, 1)
    # the same-run baseline: a one-cube stage's first frame is the page's fixed cost (three.js, the environment
    # prefiltered in software GL), which every other first frame below is measured against
    stages = {BASELINE: one, "kitchen sample": ROOT / "samples" / "kitchen" / "kitchen.usda"}
    layout = ROOT.parent / "shared" / "usd_assets" / "intent-vfx" / "scenes" / "teapotScene_layout.usd"
    if layout.exists():
        stages["teapot layout (1,000 teapots: native instances and PointInstancer points)"] = layout
    stages["10,000 meshes"] = big
    firsts: dict[str, float] = {}
    rows: list[tuple[str, str]] = []
    with sync_playwright() as p:
        args = ["--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--no-sandbox"]
        browser = p.chromium.launch(executable_path=shutil.which("chromium"), args=args)
        for name, stage in stages.items():
            # the layout composes ../assets: its root is the folder above its own
            root = stage.parent.parent if stage == layout else stage.parent
            proc, url = _serve(stage, root)
            _warm(url, str(stage.relative_to(root)))
            try:
                page, first = _open(browser, url)
                prims = page.evaluate("window.lookdev.parts.size")
                firsts[name] = first
                ratio = f" ({first / firsts[BASELINE]:.2f}x the baseline)" if name != BASELINE else ""
                rows.append((f"{name}: page opened to first frame ({prims:,} parts)", f"{first:.2f} s{ratio}"))
                env = page.evaluate("window.lookdev.envMs")
                rows.append((f"{name}: of which the studio environment prefiltered", f"{env / 1000:.2f} s"))
                t = page.evaluate("window.lookdev.timings")
                what = f"{name}: the page's module running / the 3D view made (context, environment)"
                rows.append((what, f"{t['moduleMs'] / 1000:.2f} s / {t['viewMs'] / 1000:.2f} s"))
                what = f"{name}: then waiting for the scene / building it / drawing it ({t['drawCalls']:,} draw calls)"
                spent = f"{t['sceneWaitMs'] / 1000:.2f} s / {t['buildMs'] / 1000:.2f} s / {t['drawMs'] / 1000:.2f} s"
                rows.append((what, spent))
                full, quick = (page.evaluate(f"window.lookdev.frameMs(9, {q})") for q in ("false", "true"))
                what = f"{name}: one frame, full / quick resolution (median of 9)"
                rows.append((what, f"{full:.0f} ms / {quick:.0f} ms"))
                if name == "kitchen sample":
                    rows.append(
                        ("software GL detected (no multisampling)", str(page.evaluate("window.lookdev.softwareGL")))
                    )
                    path = next(k for k in page.evaluate("[...window.lookdev.parts.keys()]") if "Refridgerator" in k)
                    where = page.evaluate("(p) => window.lookdev.screenOf(p)", path)
                    page.mouse.click(where["x"], where["y"])
                    # as a person moves from the click to the keyboard: the pick's programs compile meanwhile
                    page.wait_for_function("() => window.lookdev.warmMs !== null", timeout=60_000)
                    warm = page.evaluate("window.lookdev.warmMs")
                    rows.append(("kitchen sample: a pick's look programs compiled (after the click)", f"{warm:.0f} ms"))
                    new = [_type(page, t) for t in PROMPTS]
                    seen = [_type(page, t) for t in PROMPTS]
                    for label, got in (("new", new), ("seen", seen)):
                        key, ask, paint = (statistics.median(g[j] for g in got) for j in range(3))
                        what = (
                            f"keystroke to pixels, {label} prompt (median of 15; of which the request / the look drawn)"
                        )
                        rows.append((what, f"{key:.1f} ms ({ask:.1f} / {paint:.1f} ms)"))
                page.close()
            finally:
                proc.send_signal(signal.SIGINT)
                proc.communicate(timeout=60)
        browser.close()
    print("| measurement | value |\n|---|---|")
    for k, v in rows:
        print(f"| {k} | {v} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
