"""The HTML review report: self-contained, escaped, and working in a real browser (headless Chromium)."""

from __future__ import annotations

import re
import shutil
import subprocess
from html.parser import HTMLParser
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from usd_text2mat.app.apply_file import ApplyOptions, apply_file
from usd_text2mat.render.report import ReportImages, report_html
from usd_text2mat.usd.apply_report import ApplyFileReport, ApplyReport, BindingRow, UnmatchedRow
from usd_text2mat.usd.author import MainSurface
from usd_text2mat.usd.scene_buffers import SceneBuffers, SceneMesh

from ..conftest import ROOT

KITCHEN = ROOT / "samples" / "kitchen"


def chromium() -> str:
    exe = shutil.which("chromium") or shutil.which("chromium-browser") or shutil.which("google-chrome")
    if exe is None:
        pytest.skip("no headless browser: install Debian's 'chromium' package (make test does, as root)")
    return exe


def browse(page: Path, *args: str, fragment: str = "") -> subprocess.CompletedProcess[str]:
    cmd = [chromium(), "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run"]
    return subprocess.run([*cmd, *args, page.as_uri() + fragment], capture_output=True, text=True, timeout=120)


class Rows(HTMLParser):
    """Rows of ``#bindings``' body: (hidden, text)."""

    def __init__(self) -> None:
        super().__init__()
        self.rows: list[list[Any]] = []
        self.shown = ""
        self._in_table = self._in_body = self._in_shown = False

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        a = dict(attrs)
        if tag == "table" and a.get("id") == "bindings":
            self._in_table = True
        elif self._in_table and tag == "tbody":
            self._in_body = True
        elif self._in_body and tag == "tr":
            self.rows.append(["hidden" in a, ""])
        elif tag == "span" and a.get("id") == "shown":
            self._in_shown = True

    def handle_endtag(self, tag: str) -> None:
        if tag == "table":
            self._in_table = self._in_body = False
        if tag == "span":
            self._in_shown = False

    def handle_data(self, data: str) -> None:
        if self._in_body and self.rows:
            self.rows[-1][1] += data
        if self._in_shown:
            self.shown += data


def _row(prim: str, mention: str, prompt: str, material: str, why: str = "same word") -> BindingRow:
    return BindingRow(prim, mention, 0, prompt, material, 1.0, prim, "weakerThanDescendants", why, None)


@pytest.fixture(scope="module")
def kitchen_report(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, Any]]:
    out = tmp_path_factory.mktemp("report")
    text = (KITCHEN / "description.txt").read_text()
    opts = ApplyOptions(str(KITCHEN / "kitchen.usda"), str(out / "k.looks.usda"), text, html=str(out / "k.html"))
    res = apply_file(opts)
    return out / "k.html", res.report.to_json_dict()


def test_report_lists_every_binding_and_unmatched_mention(kitchen_report: tuple[Path, dict[str, Any]]) -> None:
    page, doc = kitchen_report
    html = page.read_text()
    rows = Rows()
    rows.feed(html)
    assert len(rows.rows) == len(doc["bindings"]) > 5
    for b in doc["bindings"]:
        assert b["prim"] in html and b["why"].replace("'", "&#x27;") in html
    for u in doc["unmatched"]:
        assert u["reason"].replace("'", "&#x27;") in html
    assert doc["html"] == str(page)


def test_report_is_self_contained(kitchen_report: tuple[Path, dict[str, Any]]) -> None:
    html = kitchen_report[0].read_text()
    assert not re.search(r"""(src|href)\s*=\s*["']?(https?:)?//""", html)  # no CDN, no remote image
    assert "<link" not in html
    imgs = re.findall(r'src="data:image/png;base64,', html)
    assert len(imgs) >= 2  # swatches (and the preview where GL renders)


def test_report_escapes_what_users_wrote() -> None:
    evil = "</script><script>alert(1)</script><img src=x onerror=alert(2)>"
    doc = ApplyFileReport(
        ApplyReport(
            bindings=[_row("/World/A", evil, evil, "/World/Looks/X", why=evil)],
            unmatched=[UnmatchedRow(sentence=0, text=evil, reason=evil)],
        ),
        stage=evil,
        output=None,
    )
    html = report_html(doc, ReportImages())

    class Tags(HTMLParser):
        def __init__(self) -> None:
            super().__init__()
            self.tags: list[tuple[str, dict[str, str | None]]] = []
            self.text = ""

        def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
            self.tags.append((tag, dict(attrs)))

        def handle_data(self, data: str) -> None:
            self.text += data

    t = Tags()
    t.feed(html)
    assert [tag for tag, _ in t.tags].count("script") == 2  # the JSON data island and the page script
    assert not any("onerror" in attrs for _, attrs in t.tags) and not any(tag == "img" for tag, _ in t.tags)
    assert evil in t.text  # shown as text


def test_report_filters_in_a_real_browser(kitchen_report: tuple[Path, dict[str, Any]]) -> None:
    page, doc = kitchen_report
    r = browse(page, "--dump-dom", fragment="#filter=oak")
    assert r.returncode == 0, r.stderr[-2000:]
    rows = Rows()
    rows.feed(r.stdout)
    assert len(rows.rows) == len(doc["bindings"])
    shown = [text for hidden, text in rows.rows if not hidden]
    want = [b for b in doc["bindings"] if "oak" in " ".join(str(v) for v in b.values()).lower()]
    assert 0 < len(shown) < len(rows.rows)
    assert all("oak" in t.lower() for t in shown)
    assert rows.shown == f"{len(shown)} of {len(doc['bindings'])} shown"
    assert len(shown) >= len([b for b in want if "oak" in b["prompt"]])
    plain = browse(page, "--dump-dom")
    every = Rows()
    every.feed(plain.stdout)
    assert not any(hidden for hidden, _ in every.rows) and every.shown.startswith(f"{len(doc['bindings'])} of")


def test_report_renders_in_a_real_browser(kitchen_report: tuple[Path, dict[str, Any]], tmp_path: Path) -> None:
    from PIL import Image

    page, _ = kitchen_report
    shot = tmp_path / "shot.png"
    r = browse(page, f"--screenshot={shot}", "--window-size=1280,1400", "--hide-scrollbars")
    assert r.returncode == 0 and shot.is_file(), r.stderr[-2000:]
    img = np.asarray(Image.open(shot).convert("RGB"), np.float32)
    assert img.shape[:2] == (1400, 1280)
    assert img.std() > 20  # not a blank page
    assert len(np.unique((img[::8, ::8] // 16).reshape(-1, 3), axis=0)) > 40  # text, table, images


def test_a_bindings_key_values_name_its_lobes() -> None:
    from usd_text2mat.core.params import MaterialParams
    from usd_text2mat.render.report import _key_values

    syrup = MaterialParams(transmission_weight=1.0, transmission_color=(0.86, 0.55, 0.15)).to_dict()
    neon = MaterialParams(emission_luminance=1000.0, emission_color=(1.0, 0.15, 0.03)).to_dict()
    assert "tint (0.86, 0.55, 0.15)" in _key_values(syrup) and "trans 1.00" in _key_values(syrup)
    assert "glow 1000 nits" in _key_values(neon) and "tint" not in _key_values(neon)


def test_a_look_bound_many_times_inlines_its_swatch_once() -> None:
    """Issue 22: the layout's 494 teapots made an 11 MB report (a swatch per row); each look's swatch is inlined
    once and later rows point at it (the page script fills them in)."""
    png = b"\x89PNG\r\n\x1a\n" + b"x" * 4000
    rows = [_row(f"/Scene/teapot{i:03d}", "teapots", "red enamel", "/Scene/Looks/Red_Enamel") for i in range(300)]
    report = ApplyFileReport(ApplyReport(bindings=rows), stage="layout.usda", output=None)
    html = report_html(report, ReportImages(swatches={"/Scene/Looks/Red_Enamel": png}))
    assert html.count("data:image/png;base64,") == 1 and html.count('data-swatch="sw-0"') == 299
    assert len(html) < 200_000


def test_the_main_surface_choice_and_its_runner_up_are_shown() -> None:
    main = MainSurface(object="/Car", look="/Car/mtl/red", share=0.55, runner_up="/Car/mtl/grey", runner_up_share=0.17)
    doc = ApplyFileReport(ApplyReport(main_surfaces=[main]), stage="car.usda", output=None)
    html = report_html(doc, ReportImages())
    section = html[html.index("<h2>Main surfaces</h2>") : html.index("<h2>Parts kept</h2>")]
    assert all(x in section for x in ("/Car/mtl/red", "55%", "/Car/mtl/grey", "17%"))


def test_report_3d_view_opens_offline_and_shows_a_binding_in_a_real_browser(
    kitchen_report: tuple[Path, dict[str, Any]],
) -> None:
    """The report's 3D view draws the stage with its new looks in Chromium (SwiftShader WebGL 2) from the file
    alone - every request it makes is to the file itself or a data: URL - and a click on a bound prim shows the
    look bound there and why."""
    page_path, doc = kitchen_report
    exe = chromium()
    sync_api = pytest.importorskip("playwright.sync_api", reason="the dev extra installs playwright")
    requests: list[str] = []
    with sync_api.sync_playwright() as p:
        args = ["--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--no-sandbox"]
        browser = p.chromium.launch(executable_path=exe, args=args)
        page = browser.new_page(viewport={"width": 1200, "height": 900})
        page.on("request", lambda r: requests.append(r.url))
        page.goto(page_path.as_uri())
        page.wait_for_function("() => window.report3d && (window.report3d.ready || window.report3d.error)",
                               timeout=90_000)  # fmt: skip
        assert page.evaluate("window.report3d.error") is None
        page.evaluate("document.getElementById('view3d').scrollIntoView()")
        hit = page.evaluate(
            """(prims) => { const v = window.report3d; const c = document.getElementById('view3d');
            for (const prim of prims) for (const path of v.parts.keys()) {
              if (path !== prim && !path.startsWith(prim + '/')) continue;
              const s = v.screenOf(path);
              if (s && s.x > 4 && s.y > 4 && s.x < c.clientWidth - 4 && s.y < c.clientHeight - 4
                  && v.pathAt(s.x, s.y) === path) return { prim, path, x: s.x, y: s.y };
            } return null; }""",
            [b["prim"] for b in doc["bindings"] if b["material"]],
        )
        assert hit is not None, "no bound prim drawn on screen"
        box = page.locator("#view3d").bounding_box()
        assert box is not None
        page.mouse.click(box["x"] + hit["x"], box["y"] + hit["y"])
        info = page.evaluate("window.report3d.info")
        text = page.text_content("#picked3d") or ""
        browser.close()
    assert all(u.startswith(("file:", "data:")) for u in requests), [u[:80] for u in requests]
    bound = {b["prim"]: b for b in doc["bindings"] if b["material"]}
    deepest = max((p for p in bound if hit["path"] == p or hit["path"].startswith(p + "/")), key=len)
    assert info["prim"] == deepest and info["material"] == bound[deepest]["material"]
    assert hit["path"] in text and bound[deepest]["material"] in text


def test_the_3d_view_is_left_out_over_its_budget() -> None:
    from usd_text2mat.render.report import SCENE_BUDGET_BYTES, view3d_html

    def scene(floats: int) -> SceneBuffers:
        corners = np.arange(floats // 3 * 3, dtype=np.float32).reshape(-1, 3)  # each corner its own vertex
        mesh = SceneMesh(corners, None, [], [("/A", [1.0] * 16)])
        return SceneBuffers("Y", [mesh], 1)

    html = view3d_html(scene(9))
    assert '<script type="importmap">' in html and 'id="scene-data"' in html and "t2m-three-core" in html
    big = scene(3 * 2**20).to_json_dict()["meshes"][0]
    assert scene(3 * 2**20).geometry_bytes == len(big["positions"]) + len(big["indices"])
    html = view3d_html(scene(SCENE_BUDGET_BYTES // 4 * 3 // 4 * 4 + 3000))
    assert "3D view left out" in html and "importmap" not in html
    assert "no 3D view" in view3d_html(None)
    assert "IndexError: &lt;x&gt;" in view3d_html("IndexError: <x>")  # why it could not be read, escaped


def test_the_3d_view_keeps_the_parts_that_kept_their_look(tmp_path: Path) -> None:
    """A restyled object's parts that keep their own look (override main) are drawn with it, not the new look."""
    from pxr import Gf, Sdf, Usd, UsdGeom, UsdShade

    from ..helpers import cube_mesh

    stage = Usd.Stage.CreateNew(str(tmp_path / "lamp.usda"))
    stage.SetDefaultPrim(UsdGeom.Xform.Define(stage, "/World").GetPrim())
    UsdGeom.Xform.Define(stage, "/World/Lamp")
    cube_mesh(stage, "/World/Lamp/Base", size=2.0)
    cube_mesh(stage, "/World/Lamp/Shade", size=1.0, offset=(0, 2, 0))
    mat = UsdShade.Material.Define(stage, "/World/Looks/Red")
    ps = UsdShade.Shader.Define(stage, "/World/Looks/Red/PS")
    ps.CreateIdAttr("UsdPreviewSurface")
    ps.CreateInput("diffuseColor", Sdf.ValueTypeNames.Color3f).Set(Gf.Vec3f(0.9, 0.02, 0.02))
    mat.CreateSurfaceOutput().ConnectToSource(ps.ConnectableAPI().CreateOutput("surface", Sdf.ValueTypeNames.Token))
    UsdShade.MaterialBindingAPI.Apply(stage.GetPrimAtPath("/World/Lamp/Shade")).Bind(mat)
    stage.GetRootLayer().Save()
    page_path = tmp_path / "lamp.html"
    opts = ApplyOptions(str(tmp_path / "lamp.usda"), str(tmp_path / "lamp.looks.usda"), "The lamp is brushed brass.",
                        html=str(page_path), predictor="retrieval")  # fmt: skip
    doc = apply_file(opts).report.to_json_dict()
    assert [k["part"] for k in doc["kept_parts"]] == ["/World/Lamp/Shade"], doc["kept_parts"]
    exe = chromium()
    sync_api = pytest.importorskip("playwright.sync_api", reason="the dev extra installs playwright")
    with sync_api.sync_playwright() as p:
        args = ["--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--no-sandbox"]
        browser = p.chromium.launch(executable_path=exe, args=args)
        page = browser.new_page(viewport={"width": 1200, "height": 900})
        page.goto(page_path.as_uri())
        page.wait_for_function("() => window.report3d && (window.report3d.ready || window.report3d.error)",
                               timeout=90_000)  # fmt: skip
        assert page.evaluate("window.report3d.error") is None
        shade = page.evaluate("window.report3d.colorOf('/World/Lamp/Shade')")
        base = page.evaluate("window.report3d.colorOf('/World/Lamp/Base')")
        browser.close()
    assert shade[0] > 0.8 and shade[1] < 0.1 and shade[2] < 0.1, shade  # still its own red
    assert base[1] > 0.2 and base != shade, base  # the brushed brass
