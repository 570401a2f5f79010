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
import hmac
import ipaddress
import multiprocessing as mp
import os
import re
import socket
import stat
import tempfile
import threading
from collections.abc import AsyncIterator, Callable, Sequence
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

from ..core.cache import BoundedDict
from ..core.errors import InputError, InputNotFoundError, OutputError, PrimNotFoundError, Text2MatError
from .front import MAX_IN_FLIGHT, POOL_SIZE, STORE_HEADER, run_front
from .workers import ProcessWorkers, WorkerCrashed, WorkerTimedOut

__all__ = ["ServeConfig", "ServiceError", "confine", "create_app", "run"]

API = "/v1"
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


class ServiceError(Exception):
    """An error answered as ``{"error": {"code", "message", "details"}}`` with an HTTP status."""

    def __init__(self, status: int, code: str, message: str, details: Any = None) -> None:
        super().__init__(message)
        self.status, self.code, self.message, self.details = status, code, message, details


def confine(path: str, roots: Sequence[Path], what: str, must_exist: bool = True) -> Path:
    """``path`` (relative to the first root, or absolute) resolved, symlinks followed, inside one of ``roots``.

    Refused (403): URLs, ``..`` components, anything that resolves outside every root. ``must_exist=False`` is
    for outputs: the folder must exist inside a root and the file, if present, must not be a symlink.
    """
    if not roots:
        raise ServiceError(403, "no_roots", f"{what}: the service was started without --root; it reads no files")
    if not isinstance(path, str) or not path.strip():
        raise ServiceError(422, "invalid_request", f"{what}: expected a path inside a root, got {path!r}")
    if "://" in path or path.startswith(("file:", "http:", "https:")):
        raise ServiceError(403, "path_outside_roots", f"{what} {path!r}: URLs are not accepted; expected a path")
    raw = Path(path)
    if ".." in raw.parts:
        raise ServiceError(403, "path_outside_roots", f"{what} {path!r}: '..' is not accepted")
    candidate = raw if raw.is_absolute() else roots[0] / raw
    try:
        resolved = candidate.resolve(strict=must_exist) if must_exist else candidate.parent.resolve(strict=True)
    except (FileNotFoundError, NotADirectoryError) as e:
        raise ServiceError(404, "not_found", f"{what} {path!r}: no such file") from e
    except (OSError, RuntimeError) as e:  # symlink loops
        raise ServiceError(403, "path_outside_roots", f"{what} {path!r}: cannot be resolved ({e})") from e
    if not must_exist:
        if candidate.is_symlink():
            raise ServiceError(403, "path_outside_roots", f"{what} {path!r} is a symlink; expected a plain file")
        resolved = resolved / candidate.name
    if not any(resolved == r or resolved.is_relative_to(r) for r in roots):
        raise ServiceError(403, "path_outside_roots", f"{what} {path!r} is outside the service's roots")
    return resolved


def _status(e: Text2MatError) -> tuple[int, str]:
    if isinstance(e, InputNotFoundError):
        return 404, "not_found"
    if isinstance(e, PrimNotFoundError):
        return 404, "prim_not_found"
    if isinstance(e, OutputError):
        return 409, "output_refused"
    return 422, type(e).__name__.removesuffix("Error").lower() or "invalid"


#: Layers one request may compose (the pre-pass stops there) and the largest layer file it opens.
MAX_LAYERS = 10_000
MAX_LAYER_BYTES = 512 * 1024 * 1024


#: What a text layer may hold before USD's parser sees it: brace nesting (prims, dictionaries) and prim specs.
#: (100,000 nested prims crash the parser; 10,000 take gigabytes.) Binary layers are read in the worker process.
MAX_NESTING = 1_000
MAX_PRIM_SPECS = 1_000_000
_USDA_TOKENS = re.compile(
    rb'"""[\s\S]*?"""|\'\'\'[\s\S]*?\'\'\'|"(?:\\.|[^"\\\n])*"|\'(?:\\.|[^\'\\\n])*\'|#[^\n]*|[{}]|\b(?:def|over|class)\b'
)


def _scan_text_layer(path: Path, shown: str) -> None:
    """Refuse a ``#usda`` layer nested deeper than :data:`MAX_NESTING` or with more than :data:`MAX_PRIM_SPECS`
    prim specs, from its text (strings and comments skipped), before USD parses it."""
    with path.open("rb") as fh:
        if not fh.read(5) == b"#usda":
            return
        data = fh.read()
    depth = deepest = prims = 0
    for m in _USDA_TOKENS.finditer(data):
        tok = m.group()
        if tok == b"{":
            depth += 1
            if depth > deepest:
                deepest = depth
                if deepest > MAX_NESTING:
                    raise ServiceError(413, "layer_too_deep", f"{shown} nests more than {MAX_NESTING:,} levels")
        elif tok == b"}":
            depth -= 1
        elif tok[:1].isalpha():
            prims += 1
            if prims > MAX_PRIM_SPECS:
                raise ServiceError(413, "too_many_prims", f"{shown} holds more than {MAX_PRIM_SPECS:,} prim specs")


def confine_composition(stage: Path, roots: Sequence[Path]) -> None:
    """Before the stage is composed: every layer it composes (sublayers, references, payloads, whatever
    variant they sit in) must be a regular file inside the roots - a layer outside them is not opened, nor a FIFO
    or device (which would hang a worker), nor a file over :data:`MAX_LAYER_BYTES`. A pre-pass over each layer's
    own asset paths (``Sdf.Layer.GetCompositionAssetDependencies``), opening only what passed; errors name the
    paths as authored and relative to the root, never a file's contents."""
    from pxr import Sdf, Tf

    def rel(p: Path) -> str:
        for r in roots:
            if p == r or p.is_relative_to(r):
                return str(p.relative_to(r))
        return p.name

    todo, seen = [stage], set()
    while todo:
        path = todo.pop()
        if path in seen:
            continue
        seen.add(path)
        if len(seen) > MAX_LAYERS:
            raise ServiceError(413, "too_many_layers", f"the stage composes more than {MAX_LAYERS:,} layers")
        try:
            st = path.stat()
        except OSError as e:
            raise ServiceError(404, "not_found", f"{rel(path)}: a layer the stage composes is missing") from e
        if not stat.S_ISREG(st.st_mode):
            raise ServiceError(403, "not_a_file", f"{rel(path)}: a layer the stage composes is not a regular file")
        if st.st_size > MAX_LAYER_BYTES:
            msg = f"{rel(path)} is {st.st_size:,} bytes; at most {MAX_LAYER_BYTES:,}"
            raise ServiceError(413, "layer_too_large", msg)
        _scan_text_layer(path, rel(path))
        try:
            layer = Sdf.Layer.FindOrOpen(str(path))
        except Tf.ErrorException:
            layer = None
        if layer is None:
            continue  # not USD: composing reports it (a composition error), nothing of it is read here
        for dep in layer.GetCompositionAssetDependencies():
            target = Path(layer.ComputeAbsolutePath(dep)).resolve()
            if not any(target == r or target.is_relative_to(r) for r in roots):
                raise ServiceError(
                    403, "path_outside_roots", f"{rel(path)} composes {dep!r}, which is outside the --root folders"
                )
            todo.append(target)


def confine_assets(stage: Path, roots: Sequence[Path]) -> None:
    """Before an HTML report's previews read the stage's own textures: every asset it names (textures, MDL and
    MaterialX files; ``UsdUtils.ComputeAllDependencies``) must resolve inside the roots, else 403 naming it."""
    from pxr import UsdUtils

    _, assets, _ = UsdUtils.ComputeAllDependencies(str(stage))
    for a in assets:
        target = Path(a).resolve()
        if not any(target == r or target.is_relative_to(r) for r in roots):
            raise ServiceError(
                403,
                "path_outside_roots",
                f"the stage names the asset {target.name!r} outside the --root folders; the HTML report's preview"
                + " would read it (apply without html, or move the asset inside a root)",
            )


class _Batcher:
    """One thread that answers every ``/v1/predict``: requests that arrive while it computes are merged into
    one ``predict`` call (one encoder batch), so concurrent clients share the encoder instead of competing
    for the two cores with one onnxruntime run each."""

    def __init__(self, predict: Callable[[list[str], str | None], list[Any]]) -> None:
        self._predict = predict
        self._queue: list[tuple[list[str], str | None, Future[Any]]] = []
        self._cv = threading.Condition()
        self._closed = False
        self._thread = threading.Thread(target=self._loop, name="usd_text2mat-predict", daemon=True)
        self._thread.start()

    def submit(self, prompts: list[str], predictor: str | None) -> Future[Any]:
        fut: Future[Any] = Future()
        with self._cv:
            if self._closed:
                raise RuntimeError("closed")
            self._queue.append((prompts, predictor, fut))
            self._cv.notify()
        return fut

    def _loop(self) -> None:
        while True:
            with self._cv:
                while not self._queue and not self._closed:
                    self._cv.wait()
                if self._closed and not self._queue:
                    return
                batch, self._queue = self._queue, []
            by_predictor: dict[str | None, list[tuple[list[str], Future[Any]]]] = {}
            for prompts, name, fut in batch:
                if fut.set_running_or_notify_cancel():
                    by_predictor.setdefault(name, []).append((prompts, fut))
            for name, items in by_predictor.items():
                self._answer(name, items)

    def _answer(self, name: str | None, items: list[tuple[list[str], Future[Any]]]) -> None:
        everything = list(dict.fromkeys(p for prompts, _ in items for p in prompts))
        try:
            answers = {p.prompt: p for p in self._predict(everything, name)} if len(items) > 1 else None
        except Exception:  # noqa: BLE001 - one bad request must not fail the others: answer each alone
            answers = None
        from ..predictors.retrieval import check_prompt

        for prompts, fut in items:
            try:
                if answers is not None:
                    fut.set_result([answers[check_prompt(p)] for p in prompts])
                else:
                    fut.set_result(self._predict(prompts, name))
            except Exception as e:  # noqa: BLE001 - handed to the waiting request
                fut.set_exception(e)

    def close(self) -> None:
        with self._cv:
            self._closed = True
            self._cv.notify()
        self._thread.join(timeout=30)


class _Work:
    """A bounded pool: ``workers`` threads (+ the predict batcher), ``queue`` more requests waiting, 503 beyond
    that; a per-request time limit (504)."""

    def __init__(self, workers: int, queue: int, predict: Callable[[list[str], str | None], list[Any]]) -> None:
        self._pool = ThreadPoolExecutor(max_workers=workers, thread_name_prefix="usd_text2mat-serve")
        self._slots = threading.BoundedSemaphore(workers + queue)
        self.batcher = _Batcher(predict)

    async def run(self, fn: Callable[[], Any], timeout_s: float) -> Any:
        return await self._wait(lambda: self._pool.submit(fn), timeout_s)

    async def predict(self, prompts: list[str], predictor: str | None, timeout_s: float) -> Any:
        return await self._wait(lambda: self.batcher.submit(prompts, predictor), timeout_s)

    async def _wait(self, start: Callable[[], Future[Any]], timeout_s: float) -> Any:
        if not self._slots.acquire(blocking=False):
            raise ServiceError(503, "busy", "the service's work queue is full; retry shortly")
        try:
            fut = start()
        except RuntimeError as e:  # shutting down
            self._slots.release()
            raise ServiceError(503, "shutting_down", "the service is shutting down") from e
        fut.add_done_callback(lambda _f: self._slots.release())  # a timed-out request keeps its slot until done
        try:
            return await asyncio.wait_for(asyncio.wrap_future(fut), timeout_s)
        except TimeoutError as e:
            raise ServiceError(504, "timeout", f"the request took longer than {timeout_s:g} s") from e

    def close(self) -> None:
        self.batcher.close()
        self._pool.shutdown(wait=True, cancel_futures=True)


class _Body(BaseModel):
    model_config = ConfigDict(extra="forbid")

    @model_validator(mode="after")
    def _plain_text(self) -> _Body:
        """Every string is text a file system and a tokenizer take: no NUL, no lone surrogate ("\\ud800")."""
        for name, value in self:
            for i, s in enumerate(value if isinstance(value, list) else [value]):
                if not isinstance(s, str):
                    continue
                where = f"{name}[{i}]" if isinstance(value, list) else name
                if "\x00" in s:
                    raise ValueError(f"{where} holds a NUL character; expected plain text")
                try:
                    s.encode("utf-8")
                except UnicodeEncodeError as e:
                    raise ValueError(f"{where}: a lone surrogate at character {e.start}; expected valid Unicode") from e
        return self


class PredictRequest(_Body):
    prompts: list[str] = Field(min_length=1, description="material descriptions, e.g. 'polished brass'")
    predictor: str | None = Field(None, description="learned (default), paper, retrieval or learned:DIR")
    explain: bool = False


class LooksRequest(_Body):
    prompts: list[str] = Field(min_length=1)
    mdl: Literal["OmniSurface", "OmniPBR"] = "OmniSurface"
    predictor: str | None = None
    mtlx: bool = Field(False, description="also return each look as a MaterialX document (validated)")


class ApplyRequest(_Body):
    stage: str = Field(description="a stage file inside a --root (relative to the first root, or absolute)")
    text: str = Field(min_length=1, max_length=2 * 1024 * 1024)
    dry_run: bool = False
    override: Literal["main", "all"] = "main"
    variants: int = Field(0, ge=0, le=16)
    output: str | None = Field(None, description="write the layer here (inside a root); else only returned")
    predictor: str | None = None
    html: bool = Field(False, description="also return the HTML review report")


def _error_response(status: int, code: str, message: str, details: Any = None) -> Any:
    from starlette.responses import JSONResponse

    return JSONResponse({"error": {"code": code, "message": message, "details": details}}, status_code=status)


async def _drain(receive: Any) -> None:
    while True:
        message = await receive()
        if message.get("type") != "http.request" or not message.get("more_body"):
            return


class _Guard:
    """ASGI middleware: the token on every request, and the body limit (the declared length, or the bytes of a
    chunked upload counted as they arrive). An oversize body is read (up to 16x the limit) before the 413, so
    a client still sending reads the answer instead of a reset connection."""

    def __init__(self, app: Any, token: str | None, limit: int) -> None:
        self.app, self.token, self.limit = app, token, limit

    async def __call__(self, scope: Any, receive: Any, send: Any) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        headers = {k.lower(): v for k, v in scope.get("headers", [])}
        if self.token:
            got = headers.get(b"authorization", b"")
            if not hmac.compare_digest(got, f"Bearer {self.token}".encode()):
                msg = "missing or wrong token; send the header 'Authorization: Bearer <token>'"
                await _error_response(401, "unauthorized", msg)(scope, receive, send)
                return
        length = headers.get(b"content-length")
        if length is not None and (not length.isdigit() or int(length) > self.limit):
            if length.isdigit() and int(length) <= 16 * self.limit:
                await _drain(receive)  # read it first: a client still sending would see a reset, not the 413
            msg = f"request body of {length.decode(errors='replace')} bytes; at most {self.limit:,}"
            await _error_response(413, "body_too_large", msg, {"limit": self.limit})(scope, receive, send)
            return
        if length is not None or scope.get("method") != "POST":
            await self.app(scope, receive, send)
            return
        # No declared length (a chunked upload): read it here, bounded, then hand it on whole.
        body, more = b"", True
        while more:
            message = await receive()
            if message.get("type") != "http.request":
                return  # the client went away
            body += message.get("body", b"")
            more = bool(message.get("more_body"))
            if len(body) > self.limit:
                if more:
                    await _drain(receive)
                msg = f"request body over {self.limit:,} bytes"
                await _error_response(413, "body_too_large", msg, {"limit": self.limit})(scope, receive, send)
                return
        sent = False

        async def replay() -> Any:
            nonlocal sent
            if sent:
                return await receive()  # (waits for the disconnect, as the server's own receive does)
            sent = True
            return {"type": "http.request", "body": body, "more_body": False}

        await self.app(scope, replay, send)


def create_app(config: ServeConfig) -> Any:
    """The FastAPI application for ``config`` (checked with :meth:`ServeConfig.check` first)."""
    from fastapi import FastAPI, Request
    from fastapi.exceptions import RequestValidationError
    from starlette.exceptions import HTTPException
    from starlette.responses import JSONResponse

    from ..core.version import __version__
    from ..predictors.retrieval import MAX_PROMPT_CHARS

    cfg = config.check()

    def run_predict(prompts: list[str], predictor: str | None) -> list[Any]:
        from ..predictors.registry import predict as registry_predict

        return registry_predict(prompts, predictor=predictor or cfg.predictor)

    work = _Work(cfg.workers, cfg.queue, run_predict)
    procs = ProcessWorkers(cfg.workers, warm=_warm_worker, warm_args=(cfg.predictor,))  # /v1/apply runs in these
    answered: BoundedDict[tuple[str | None, str], Any] = BoundedDict()  # (predictor, prompt) -> prediction

    error = _error_response

    @contextlib.asynccontextmanager
    async def lifespan(_: Any) -> AsyncIterator[None]:
        yield
        work.close()
        procs.close()

    app = FastAPI(
        title="usd_text2mat",
        version=__version__,
        description="Plain-language material descriptions -> UsdShade materials (docs/serve.md).",
        lifespan=lifespan,
    )
    app.add_middleware(_Guard, token=cfg.token, limit=cfg.max_body_bytes)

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
        status, code = _status(e)
        return error(status, code, str(e))

    def check_prompts(prompts: list[str]) -> None:
        if len(prompts) > cfg.max_prompts:
            msg = f"{len(prompts)} prompts; at most {cfg.max_prompts} per request"
            raise ServiceError(413, "too_many_prompts", msg)
        for i, p in enumerate(prompts):
            if len(p) > MAX_PROMPT_CHARS:
                raise ServiceError(
                    422, "prompt_too_long", f"prompts[{i}] is {len(p)} characters; at most {MAX_PROMPT_CHARS}"
                )

    @app.get(f"{API}/health")
    async def health() -> dict[str, Any]:
        """Status, version, the default predictor and model, and the render contexts looks carry."""
        from ..predictors.registry import DEFAULT_PREDICTOR, get_predictor

        name = cfg.predictor or DEFAULT_PREDICTOR
        pred = get_predictor(name)
        model = getattr(pred, "model", None)
        return {
            "status": "ok",
            "version": __version__,
            "predictor": name,
            "model": str(model.config.get("name")) if model is not None else None,
            "text_encoder": getattr(getattr(pred, "encoder", None), "name", None),
            "render_contexts": ["universal (UsdPreviewSurface)", "mdl (OmniSurface/OmniPBR)", "mtlx (OpenPBR)"],
            "roots": [str(r) for r in cfg.roots],
            "workers": cfg.workers,
        }

    @app.post(f"{API}/predict")
    async def predict(req: PredictRequest) -> Any:
        """One material per prompt, as ``usd-text2mat predict --json`` (``explain`` adds the lookups)."""
        check_prompts(req.prompts)
        # answers seen before come straight from the service's own cache: they never queue behind applies
        name = req.predictor or cfg.predictor
        keys = [(name, " ".join(p.split())) for p in req.prompts]
        preds: list[Any] = [answered.get(k) for k in keys]
        if any(p is None for p in preds):
            preds = await work.predict(req.prompts, req.predictor, cfg.timeout_s)
            for k, p in zip(keys, preds, strict=True):
                answered[k] = p
        rows = [dict(p.to_json_dict(), explain=p.explain) if req.explain else p.to_json_dict() for p in preds]
        # the same request always gets the same answer (one predictor, loaded once): the front door may keep it
        return JSONResponse({"predictions": rows}, headers={STORE_HEADER.decode(): "repeatable"})

    @app.post(f"{API}/looks")
    async def looks(req: LooksRequest) -> dict[str, Any]:
        """A looks layer (``.usda`` text) with one Material per prompt, as ``usd-text2mat material``."""
        check_prompts(req.prompts)

        def job() -> dict[str, Any]:
            from ..predictors.registry import DEFAULT_PREDICTOR
            from ..predictors.registry import predict as run_predict
            from ..usd.layers import layer_text, new_stage
            from ..usd.pipeline import author_looks
            from .apply_file import provenance

            name = req.predictor or cfg.predictor
            preds = run_predict(req.prompts, predictor=name)
            stage, layer = new_stage()
            mats = author_looks(stage, preds, mdl=req.mdl)
            prov = provenance(name or DEFAULT_PREDICTOR, [p.prompt for p in preds])
            text = layer_text(layer, Path("looks.usda"), prov)
            rows = [dict(p.to_json_dict(), path=str(mats[p.prompt].GetPath())) for p in preds]
            out: dict[str, Any] = {"layer": text, "materials": rows}
            if req.mtlx:
                from ..usd.mtlx import validated_documents

                out["mtlx"] = validated_documents(mats)
            return out

        return dict(await work.run(job, cfg.timeout_s))

    @app.post(f"{API}/apply")
    async def apply(req: ApplyRequest) -> dict[str, Any]:
        """``usd-text2mat apply`` on a stage inside a root: the report, the layer text, optionally the HTML
        report; writes only to ``output`` (inside a root)."""
        stage = confine(req.stage, cfg.roots, "stage")
        output = confine(req.output, cfg.roots, "output", must_exist=False) if req.output else None

        def job() -> dict[str, Any]:
            from .apply_file import ApplyOptions

            opts = ApplyOptions(
                stage=str(stage),
                output=str(output) if output else None,
                text=req.text,
                predictor=req.predictor or cfg.predictor,
                dry_run=req.dry_run,
                variants=req.variants,
                override=req.override,
                html_inline=req.html,
            )
            return _in_worker(procs, (str(stage), tuple(str(r) for r in cfg.roots), opts), cfg.timeout_s)

        # the worker stops the job at timeout_s; the margin lets its 504 (and the fresh worker) come first
        return dict(await work.run(job, cfg.timeout_s + WORKER_MARGIN_S))

    return app


#: Seconds the request waits past ``timeout_s`` for the worker process to be stopped and replaced.
WORKER_MARGIN_S = 10.0


def _warm_worker(predictor: str | None) -> None:
    """In a new worker process, before its first job: load the predictor (model, store) and run one dry-run apply
    on a two-prim stage, so the parser, pxr and the matcher are loaded and a job's time limit counts its own work
    (a fresh worker's first apply otherwise spends most of its time importing)."""
    from ..predictors.registry import get_predictor
    from .apply_file import ApplyOptions, apply_file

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
    from .apply_file import apply_file

    try:
        confine_composition(Path(stage), [Path(r) for r in roots])
        if opts.html_inline:
            confine_assets(Path(stage), [Path(r) for r in roots])
        res = apply_file(opts)
    except ServiceError as e:
        return "error", (e.status, e.code, e.message, e.details)
    except Text2MatError as e:
        status, code = _status(e)
        return "error", (status, code, str(e), None)
    return "ok", {
        "report": res.report.to_json_dict(),
        "layer": res.layer_text,
        "html": res.html,
        "warnings": res.warnings,
    }


def _in_worker(procs: ProcessWorkers, args: tuple[Any, ...], timeout_s: float) -> dict[str, Any]:
    """Run :func:`_apply_job` in a worker process; its failures as the documented JSON errors."""
    try:
        kind, value = procs.run(_apply_job, args, timeout_s)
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
    from ..predictors.registry import get_predictor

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
            kwargs={"started": started_child},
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
