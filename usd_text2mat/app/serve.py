"""``usd-text2mat serve``: a local HTTP material service (FastAPI + uvicorn) for DCC and engine plug-ins.

Versioned JSON endpoints with the shapes of the CLI's ``--json`` (``docs/serve.md``)::

    GET  /v1/health   -> status, version, predictor, model, render contexts, roots
    POST /v1/predict  {"prompts": [...], "predictor"?, "explain"?}            -> {"predictions": [...]}
    POST /v1/looks    {"prompts": [...], "mdl"?, "predictor"?, "mtlx"?}       -> {"layer": usda, "materials": [...],
                                                                                  "mtlx"?: {look: MaterialX XML}}
    POST /v1/apply    {"stage", "text", "dry_run"?, "override"?, "variants"?, "output"?, "html"?}
                      -> {"report": {...}, "layer": usda | null, "html": str | null}

Errors are ``{"error": {"code", "message", "details"}}``. Safety (:class:`ServeConfig`): loopback unless a
token is set; stage and output paths confined to the roots (:func:`confine`); body, prompt-count and
prompt-length limits; a bounded work queue (503 when full) and a per-request time limit (504).

:func:`create_app` builds the ASGI app (embed it in your own server if you like); :func:`run` serves it
with uvicorn and is what the CLI calls (uvicorn handles Ctrl-C / SIGTERM in that process).
"""

from __future__ import annotations

import asyncio
import contextlib
import functools
import ipaddress
import multiprocessing as mp
import os
import socket
import tempfile
from collections.abc import AsyncIterator, Callable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..core.cache import BoundedDict
from ..core.errors import InputError, InputNotFoundError, OutputError, Text2MatError
from ..core.version import __version__
from ..predictors.candidates import candidate_prompts
from ..predictors.prompt import MAX_PROMPT_CHARS
from ..predictors.registry import DEFAULT_PREDICTOR, get_predictor
from ..predictors.registry import predict as registry_predict
from .apply_file import ApplyOptions, apply_file
from .body_guard import BodyGuard
from .confine import confine, confine_assets, confine_composition
from .front import MAX_IN_FLIGHT, POOL_SIZE, STORE_HEADER, run_front
from .lookdev_routes import add_lookdev_routes
from .material_file import MaterialOptions, material_file
from .service_api import (
    API,
    ApplyAnswer,
    ApplyRequest,
    ErrorAnswer,
    HealthAnswer,
    LooksAnswer,
    LooksRequest,
    PredictAnswer,
    PredictRequest,
    ServiceError,
    error_response,
    job_error,
    status_of,
)
from .work_queue import WorkQueue
from .workers import WORKER_MEMORY_BYTES, ProcessWorkers, WorkerCrashed, WorkerTimedOut

if TYPE_CHECKING:  # fastapi loads with the service, not with the CLI
    from fastapi import FastAPI

__all__ = ["ServeConfig", "ServiceError", "confine", "create_app", "run"]

TOKEN_ENV = "USD_TEXT2MAT_TOKEN"


#: HTTP limits: request headers (all of them) at most this many bytes (h11 answers 431 past it), connections and
#: requests in flight at once (uvicorn answers 503 past it), seconds an idle keep-alive connection stays open.
MAX_HEADER_BYTES = 64 * 1024
MAX_CONNECTIONS = MAX_IN_FLIGHT + POOL_SIZE + 16  # uvicorn's own limit: the front door's connections fit
KEEP_ALIVE_S = 5
#: The shortest token ``serve`` accepts (a blank or one-letter token is no protection off loopback).
MIN_TOKEN_CHARS = 8


@dataclass(frozen=True)
class ServeConfig:
    """What the service may do and how much it accepts."""

    host: str = "127.0.0.1"
    port: int = 8765
    #: folders a request may name stages and outputs in (resolved; none: /v1/apply is refused)
    roots: tuple[Path, ...] = ()
    token: str | None = None
    #: requests computed at once (threads sharing one predictor), and how many more may wait
    workers: int = 2
    queue: int = 64
    timeout_s: float = 120.0
    #: seconds a connection has to deliver its request head (``front.HEADER_TIMEOUT_S`` by default)
    header_timeout_s: float = 10.0
    max_body_bytes: int = 4 * 1024 * 1024
    max_prompts: int = 512
    predictor: str | None = None

    def check(self) -> ServeConfig:
        """This config with resolved roots, or an :class:`InputError` saying what is wrong."""
        if self.token is not None and (len(self.token.strip()) < MIN_TOKEN_CHARS or self.token != self.token.strip()):
            blanks = " with leading or trailing blanks" if self.token != self.token.strip() else ""
            raise InputError(
                f"--token: {len(self.token)} characters{blanks}; expected at least {MIN_TOKEN_CHARS} non-blank"
                + " characters and no leading or trailing space"
            )
        if not is_loopback(self.host) and not self.token:
            raise InputError(
                f"--host {self.host!r} is not a loopback address: other machines could call the service, so a"
                + f" token is required (--token or ${TOKEN_ENV}); expected 127.0.0.1/localhost/::1 or a token"
            )
        if not 1 <= self.workers <= 64 or not 0 <= self.queue <= 4096:
            raise InputError(f"--workers {self.workers} / queue {self.queue}: expected 1-64 workers, 0-4096 waiting")
        if not 0 < self.timeout_s <= 3600:
            raise InputError(f"--timeout {self.timeout_s}: expected seconds in (0, 3600]")
        if not 0 < self.header_timeout_s <= 600:
            raise InputError(f"--header-timeout {self.header_timeout_s}: expected seconds in (0, 600]")
        roots = []
        for r in self.roots:
            p = Path(r).expanduser()
            if not p.is_dir():
                raise InputNotFoundError(f"--root {str(r)!r}: no such folder")
            roots.append(p.resolve())
        return replace(self, roots=tuple(roots))


def is_loopback(host: str) -> bool:
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


class _Service:
    """The state every route shares (the work queue, the apply worker processes, the answers given) and the
    routes' bodies; :func:`create_app` wires them to paths."""

    def __init__(self, cfg: ServeConfig) -> None:
        self.cfg = cfg
        self.work = WorkQueue(cfg.workers, cfg.queue, self._run_predict)
        # /v1/apply runs in these processes
        self.procs = ProcessWorkers(cfg.workers, warm=_warm_worker, warm_args=(cfg.predictor,))
        self.answered: BoundedDict[tuple[str | None, str], Any] = BoundedDict()  # (predictor, prompt) -> prediction

    def _run_predict(self, prompts: list[str], predictor: str | None) -> list[Any]:

        return registry_predict(prompts, predictor=predictor or self.cfg.predictor)

    @contextlib.asynccontextmanager
    async def lifespan(self, _: Any) -> AsyncIterator[None]:
        yield
        self.work.close()
        self.procs.close()

    def check_prompts(self, prompts: list[str]) -> None:

        if len(prompts) > self.cfg.max_prompts:
            msg = f"{len(prompts)} prompts; at most {self.cfg.max_prompts} per request"
            raise ServiceError(413, "too_many_prompts", msg)
        for i, p in enumerate(prompts):
            if len(p) > MAX_PROMPT_CHARS:
                raise ServiceError(
                    422, "prompt_too_long", f"prompts[{i}] is {len(p)} characters; at most {MAX_PROMPT_CHARS}"
                )

    async def health(self) -> Any:
        """Status, version, the default predictor and model, and the render contexts looks carry."""

        name = self.cfg.predictor or DEFAULT_PREDICTOR
        pred = get_predictor(name)
        model = getattr(pred, "model", None)
        return _answer(
            {
                "status": "ok",
                "version": __version__,
                "predictor": name,
                "model": str(model.config.get("name")) if model is not None else None,
                "text_encoder": getattr(getattr(pred, "encoder", None), "name", None),
                "render_contexts": ["universal (UsdPreviewSurface)", "mdl (OmniSurface/OmniPBR)", "mtlx (OpenPBR)"],
                "roots": [str(r) for r in self.cfg.roots],
                "workers": self.cfg.workers,
            }
        )

    async def predict(self, req: PredictRequest) -> Any:
        """One material per prompt, as ``usd-text2mat predict --json`` (``explain`` adds the lookups)."""
        self.check_prompts(req.prompts)
        # answers seen before come straight from the service's own cache: they never queue behind applies
        name = req.predictor or self.cfg.predictor
        keys = [(name, " ".join(p.split())) for p in req.prompts]
        preds: list[Any] = [self.answered.get(k) for k in keys]
        if any(p is None for p in preds):
            preds = await self.work.predict(req.prompts, req.predictor, self.cfg.timeout_s)
            for k, p in zip(keys, preds, strict=True):
                self.answered[k] = p
        rows = [p.to_json_dict(explain=req.explain) for p in preds]
        if req.candidates > 1:
            await self._add_candidates(rows, req)
        # the same request always gets the same answer (one predictor, loaded once): the front door may keep it
        return _answer({"predictions": rows}, headers={STORE_HEADER.decode(): "repeatable"})

    async def _add_candidates(self, rows: list[dict[str, Any]], req: PredictRequest) -> None:
        """Each row's ``candidates``: the looks of its prompt with the next-nearest material nouns (the swatches
        the lookdev page offers), found and predicted off the event loop."""
        name = req.predictor or self.cfg.predictor
        k = req.candidates
        if len(req.prompts) * (k - 1) > self.cfg.max_prompts:  # each candidate is a prompt's worth of work
            msg = f"{len(req.prompts)} prompts x {k - 1} candidates; at most {self.cfg.max_prompts} a request"
            raise ServiceError(413, "too_many_candidates", msg)
        others = await self.work.run(
            lambda: [candidate_prompts(p, k, name)[1:] for p in req.prompts], self.cfg.timeout_s
        )
        flat = [c for cs in others for c in cs]
        preds = await self.work.predict(flat, req.predictor, self.cfg.timeout_s) if flat else []
        it = iter(preds)
        for row, cs in zip(rows, others, strict=True):
            row["candidates"] = [next(it).to_json_dict() for _ in cs]

    async def looks(self, req: LooksRequest) -> Any:
        """A looks layer (``.usda`` text) with one Material per prompt, as ``usd-text2mat material``."""
        self.check_prompts(req.prompts)
        name = req.predictor or self.cfg.predictor
        return _answer(await self.work.run(lambda: _looks_job(req, name), self.cfg.timeout_s))

    async def apply(self, req: ApplyRequest) -> Any:
        """``usd-text2mat apply`` on a stage inside a root: the report, the layer text, optionally the HTML
        report; writes only to ``output`` (inside a root)."""

        cfg = self.cfg
        stage = confine(req.stage, cfg.roots, "stage")
        output = confine(req.output, cfg.roots, "output", must_exist=False) if req.output else None
        opts = ApplyOptions(
            stage=str(stage),
            output=str(output) if output else None,
            text=req.text,
            predictor=req.predictor or cfg.predictor,
            dry_run=req.dry_run,
            variants=req.variants,
            override=req.override,
            html_inline=req.html,
            output_within=tuple(str(r) for r in cfg.roots),
        )
        args = (str(stage), tuple(str(r) for r in cfg.roots), opts)
        # the worker stops the job at timeout_s; the margin lets its 504 (and the fresh worker) come first
        job = functools.partial(_in_worker, self.procs, args, cfg.timeout_s)
        return _answer(await self.work.run(job, cfg.timeout_s + WORKER_MARGIN_S))


def _answer(body: dict[str, Any], headers: dict[str, str] | None = None) -> Any:
    """The body as sent, not re-serialized through its response model (which only documents it: the models
    would add absent optional fields as nulls)."""
    from starlette.responses import JSONResponse

    return JSONResponse(dict(body), headers=headers)


def _looks_job(req: LooksRequest, name: str | None) -> dict[str, Any]:

    res = material_file(MaterialOptions(tuple(req.prompts), None, predictor=name, mdl=req.mdl, mtlx_inline=req.mtlx))
    out: dict[str, Any] = {"layer": res.layer_text, "materials": [look.to_json_dict() for look in res.looks]}
    if res.mtlx is not None:
        out["mtlx"] = res.mtlx
    return out


def _add_error_handlers(app: FastAPI) -> None:
    """Every failure answers JSON ``{"error": ...}`` (:func:`error_response`), never a text page."""
    from fastapi import Request
    from fastapi.exceptions import RequestValidationError
    from starlette.exceptions import HTTPException

    error = error_response

    @app.exception_handler(ServiceError)
    async def service_error(_: Request, e: ServiceError) -> Any:
        return error(e.status, e.code, e.message, e.details)

    @app.exception_handler(RequestValidationError)
    async def invalid(_: Request, e: RequestValidationError) -> Any:
        errs = [{"loc": list(x.get("loc", ())), "msg": x.get("msg", ""), "type": x.get("type", "")} for x in e.errors()]
        if any(x["type"] == "json_invalid" for x in errs):
            return error(400, "bad_json", "the request body is not valid JSON", errs)
        first = errs[0] if errs else {"loc": [], "msg": "invalid"}
        where = ".".join(str(p) for p in first["loc"][1:]) or "body"
        return error(422, "invalid_request", f"{where}: {first['msg']}", errs)

    @app.exception_handler(HTTPException)
    async def http_error(_: Request, e: HTTPException) -> Any:
        if e.status_code == 400 and "parsing the body" in str(e.detail):  # e.g. JSON nested past the parser's depth
            return error(400, "bad_json", "the request body is not valid JSON (or is nested too deeply)")
        return error(e.status_code, "not_found" if e.status_code == 404 else "http_error", str(e.detail))

    @app.exception_handler(Exception)
    async def internal(_: Request, e: Exception) -> Any:  # the last line of defence: JSON, never a text page
        return error(500, "internal", f"internal error ({type(e).__name__}); the service keeps serving")

    @app.exception_handler(Text2MatError)
    async def tool_error(_: Request, e: Text2MatError) -> Any:
        status, code = status_of(e)
        return error(status, code, str(e))


def create_app(config: ServeConfig) -> Any:
    """The FastAPI application for ``config`` (checked with :meth:`ServeConfig.check` first)."""
    from fastapi import FastAPI

    svc = _Service(config.check())
    app = FastAPI(
        title="usd_text2mat",
        version=__version__,
        description="Plain-language material descriptions -> UsdShade materials (docs/serve.md).",
        lifespan=svc.lifespan,
        responses={400: {"model": ErrorAnswer}, 422: {"model": ErrorAnswer}, 503: {"model": ErrorAnswer}},
    )
    app.add_middleware(BodyGuard, token=svc.cfg.token, limit=svc.cfg.max_body_bytes)
    _add_error_handlers(app)
    app.add_api_route(f"{API}/health", svc.health, methods=["GET"], response_model=HealthAnswer)
    app.add_api_route(f"{API}/predict", svc.predict, methods=["POST"], response_model=PredictAnswer)
    app.add_api_route(f"{API}/looks", svc.looks, methods=["POST"], response_model=LooksAnswer)
    app.add_api_route(f"{API}/apply", svc.apply, methods=["POST"], response_model=ApplyAnswer)
    add_lookdev_routes(app, svc.cfg, functools.partial(_in_worker, svc.procs), svc.work, API)
    return app


#: Seconds the request waits past ``timeout_s`` for the worker process to be stopped and replaced.
WORKER_MARGIN_S = 10.0


def _warm_worker(predictor: str | None) -> None:
    """In a new worker process, before its first job: load the predictor (model, store) and run one dry-run apply
    on a two-prim stage, so the parser, pxr and the matcher are loaded and a job's time limit counts its own work
    (a fresh worker's first apply otherwise spends most of its time importing)."""

    get_predictor(predictor).predict(["oak"])
    with tempfile.TemporaryDirectory(prefix="usd-text2mat-warm-") as d:
        stage = Path(d) / "warm.usda"
        stage.write_text('#usda 1.0\ndef Xform "Room"\n{\n    def Mesh "Wall" {}\n}\n', encoding="utf-8")
        apply_file(
            ApplyOptions(stage=str(stage), output=None, text="The wall is oak.", predictor=predictor, dry_run=True)
        )


def _apply_job(stage: str, roots: tuple[str, ...], opts: Any) -> tuple[str, Any]:
    """One ``/v1/apply`` in a worker process: the composition pre-pass, then ``apply_file``. Returns ("ok",
    payload) or ("error", (status, code, message, details)) - plain data: only builtins cross the pipe."""

    try:
        confine_composition(Path(stage), [Path(r) for r in roots])
        if opts.html_inline:
            confine_assets(Path(stage), [Path(r) for r in roots])
        res = apply_file(opts)
    except (ServiceError, Text2MatError) as e:
        return job_error(e)
    return "ok", {
        "report": res.report.to_json_dict(),
        "layer": res.layer_text,
        "html": res.html,
        "warnings": res.warnings,
    }


def _in_worker(
    procs: ProcessWorkers, args: tuple[Any, ...], timeout_s: float, job: Callable[..., Any] | None = None
) -> dict[str, Any]:
    """Run ``job`` (:func:`_apply_job` by default: a top-level function returning ("ok", payload) or ("error",
    (status, code, message, details))) in a worker process; its failures as the documented JSON errors."""
    try:
        kind, value = procs.run(job or _apply_job, args, timeout_s)
    except WorkerTimedOut as e:
        msg = f"the request took longer than {timeout_s:g} s (its worker was stopped)"
        raise ServiceError(504, "timeout", msg) from e
    except WorkerCrashed as e:
        raise ServiceError(
            422,
            "stage_crashed",
            f"reading the stage stopped its worker process ({e}): USD could not parse or compose it within the"
            + " worker's resources; the service keeps serving",
        ) from e
    if kind != "ok" and str(value).startswith("MemoryError"):
        mib = WORKER_MEMORY_BYTES // 1024**2
        msg = f"the request needed more than the worker's {mib:,} MiB of memory; the service keeps serving"
        raise ServiceError(413, "too_much_memory", msg)
    if kind != "ok":
        raise ServiceError(500, "internal", f"internal error ({str(value).split(':')[0]}); the service keeps serving")
    tag, payload = value
    if tag == "error":
        status, code, message, details = payload
        raise ServiceError(int(status), str(code), str(message), details)
    return dict(payload)


def bind(host: str, port: int) -> socket.socket:
    """A listening socket (``port=0``: a free port), so the caller knows the address before serving."""
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    sock = socket.socket(family, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    try:
        sock.bind((host, port))
    except OSError as e:
        sock.close()
        raise InputError(f"cannot listen on {host}:{port}: {e.strerror or e}") from e
    sock.listen(128)
    return sock


def run(config: ServeConfig, ready: Callable[[str], None] | None = None) -> None:
    """Serve until interrupted. ``ready(url)`` is called once the socket listens (the CLI prints it)."""
    import uvicorn

    cfg = config.check()
    app = create_app(cfg)

    get_predictor(cfg.predictor).predict(["oak"])  # load the model and store before the first request
    sock = bind(cfg.host, cfg.port)
    host, port = sock.getsockname()[:2]
    url = f"http://{'[' + host + ']' if ':' in host else host}:{port}"
    level = os.environ.get("USD_TEXT2MAT_LOG", "warning")
    server = uvicorn.Server(
        uvicorn.Config(
            app,
            log_level=level,
            access_log=False,
            http="h11",  # the HTTP parser with a header size limit (httptools has none)
            h11_max_incomplete_event_size=MAX_HEADER_BYTES,
            limit_concurrency=MAX_CONNECTIONS,
            timeout_keep_alive=KEEP_ALIVE_S,
        )
    )
    with tempfile.TemporaryDirectory(prefix="usd_text2mat-serve-") as private:  # mode 0700: ours alone
        inner = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        inner_path = os.path.join(private, "app.sock")
        inner.bind(inner_path)
        inner.listen(MAX_IN_FLIGHT)
        # The public socket is served by a process of its own: answers kept at the door do not wait for this
        # process's threads (the encoder, the event loop of the application) under load.
        ctx = mp.get_context("spawn")
        started, started_child = ctx.Pipe(duplex=False)
        door = ctx.Process(
            target=run_front,
            args=(sock, inner_path, cfg.token, MAX_HEADER_BYTES, cfg.max_body_bytes, cfg.header_timeout_s),
            kwargs={"started": started_child, "answer_timeout_s": cfg.timeout_s + WORKER_MARGIN_S + 30.0},
            name="usd-text2mat front door",
            daemon=True,
        )
        door.start()
        started_child.close()
        sock.close()  # the door's now
        try:
            accepting = started.poll(60) and started.recv() == "accepting"
        except (EOFError, OSError):  # the door's process ended before it accepted
            accepting = False
        if not accepting:
            door.kill()
            door.join(10)
            raise OutputError(f"the service's front door did not start on {url} (exit code {door.exitcode})")

        async def serve_app() -> None:
            if ready is not None:
                ready(url)
            await server.serve(sockets=[inner])

        try:
            asyncio.run(serve_app())
        finally:
            door.terminate()
            door.join(10)
