"""The live lookdev page (app/lookdev_routes.py, app/static/lookdev.js) in a real browser: Debian's Chromium,
headless, WebGL 2 through SwiftShader, driven by Playwright against ``usd-text2mat lookdev`` - pick a prim by
clicking where it is drawn, type a prompt and see its pixels change, apply, save, and compare the saved layer
with what ``assign`` writes for the same prim and prompt (issue 33)."""

from __future__ import annotations

import json
import shutil
import signal
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from pxr import Usd, UsdGeom, UsdShade

from usd_text2mat.app.cli import main

from ..helpers import bound, cube_mesh

EXE = Path(sys.executable).with_name("usd-text2mat")


def _browser() -> Any:
    exe = shutil.which("chromium") or shutil.which("chromium-browser")
    if exe is None:
        pytest.skip("no headless browser: install Debian's 'chromium' package (make test does, as root)")
    sync_api = pytest.importorskip("playwright.sync_api", reason="the dev extra installs playwright")
    return sync_api, exe


@pytest.fixture(scope="module")
def stage_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    d = tmp_path_factory.mktemp("lookdev")
    stage = Usd.Stage.CreateNew(str(d / "room.usda"))
    UsdGeom.SetStageUpAxis(stage, "Y")
    stage.SetDefaultPrim(UsdGeom.Xform.Define(stage, "/World").GetPrim())
    cube_mesh(stage, "/World/Vase", size=1.0, offset=(-1.2, 0, 0))
    cube_mesh(stage, "/World/Lamp", size=1.0, offset=(1.2, 0, 0))
    stage.GetRootLayer().Save()
    return d


@pytest.fixture(scope="module")
def lookdev(stage_dir: Path) -> Iterator[str]:
    proc, url = _serve(stage_dir / "room.usda", stage_dir)
    try:
        yield url
    finally:
        proc.send_signal(signal.SIGINT)
        proc.communicate(timeout=30)


#: Chromium's flags for WebGL 2 through SwiftShader, headless.
SWIFTSHADER = ["--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--no-sandbox"]


def _open(page: Any, url: str, timeout_ms: int = 60_000) -> None:
    """Open the lookdev page and wait until it has drawn its stage, without an error."""
    page.goto(url)
    page.wait_for_function("() => window.lookdev && (window.lookdev.ready || window.lookdev.error)", timeout=timeout_ms)
    assert page.evaluate("window.lookdev.error") is None


def _pixel(page: Any, x: float, y: float) -> list[int]:
    return page.evaluate(
        """([x, y]) => { const c = document.getElementById('view'); const gl = c.getContext('webgl2');
        const r = c.width / c.clientWidth; const px = new Uint8Array(4);
        gl.readPixels(Math.round(x * r), Math.round(c.height - y * r), 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, px);
        return Array.from(px.slice(0, 3)); }""",
        [x, y],
    )


def test_pick_type_apply_save_in_a_real_browser(lookdev: str, stage_dir: Path, tmp_path: Path) -> None:
    sync_api, exe = _browser()
    before = (stage_dir / "room.usda").read_bytes()
    requests: list[str] = []
    with sync_api.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=exe, args=SWIFTSHADER)
        page = browser.new_page(viewport={"width": 1000, "height": 700})
        page.on("request", lambda r: requests.append(r.url))
        _open(page, lookdev)
        where = page.evaluate("window.lookdev.screenOf('/World/Vase')")
        lamp = page.evaluate("window.lookdev.screenOf('/World/Lamp')")
        grey, lamp_before = _pixel(page, where["x"], where["y"]), _pixel(page, lamp["x"], lamp["y"])
        merged = "() => window.lookdev.parts.get('/World/Vase').obj === window.lookdev.parts.get('/World/Lamp').obj"
        assert page.evaluate(merged), "the two boxes (one look each, drawn once) are one merged mesh"
        page.mouse.click(where["x"], where["y"])
        assert page.text_content("#path") == "/World/Vase"
        page.fill("#prompt", "glossy red plastic")
        page.wait_for_function("() => window.lookdev.prompt === 'glossy red plastic'", timeout=30_000)
        red = _pixel(page, where["x"], where["y"])
        assert red[0] > red[2] + 40 and red != grey, (grey, red)
        page.wait_for_function("() => window.lookdev.fullFrame()", timeout=30_000)  # the quick frame refined
        assert _pixel(page, lamp["x"], lamp["y"]) == lamp_before, "only the picked prim takes the look"
        assert page.evaluate("([x, y]) => window.lookdev.pathAt(x, y)", [lamp["x"], lamp["y"]]) == "/World/Lamp"
        # the swatches: the prompt's look and the same words with the next-nearest materials; a click shows one
        page.wait_for_function("() => window.lookdev.candidates.length >= 3", timeout=30_000)
        offered = page.evaluate("window.lookdev.candidates")
        assert offered[0] == "glossy red plastic" and len(set(offered)) == len(offered), offered
        assert page.locator("#candidates div").count() == len(offered)
        page.click("#candidates div:nth-child(2)")
        page.wait_for_function("(p) => window.lookdev.prompt === p", arg=offered[1], timeout=30_000)
        assert page.input_value("#prompt") == offered[1] and page.evaluate("window.lookdev.candidates") == offered
        page.click("#candidates div:nth-child(1)")  # back to the typed look, which Apply records
        page.wait_for_function("() => window.lookdev.prompt === 'glossy red plastic'", timeout=30_000)
        page.click("#apply")
        page.click("#undo")
        assert _pixel(page, where["x"], where["y"]) == grey, "undo restores the look"
        page.click("#redo")
        page.click("#save")
        page.wait_for_function("() => window.lookdev.saved !== null", timeout=60_000)
        saved = page.evaluate("window.lookdev.saved")
        page.click("#crumbs a")  # widen the pick to /World: the boxes' materials are theirs already, none copied
        assert page.text_content("#path") == "/World"
        count = "() => window.lookdev.parts.get('/World/Lamp').obj.material.length"
        assert page.evaluate(count) == 2, "one material for the vase's look, the shared one for the rest"
        browser.close()
    assert "error" not in saved, saved
    assert all(u.startswith(lookdev.split("/lookdev")[0]) for u in requests), "no request leaves the service"
    out = stage_dir / "room.looks.usda"
    assert Path(saved["output"]) == out and (stage_dir / "room.usda").read_bytes() == before
    stage = Usd.Stage.Open(str(out))
    assert bound(stage, "/World/Vase") and not bound(stage, "/World/Lamp")
    # the same layer as `assign` writes for that prim and prompt
    ref = tmp_path / "assign.looks.usda"
    argv = ["assign", str(stage_dir / "room.usda"), "--assign", "/World/Vase=glossy red plastic", "-o", str(ref)]
    assert main([*argv, "--predictor", "retrieval"]) == 0
    assert _looks(out) == _looks(ref)


def _looks(path: Path) -> dict[str, Any]:
    """What a looks layer binds, and the UsdPreviewSurface values of each bound look."""
    stage = Usd.Stage.Open(str(path))
    out: dict[str, Any] = {}
    for name in ("Vase", "Lamp"):
        mat, _ = UsdShade.MaterialBindingAPI(stage.GetPrimAtPath(f"/World/{name}")).ComputeBoundMaterial()
        if not mat:
            continue
        shader = mat.ComputeSurfaceSource()[0]
        values = {i.GetBaseName(): i.Get() for i in shader.GetInputs() if i.Get() is not None}
        out[name] = (str(mat.GetPath()), {k: str(v) for k, v in sorted(values.items())})
    return out


def test_the_page_is_served_from_the_package_under_a_strict_policy(lookdev: str) -> None:
    from urllib.request import urlopen

    base = lookdev.split("#")[0]
    with urlopen(base) as r:
        csp = r.headers["content-security-policy"]
        html = r.read().decode()
    assert "default-src 'none'" in csp and "script-src 'self'" in csp and "http" not in csp
    assert '<script type="module" src="/lookdev/static/lookdev.js">' in html and "https://" not in html
    with urlopen(base.replace("/lookdev", "/lookdev/static/three/three.module.js")) as r:
        assert r.headers["content-type"].startswith("text/javascript")
    for bad in ("../serve.py", "three/LICENSE", "%2e%2e/serve.py"):
        with pytest.raises(Exception) as e:
            urlopen(base.replace("/lookdev", f"/lookdev/static/{bad}"))
        assert getattr(e.value, "code", None) == 404, bad


def _serve(stage: Path, root: Path, *extra: str) -> tuple[subprocess.Popen[str], str]:
    """``usd-text2mat lookdev STAGE --root ROOT`` on a free port: the process and the page's address."""
    proc = subprocess.Popen(
        [str(EXE), "lookdev", str(stage), "--root", str(root), "--port", "0", "--json", "--predictor", "retrieval",
         *extra],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )  # fmt: skip
    assert proc.stdout is not None
    line = proc.stdout.readline()
    if not line:
        raise RuntimeError(f"lookdev did not start: {proc.stderr.read() if proc.stderr else ''}")
    return proc, json.loads(line)["page"]


#: The first part of the scene whose middle is drawn on screen, 9 x 9 pixels of it, hidden by no other prim.
_VISIBLE = """() => { const c = document.getElementById('view'); const ld = window.lookdev;
  const d = [-4, 0, 4];
  const covers = (path, s) => d.every((dx) => d.every((dy) => ld.pathAt(s.x + dx, s.y + dy) === path));
  for (const path of ld.parts.keys()) {
    const s = ld.screenOf(path);
    if (s && s.x > 10 && s.y > 10 && s.x < c.clientWidth - 10 && s.y < c.clientHeight - 10 && covers(path, s))
      return { path, x: s.x, y: s.y };
  }
  return null; }"""

#: Frame the object (the placed instance or gprim) the scene's first part belongs to.
_FRAME_ONE = """() => { const [path, where] = window.lookdev.parts.entries().next().value;
  const inst = where.obj.userData.instances.find((i) => path === i.path || path.startsWith(i.path + '/'));
  return window.lookdev.frame(inst.path); }"""

REAL_STAGES = {
    "kitchen sample": (None, "kitchen", "kitchen.usda", ""),
    "Teapot": ("Teapot", "Teapot", "Teapot.usd", ""),
    "Mini Car Kit": ("USD_Mini_Car_Kit", "USD_Mini_Car_Kit", "assets/vehicles/vehicleVariants.usda", ""),
    "teapot layout": ("intent-vfx", "intent-vfx", "scenes/teapotScene_layout.usd", ""),
}


@pytest.mark.parametrize("name", list(REAL_STAGES))
def test_pick_type_apply_save_on_real_stages(name: str, tmp_path: Path) -> None:
    """On the kitchen sample and the third-party Teapot, Mini Car Kit and instanced teapot layout: click a prim
    drawn on screen, type a look and see its pixels change, apply, save; the saved layer binds what ``assign``
    binds for that prim and prompt, and no input file changes."""
    shared, folder, rel, _ = REAL_STAGES[name]
    if shared is None:
        src = Path(__file__).resolve().parents[2] / "samples" / folder
    else:
        src = Path(__file__).resolve().parents[3] / "shared" / "usd_assets" / shared
        if not src.is_dir():
            pytest.skip(f"integration tier: {src} is absent")
    root = tmp_path / folder
    shutil.copytree(src, root)
    stage = root / rel
    before = {p: p.read_bytes() for p in root.rglob("*") if p.is_file()}
    sync_api, exe = _browser()
    proc, url = _serve(stage, root)
    try:
        with sync_api.sync_playwright() as p:
            browser = p.chromium.launch(executable_path=exe, args=SWIFTSHADER)
            page = browser.new_page(viewport={"width": 1000, "height": 700})
            _open(page, url, 90_000)
            hit = page.evaluate(_VISIBLE)
            if hit is None:  # every prim is small on screen (1,000 teapots): frame one object, as the F key does
                assert page.evaluate(_FRAME_ONE)
                hit = page.evaluate(_VISIBLE)
            assert hit is not None, "no prim drawn on screen"
            old = _pixel(page, hit["x"], hit["y"])
            page.mouse.click(hit["x"], hit["y"])
            assert page.text_content("#path") == hit["path"]
            page.fill("#prompt", "glossy red plastic")
            page.wait_for_function("() => window.lookdev.prompt === 'glossy red plastic'", timeout=30_000)
            red = _pixel(page, hit["x"], hit["y"])
            assert red != old and red[0] > red[2] + 30, (old, red)
            page.click("#apply")
            page.click("#save")
            page.wait_for_function("() => window.lookdev.saved !== null", timeout=90_000)
            saved = page.evaluate("window.lookdev.saved")
            browser.close()
    finally:
        proc.send_signal(signal.SIGINT)
        proc.communicate(timeout=30)
    assert "error" not in saved, saved
    assert {p: p.read_bytes() for p in before} == before, "an input file changed"
    ref = tmp_path / "assign.looks.usda"
    argv = ["assign", str(stage), "--assign", f"{hit['path']}=glossy red plastic", "-o", str(ref)]
    assert main([*argv, "--predictor", "retrieval"]) == 0
    out = Path(saved["output"])
    assert _bindings(out, hit["path"]) == _bindings(ref, hit["path"]) != {}


def _bindings(path: Path, prim: str) -> dict[str, Any]:
    """The looks layer's bindings at and under ``prim``: the bound material and its UsdPreviewSurface values."""
    stage = Usd.Stage.Open(str(path))
    out: dict[str, Any] = {}
    start = stage.GetPrimAtPath(prim)
    for p in Usd.PrimRange(start, Usd.TraverseInstanceProxies()):
        mat, _ = UsdShade.MaterialBindingAPI(p).ComputeBoundMaterial()
        if not mat or not (p.IsA(UsdGeom.Gprim) or p.IsA(UsdGeom.Subset)):
            continue
        shader = mat.ComputeSurfaceSource()[0]
        values = {i.GetBaseName(): str(i.Get()) for i in shader.GetInputs() if i.Get() is not None}
        out[str(p.GetPath())] = (mat.GetPrim().GetName(), dict(sorted(values.items())))
    return out


def test_with_a_token_the_browser_signs_in_once_and_the_token_is_in_no_url(stage_dir: Path) -> None:
    """``lookdev --token``: the page answers 401 with a Basic challenge; signed in (any user name, the token as the
    password) the page loads the stage and previews a look - every request carrying the token in its header,
    none in its URL; a wrong password is refused."""
    from urllib.error import HTTPError
    from urllib.request import urlopen

    sync_api, exe = _browser()
    token = "lookdev-test-token-42"
    proc, url = _serve(stage_dir / "room.usda", stage_dir, "--token", token)
    requests: list[str] = []
    try:
        with pytest.raises(HTTPError) as refused:
            urlopen(url.split("#")[0])
        assert refused.value.code == 401 and refused.value.headers["www-authenticate"].startswith("Basic realm=")
        with sync_api.sync_playwright() as p:
            browser = p.chromium.launch(executable_path=exe, args=SWIFTSHADER)
            for credentials in (None, {"username": "me", "password": token + "x"}):  # no sign-in, a wrong one
                try:  # Chromium either shows the 401 or gives up on the challenge
                    got = browser.new_context(http_credentials=credentials).new_page().goto(url)
                    assert got is not None and got.status == 401, credentials
                except sync_api.Error as e:
                    assert "ERR_INVALID_AUTH_CREDENTIALS" in str(e), e
            page = browser.new_context(http_credentials={"username": "me", "password": token}).new_page()
            page.on("request", lambda r: requests.append(r.url))
            _open(page, url)
            where = page.evaluate("window.lookdev.screenOf('/World/Lamp')")
            page.mouse.click(where["x"], where["y"])
            page.fill("#prompt", "brushed copper")
            page.wait_for_function("() => window.lookdev.prompt === 'brushed copper'", timeout=30_000)
            browser.close()
    finally:
        proc.send_signal(signal.SIGINT)
        proc.communicate(timeout=30)
    assert any("/v1/predict" in u for u in requests) and any("/v1/scene" in u for u in requests)
    assert not any(token in u for u in requests), "the token is in no URL"


def test_f_frames_the_point_that_was_clicked_in_a_point_instancer(tmp_path: Path) -> None:
    """A PointInstancer's points share their prototype gprim's path; a click remembers which point it hit, so
    framing the pick looks at that point, not at the first one."""
    from pxr import Gf, Vt

    stage = Usd.Stage.CreateNew(str(tmp_path / "scatter.usda"))
    stage.SetDefaultPrim(UsdGeom.Xform.Define(stage, "/World").GetPrim())
    pi = UsdGeom.PointInstancer.Define(stage, "/World/Scatter")
    proto = UsdGeom.Xform.Define(stage, "/World/Scatter/Prototypes/Box")
    cube_mesh(stage, "/World/Scatter/Prototypes/Box/Body")
    pi.CreatePrototypesRel().SetTargets([proto.GetPath()])
    pi.CreateProtoIndicesAttr(Vt.IntArray([0, 0]))
    pi.CreatePositionsAttr(Vt.Vec3fArray([Gf.Vec3f(0, 0, 0), Gf.Vec3f(6, 0, 0)]))
    stage.GetRootLayer().Save()
    sync_api, exe = _browser()
    proc, url = _serve(tmp_path / "scatter.usda", tmp_path)
    try:
        with sync_api.sync_playwright() as p:
            browser = p.chromium.launch(executable_path=exe, args=SWIFTSHADER)
            page = browser.new_page(viewport={"width": 1000, "height": 700})
            _open(page, url)
            clicked = None
            for y in range(60, 640, 20):  # find the second point on screen and click it
                for x in range(40, 640, 20):
                    if page.evaluate("([x, y]) => window.lookdev.pathAt(x, y)", [x, y]) is None:
                        continue
                    page.mouse.click(x, y)
                    if page.evaluate("window.lookdev.pickedInstance()") == 1:
                        clicked = (x, y)
                        break
                if clicked:
                    break
            assert clicked is not None, "the second point was not found on screen"
            assert page.text_content("#path") == "/World/Scatter/Prototypes/Box/Body"
            assert page.evaluate("window.lookdev.frame('/World/Scatter/Prototypes/Box/Body')")
            target = page.evaluate("window.lookdev.target()")
            browser.close()
    finally:
        proc.send_signal(signal.SIGINT)
        proc.communicate(timeout=30)
    assert abs(target[0] - 6.0) < 0.01 and abs(target[1]) < 0.01 and abs(target[2]) < 0.01, target
