"""The live lookdev page that ``serve`` (and ``usd-text2mat lookdev``) offers: point at an object, type what it is
made of, see it lit, and save the looks as a layer (``docs/lookdev.md``).

* ``GET /lookdev`` - the page (``static/lookdev.html``) and ``GET /lookdev/static/...`` its script and the
  vendored three.js, all from the package (no CDN), under a Content-Security-Policy that allows no other origin
  and no inline script;
* ``GET /v1/scene?stage=PATH`` - the stage's drawable geometry in the page's buffer format
  (:mod:`usd_text2mat.usd.scene_buffers`), read in a worker process after the same confinement pre-pass as
  ``/v1/apply``, kept per stage file version;
* ``POST /v1/assign`` - bind a look per prompt to named prims and write the layer (what ``usd-text2mat assign``
  does), in a worker, the output confined to the roots.

Live looks come from ``POST /v1/predict``. The token, the roots and the limits are the service's.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import partial
from pathlib import Path
from typing import Any

from ..core.errors import Text2MatError
from ..core.resources import WEB_DIR
from .confine import confine, confine_composition
from .service_api import AssignRequest, ServiceError, job_error

__all__ = ["CSP", "STATIC", "add_lookdev_routes"]

#: The package folder the page and its scripts are served from.
STATIC = WEB_DIR
#: The page's Content-Security-Policy: its own scripts and styles only, data only from this service.
CSP = (
    "default-src 'none'; script-src 'self'; style-src 'self'; img-src 'self' data:; connect-src 'self'; "
    + "base-uri 'none'; form-action 'none'; frame-ancestors 'none'"
)
_TYPES = {".html": "text/html; charset=utf-8", ".js": "text/javascript; charset=utf-8", ".css": "text/css"}
#: Scenes kept in the service process, by (stage file, its modification time and size): at most this many, and
#: at most this many bytes of their buffers together (the oldest dropped first).
SCENES_KEPT = 8
SCENES_BYTES = 256 * 1024 * 1024


def _scene_job(stage: str, roots: tuple[str, ...]) -> tuple[str, Any]:
    """In a worker process: the confinement pre-pass, then the stage's buffers (plain data only)."""
    from ..usd.layers import open_stage  # pxr: in the worker process that composes the stage
    from ..usd.scene_buffers import scene_buffers  # pxr, as above

    try:
        confine_composition(Path(stage), [Path(r) for r in roots])
        opened = open_stage(stage)
        buffers = scene_buffers(opened.stage)
    except (ServiceError, Text2MatError) as e:
        return job_error(e)
    doc = buffers.to_json_dict()
    doc["stage"] = stage
    doc["default_prim"] = str(opened.stage.GetDefaultPrim().GetPath()) if opened.stage.GetDefaultPrim() else None
    return "ok", doc


def _assign_job(stage: str, roots: tuple[str, ...], req: dict[str, Any]) -> tuple[str, Any]:
    """In a worker process: ``assign_file`` after the confinement pre-pass; the layer written within the roots."""
    from .assign_file import AssignOptions, assign_file  # pxr and the predictors: in the worker process

    try:
        confine_composition(Path(stage), [Path(r) for r in roots])
        pairs = tuple((a["prim"], a["prompt"]) for a in req["assignments"])
        opts = AssignOptions(
            stage=stage,
            output=req["output"],
            pairs=pairs,
            predictor=req["predictor"],
            overwrite=req["overwrite"],
            output_within=roots,
        )
        res = assign_file(opts)
    except (ServiceError, Text2MatError) as e:
        return job_error(e)
    return "ok", {
        "output": str(res.output),
        "bindings": [
            {"prim": b.requested, "bound_on": b.bound_on, "material": b.material} for b in res.assigned.bindings
        ],
        "validation_errors": res.validation_errors,
        "warnings": res.warnings,
    }


def _size(doc: dict[str, Any]) -> int:
    """The bytes a kept scene's buffers take (base64 text)."""
    return sum(len(m["positions"]) + len(m["normals"] or "") + len(m["indices"]) for m in doc.get("meshes", []))


def add_lookdev_routes(app: Any, cfg: Any, in_worker: Callable[..., dict[str, Any]], work: Any, api: str) -> None:
    """Wire the page, its static files, ``/v1/scene`` and ``/v1/assign`` to ``app`` (the service's FastAPI app;
    ``in_worker(args, timeout_s, job)`` runs a job in its worker processes, ``work`` is its work queue)."""
    from starlette.responses import JSONResponse, Response  # the web stack: only where the service is built

    kept: dict[tuple[str, int, int], dict[str, Any]] = {}

    def static_file(name: str) -> Any:
        path = (STATIC / name).resolve()
        if not path.is_relative_to(STATIC.resolve()) or not path.is_file() or path.suffix not in _TYPES:
            raise ServiceError(404, "not_found", f"no such file {name!r} in the lookdev page")
        headers = {"content-security-policy": CSP, "x-content-type-options": "nosniff", "cache-control": "no-cache"}
        return Response(path.read_bytes(), media_type=_TYPES[path.suffix], headers=headers)

    async def page() -> Any:
        return static_file("lookdev.html")

    async def static(name: str) -> Any:
        return static_file(name)

    async def scene(stage: str) -> Any:
        path = confine(stage, cfg.roots, "stage")
        st = path.stat()
        key = (str(path), st.st_mtime_ns, st.st_size)
        if key not in kept:
            job = partial(in_worker, (str(path), tuple(str(r) for r in cfg.roots)), cfg.timeout_s, _scene_job)
            kept[key] = await work.run(job, cfg.timeout_s + 10.0)
            while len(kept) > 1 and (len(kept) > SCENES_KEPT or sum(map(_size, kept.values())) > SCENES_BYTES):
                kept.pop(next(iter(kept)))
        return JSONResponse(kept[key])

    async def assign(req: AssignRequest) -> Any:
        path = confine(req.stage, cfg.roots, "stage")
        out = confine(req.output, cfg.roots, "output", must_exist=False)
        body = {
            "assignments": [{"prim": a.prim, "prompt": a.prompt} for a in req.assignments],
            "output": str(out),
            "predictor": req.predictor or cfg.predictor,
            "overwrite": req.overwrite,
        }
        job = partial(in_worker, (str(path), tuple(str(r) for r in cfg.roots), body), cfg.timeout_s, _assign_job)
        return JSONResponse(await work.run(job, cfg.timeout_s + 10.0))

    app.add_api_route("/lookdev", page, methods=["GET"], include_in_schema=False)
    app.add_api_route("/lookdev/static/{name:path}", static, methods=["GET"], include_in_schema=False)
    app.add_api_route(f"{api}/scene", scene, methods=["GET"])
    app.add_api_route(f"{api}/assign", assign, methods=["POST"])
