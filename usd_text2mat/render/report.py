"""The HTML review report of one ``apply`` run (``apply --html``, ``/v1/apply`` with ``"html": true``).

One self-contained file: images are inlined as ``data:`` URIs, the script and styles are inline, nothing is
fetched (it opens offline). It shows a 3D view of the stage with its new looks (the lookdev page's three.js
modules inlined as ``data:`` URLs behind an import map, the scene as a data island: click a prim to see its
binding and why; left out above :data:`SCENE_BUDGET_BYTES` of geometry), the before/after preview, a table of
every binding (prim, mention, prompt, look, swatch, key values, why this prim) that filters by text and sorts by
column, every unmatched sentence and mention with its reason, conflicts, parts kept, notes and validation
findings.

A filter can be given in the address (``report.html#filter=copper``), so a link can open it pre-filtered.
"""

from __future__ import annotations

import base64
import html
import io
import json
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..core.errors import Text2MatError
from ..core.params import KIND_THRESHOLD
from ..core.resources import WEB_DIR
from ..usd.apply_report import ApplyFileReport
from ..usd.scene_buffers import SceneBuffers
from .stage_preview import render_stage, swatch_tiles

__all__ = ["SCENE_BUDGET_BYTES", "ReportImages", "report_html", "report_images", "view3d_html"]

#: The most geometry (base64 bytes of positions, normals and indices) a report's 3D view inlines; above it the view
#: is left out and the report says so. The view's modules (three.js) add about 2.9 MB to every report that has one.
SCENE_BUDGET_BYTES = 24 * 1024 * 1024
#: The modules of the 3D view: import-map name -> (file under ``app/static``, its relative imports -> their names).
_MODULES = {
    "t2m-three-core": ("three/three.core.js", {}),
    "t2m-three": ("three/three.module.js", {"./three.core.js": "t2m-three-core"}),
    "t2m-orbit": ("three/addons/OrbitControls.js", {"../three.module.js": "t2m-three"}),
    "t2m-studio": ("studio.js", {"./three/three.module.js": "t2m-three"}),
    "t2m-looks": ("looks.js", {"./three/three.module.js": "t2m-three"}),
    "t2m-scene": (
        "scene.js",
        {
            "./three/three.module.js": "t2m-three",
            "./three/addons/OrbitControls.js": "t2m-orbit",
            "./studio.js": "t2m-studio",
        },
    ),
    "t2m-report3d": ("report3d.js", {"./looks.js": "t2m-looks", "./scene.js": "t2m-scene"}),
}


@dataclass
class ReportImages:
    """PNG bytes the report inlines: the side-by-side before/after preview, and one swatch per look path."""

    preview: bytes | None = None
    swatches: dict[str, bytes] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)


def _png(img: np.ndarray) -> bytes:
    from PIL import Image

    buf = io.BytesIO()
    Image.fromarray(img).save(buf, format="PNG", optimize=True)
    return buf.getvalue()


def report_images(
    report: ApplyFileReport,
    before: Any = None,
    after: Any = None,
    size: tuple[int, int] = (640, 480),
    swatch: int = 64,
) -> ReportImages:
    """Render what the report shows: ``before``/``after`` are composed stages (either may be ``None``), the
    swatches come from the report's looks. What cannot be rendered here is said in ``notes``."""

    out = ReportImages()
    if after is not None:
        try:
            w, h = size
            shot = render_stage(after, w, h)
            right = shot.color
            if shot.camera:
                out.notes.append(f"preview rendered from the stage's camera {shot.camera}")
            if before is not None:
                left = render_stage(before, w, h, camera=shot.camera or "frame").color
                right = np.concatenate([left, np.full((h, 6, 3), 255, np.uint8), right], axis=1)
            out.preview = _png(right)
        except Text2MatError as e:
            out.notes.append(f"no preview: {e}")
    looks = report.decisions.materials
    if looks:
        try:
            # with a GL preview drawn, the swatches come from the same renderer (and torch is not imported for them)
            renderer = "gl" if out.preview else "auto"
            for look, tile in zip(looks, swatch_tiles([m.prediction for m in looks], swatch, renderer), strict=True):
                out.swatches[look.path] = _png(tile)
        except Text2MatError as e:
            out.notes.append(f"no swatches: {e}")
    return out


def _img(png: bytes | None, alt: str, cls: str = "") -> str:
    if not png:
        return ""
    data = base64.b64encode(png).decode("ascii")
    return f'<img class="{cls}" alt="{html.escape(alt)}" src="data:image/png;base64,{data}">'


def _e(x: Any) -> str:
    return html.escape("" if x is None else str(x))


def _key_values(params: Mapping[str, Any]) -> str:
    bc = params.get("base_color") or [0, 0, 0]
    bits = [
        f"colour ({', '.join(f'{float(c):.2f}' for c in bc)})",
        f"metal {float(params.get('base_metalness', 0)):.2f}",
        f"rough {float(params.get('specular_roughness', 0)):.2f}",
    ]
    for key, label in (("coat_weight", "coat"), ("transmission_weight", "trans"), ("subsurface_weight", "sss")):
        if float(params.get(key, 0)) >= 0.05:
            bits.append(f"{label} {float(params[key]):.2f}")
    if params.get("transmission_color") and float(params.get("transmission_weight", 0)) >= KIND_THRESHOLD:
        bits.append(f"tint ({', '.join(f'{float(c):.2f}' for c in params['transmission_color'])})")
    if float(params.get("emission_luminance", 0)) > 0:
        bits.append(f"glow {float(params['emission_luminance']):.4g} nits")
    if float(params.get("thin_film_weight", 0)) >= 0.05:
        bits.append(f"thin film {float(params.get('thin_film_thickness', 0.5)):.2f} um")
    return ", ".join(bits)


def _table(headers: Sequence[str], rows: Sequence[Sequence[str]], table_id: str, empty: str) -> str:
    if not rows:
        return f'<p class="empty" id="{table_id}-empty">{_e(empty)}</p>'
    head = "".join(f'<th data-col="{i}" title="sort">{_e(h)}</th>' for i, h in enumerate(headers))
    body = "".join("<tr>" + "".join(f"<td>{c}</td>" for c in r) + "</tr>" for r in rows)
    return f'<table id="{table_id}" class="sortable"><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>'


_STYLE = """
body{font:14px/1.45 system-ui,-apple-system,Segoe UI,sans-serif;margin:24px;color:#1d1f23;background:#fafafb}
h1{font-size:20px;margin:0 0 4px}h2{font-size:16px;margin:28px 0 8px}.meta{color:#555;margin-bottom:12px}
.preview{max-width:100%;border:1px solid #ccc}
#view3d{width:100%;height:480px;display:block;border:1px solid #ccc}
.sw{width:48px;height:48px;border-radius:4px;vertical-align:middle}
table{border-collapse:collapse;width:100%;background:#fff}th,td{border:1px solid #ddd;padding:4px 6px;text-align:left;
vertical-align:top}th{background:#eef0f3;cursor:pointer;user-select:none}th.asc:after{content:" \\25B2"}
th.desc:after{content:" \\25BC"}.path{font-family:ui-monospace,Menlo,monospace;font-size:12px;word-break:break-all}
#bindings td:first-child{max-width:28em}#bindings td:nth-child(6){min-width:14em}
#filter{font-size:14px;padding:4px 8px;width:320px}.count{color:#555;margin-left:8px}.empty{color:#666}
.summary span{display:inline-block;margin-right:16px}ul{margin:4px 0}
"""

_SCRIPT = """
(function(){
  document.querySelectorAll('img[data-swatch]').forEach(function(im){
    var src=document.getElementById(im.dataset.swatch); if(src){im.src=src.src;}
  });
  var input=document.getElementById('filter'), table=document.getElementById('bindings'),
      count=document.getElementById('shown');
  function apply(){
    if(!table){return;}
    var q=input.value.toLowerCase(), n=0;
    table.tBodies[0].querySelectorAll('tr').forEach(function(tr){
      var hit=!q||tr.textContent.toLowerCase().indexOf(q)>=0; tr.hidden=!hit; if(hit){n++;}
    });
    count.textContent=n+' of '+table.tBodies[0].rows.length+' shown';
  }
  input.addEventListener('input',apply);
  var m=/(?:^#|&)filter=([^&]*)/.exec(location.hash); if(m){input.value=decodeURIComponent(m[1]);}
  document.querySelectorAll('table.sortable').forEach(function(t){
    t.querySelectorAll('th').forEach(function(th){
      th.addEventListener('click',function(){
        var col=+th.dataset.col, asc=!th.classList.contains('asc'), rows=[].slice.call(t.tBodies[0].rows);
        t.querySelectorAll('th').forEach(function(h){h.classList.remove('asc','desc');});
        th.classList.add(asc?'asc':'desc');
        rows.sort(function(a,b){
          var x=a.cells[col].textContent.trim(), y=b.cells[col].textContent.trim(), fx=parseFloat(x), fy=parseFloat(y);
          var c=(!isNaN(fx)&&!isNaN(fy))?fx-fy:x.localeCompare(y); return asc?c:-c;
        });
        rows.forEach(function(r){t.tBodies[0].appendChild(r);});
      });
    });
  });
  apply();
})();
"""


def _binding_rows(report: ApplyFileReport, images: ReportImages) -> list[list[str]]:
    mats = {m.path: m for m in report.decisions.materials}
    rows = []
    swatch_ids: dict[str, str] = {}  # a look's swatch is inlined once; later rows point at it (a layout has 494)
    for b in report.decisions.bindings:
        mat = mats.get(str(b.material))
        look = str(b.material or "").rsplit("/", 1)[-1]
        key = str(b.material)
        if key in swatch_ids:
            swatch = f'<img class="sw" alt="swatch of {_e(look)}" data-swatch="{swatch_ids[key]}">'
        else:
            swatch = _img(images.swatches.get(key), f"swatch of {look}", "sw")
            if swatch:
                swatch_ids[key] = f"sw-{len(swatch_ids)}"
                swatch = swatch.replace("<img ", f'<img id="{swatch_ids[key]}" ', 1)
        rows.append(
            [
                f'<span class="path">{_e(b.prim)}</span>',
                _e(b.mention),
                _e(b.prompt),
                _e(look),
                swatch,
                _e(_key_values(mat.prediction.params.to_dict() if mat else {})),
                f"{_e(b.why)} (score {_e(b.score)})",
            ]
        )
    return rows


def _unmatched_rows(report: ApplyFileReport) -> list[list[str]]:
    return [
        [
            _e(u.sentence),
            _e(u.mention or u.text),
            _e(u.prompt),
            _e(u.reason),
            _e(", ".join(f"{n.prim} ({n.score})" for n in u.nearest)),
        ]
        for u in report.decisions.unmatched
    ]


def _main_rows(report: ApplyFileReport) -> list[list[str]]:
    return [
        [
            _e(m.object),
            _e(m.look or "(no look)"),
            _e(f"{float(m.share):.0%}"),
            _e(m.runner_up or "-"),
            _e(f"{float(m.runner_up_share):.0%}" if m.runner_up else "-"),
        ]
        for m in report.decisions.main_surfaces
    ]


def _findings(report: ApplyFileReport) -> list[str]:
    findings = list(report.validation_errors or []) + list(report.warnings)
    findings += [
        f"physics [{f.severity}] {f.rule}: {f.material} {f.input} = {f.value}: {f.message}"
        + f" (expected {f.expected}; {f.source})"
        for f in report.physics or []
    ]
    return findings


#: A module's relative import specifiers: ``from './x.js'``, ``import './x.js'``, ``import('./x.js')``.
_RELATIVE_IMPORT = re.compile(r"""(?:\bfrom|\bimport)\s*\(?\s*['"](\.{1,2}/[^'"]+)['"]""")


def _module_url(name: str, imports: dict[str, str]) -> str:
    """A module file as a ``data:`` URL, its relative imports renamed to import-map names. Each listed import must
    be there and no other relative import may be left (a data: URL has no folder to resolve one against): an
    upgraded three.js that moved one fails here, not in a browser."""
    text = (WEB_DIR / name).read_text(encoding="utf-8")
    for old, new in imports.items():
        quoted = [f"'{old}'", f'"{old}"']
        if not any(q in text for q in quoted):
            raise Text2MatError(f"3D view module {name}: expected an import of {old!r}, found none")
        for q in quoted:
            text = text.replace(q, f"'{new}'")
    left = sorted(set(_RELATIVE_IMPORT.findall(text)))
    if left:
        raise Text2MatError(f"3D view module {name}: relative imports {left} have no import-map name; expected none")
    return "data:text/javascript;base64," + base64.b64encode(text.encode("utf-8")).decode("ascii")


def _island(doc: Any) -> str:
    """JSON for a ``<script type="application/json">`` island: no "<", ">" or "&" that could close or open a tag."""
    return json.dumps(doc, sort_keys=True).replace("<", "\\u003c").replace(">", "\\u003e").replace("&", "\\u0026")


def view3d_html(scene: SceneBuffers | str | None) -> str:
    """The report's 3D view: a canvas, the scene island and the modules behind an import map - or a note of why
    there is none (``scene`` a string: why it could not be read; more geometry than :data:`SCENE_BUDGET_BYTES`)."""
    if scene is None or isinstance(scene, str):
        return f'<p class="empty">no 3D view: {_e(scene or "the stage was not read for one")}</p>'
    size = scene.geometry_bytes
    if size > SCENE_BUDGET_BYTES:
        mb = SCENE_BUDGET_BYTES / 2**20
        return f'<p class="empty">3D view left out: {size / 2**20:.1f} MB of geometry, over its {mb:.0f} MB budget</p>'
    imports = {name: _module_url(path, renames) for name, (path, renames) in _MODULES.items()}
    return f"""<p>Drag to turn, scroll to zoom; click a prim to see its binding.
 <span id="picked3d" class="count">click a prim</span></p>
<canvas id="view3d"></canvas>
<script type="application/json" id="scene-data">{_island(scene.to_json_dict())}</script>
<script type="importmap">{json.dumps({"imports": imports})}</script>
<script type="module">import 't2m-report3d';</script>"""


def report_html(
    report: ApplyFileReport,
    images: ReportImages | None = None,
    title: str | None = None,
    scene: SceneBuffers | str | None = None,
) -> str:
    """The report page for one ``apply`` (:class:`~usd_text2mat.usd.apply_report.ApplyFileReport`); ``scene`` is
    the stage's drawable geometry (:func:`usd_text2mat.usd.scene_buffers.scene_buffers`), drawn with the run's
    new looks by :func:`view3d_html`, or why it could not be read."""
    images = images or ReportImages()
    d = report.decisions
    rows = _binding_rows(report, images)
    unmatched = _unmatched_rows(report)
    kept = [[_e(k.object), _e(k.part), _e(k.material), _e(k.area)] for k in d.kept_parts]
    mains = _main_rows(report)
    findings = _findings(report)

    def bullet(items: Sequence[Any], empty: str) -> str:
        if not items:
            return f'<p class="empty">{_e(empty)}</p>'
        return "<ul>" + "".join(f"<li>{_e(x)}</li>" for x in items) + "</ul>"

    stage = report.stage
    title = title or f"usd_text2mat apply report: {stage}"
    preview = (
        _img(images.preview, "before (left) and after (right)", "preview")
        if images.preview
        else f'<p class="empty">{_e("; ".join(images.notes) or "no preview rendered")}</p>'
    )
    summary = "".join(
        [
            f'<span id="n-bindings">{len(rows)} bindings</span><span>{len({m.path for m in d.materials})} looks</span>',
            f'<span id="n-unmatched">{len(unmatched)} unmatched</span>',
            f"<span>{len(d.conflicts)} conflicts</span>",
        ]
    )
    data = _island(report.to_json_dict())
    headers = ["prim", "mention", "prompt", "look", "swatch", "key values", "why this prim"]
    return f"""<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>{_e(title)}</title>
<meta name="viewport" content="width=device-width, initial-scale=1"><style>{_STYLE}</style></head>
<body>
<h1>{_e(title)}</h1>
<div class="meta">output: {_e(report.output or "(not written)")}</div>
<div class="summary">{summary}</div>
<h2>In 3D, after</h2>
{view3d_html(scene)}
<h2>Before / after</h2>
{preview}
<h2>Bindings</h2>
<p><input id="filter" type="search" placeholder="filter bindings (prim, mention, prompt, look...)"
 aria-label="filter bindings"><span class="count" id="shown"></span></p>
{_table(headers, rows, "bindings", "no bindings")}
<h2>Unmatched sentences and mentions</h2>
{_table(["sentence", "mention / text", "prompt", "reason", "nearest prims"], unmatched, "unmatched", "none")}
<h2>Conflicts</h2>
{bullet(d.conflicts, "none")}
<h2>Main surfaces</h2>
<p>A whole object's new look goes on the parts whose look covers most of its visible surface; name a part to
restyle another.</p>
{_table(["object", "restyled look", "visible share", "runner-up", "its share"], mains, "mains", "none")}
<h2>Parts kept</h2>
{_table(["object", "part", "material", "area"], kept, "kept", "none")}
<h2>Validation findings and warnings</h2>
{bullet(findings, "none")}
<h2>Notes</h2>
{bullet(list(d.notes) + images.notes, "none")}
<script type="application/json" id="report-data">{data}</script>
<script>{_SCRIPT}</script>
</body></html>
"""
