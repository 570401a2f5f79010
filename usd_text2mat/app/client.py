"""A client for ``usd-text2mat serve`` that needs only the Python standard library (``urllib``, ``json``).

Import it inside Houdini, Maya, Blender or Unreal Python, where torch, onnxruntime and chromadb cannot be
installed: this module imports nothing else from the package or outside the standard library, and can also
be copied on its own into a plug-in folder. ::

    from usd_text2mat.app.client import Client
    c = Client("http://127.0.0.1:8765")
    c.predict(["polished brass"])[0]["params"]["base_metalness"]      # -> 1.0
    layer_usda = c.looks(["worn oak", "brushed steel"])["layer"]
    report = c.apply("kitchen.usda", "the fridge is brushed steel", output="kitchen.looks.usda")["report"]

Errors from the service raise :class:`ServiceError` (HTTP status, error code, message, details); a service
that cannot be reached raises :class:`ServiceUnavailable`.
"""

from __future__ import annotations

import json
import os
import urllib.error
import urllib.request
from collections.abc import Sequence
from typing import Any

__all__ = ["Client", "ServiceError", "ServiceUnavailable"]

DEFAULT_URL = "http://127.0.0.1:8765"


class ServiceError(Exception):
    """The service answered with an error (``{"error": {"code", "message", "details"}}``)."""

    def __init__(self, status: int, code: str, message: str, details: Any = None) -> None:
        super().__init__(f"HTTP {status} {code}: {message}")
        self.status, self.code, self.message, self.details = status, code, message, details


class ServiceUnavailable(ServiceError):
    """No answer: the service is not running at that address, or the connection failed."""


class Client:
    """Calls one service. ``token`` (else ``$USD_TEXT2MAT_TOKEN``) is sent as ``Authorization: Bearer``."""

    def __init__(self, url: str = DEFAULT_URL, token: str | None = None, timeout: float = 120.0) -> None:
        self.url = url.rstrip("/")
        self.token = token if token is not None else os.environ.get("USD_TEXT2MAT_TOKEN")
        self.timeout = timeout

    def health(self) -> dict[str, Any]:
        """Status, version, predictor, model and render contexts."""
        return dict(self._call("GET", "/v1/health"))

    def predict(
        self, prompts: Sequence[str] | str, predictor: str | None = None, explain: bool = False, candidates: int = 0
    ) -> list[dict[str, Any]]:
        """One material per prompt: ``{"prompt", "name", "params", "source"}`` (``explain`` adds lookups;
        ``candidates`` k of 2 to 8 adds ``"candidates"``: the looks of the same words with the k - 1 next-nearest
        material nouns)."""
        body: dict[str, Any] = {"prompts": [prompts] if isinstance(prompts, str) else list(prompts)}
        if predictor:
            body["predictor"] = predictor
        if explain:
            body["explain"] = True
        if candidates:
            body["candidates"] = candidates
        return list(self._call("POST", "/v1/predict", body)["predictions"])

    def looks(self, prompts: Sequence[str] | str, mdl: str | None = None, mtlx: bool = False) -> dict[str, Any]:
        """A looks layer: ``{"layer": <.usda text>, "materials": [...]}``; ``mtlx``: also ``"mtlx"``, each look
        as a MaterialX document (XML text)."""
        body: dict[str, Any] = {"prompts": [prompts] if isinstance(prompts, str) else list(prompts)}
        if mdl:
            body["mdl"] = mdl
        if mtlx:
            body["mtlx"] = True
        return dict(self._call("POST", "/v1/looks", body))

    def apply(
        self,
        stage: str,
        text: str,
        output: str | None = None,
        dry_run: bool = False,
        override: str | None = None,
        variants: int | None = None,
        html: bool = False,
    ) -> dict[str, Any]:
        """``apply`` on a stage inside one of the service's roots: ``{"report", "layer", "html", "warnings"}``.

        ``output`` (inside a root) writes the layer there; without it the layer only comes back as text."""
        body: dict[str, Any] = {"stage": stage, "text": text, "dry_run": dry_run, "html": html}
        if output:
            body["output"] = output
        if override:
            body["override"] = override
        if variants:
            body["variants"] = variants
        return dict(self._call("POST", "/v1/apply", body))

    def _call(self, method: str, path: str, body: Any = None) -> Any:
        data = None if body is None else json.dumps(body).encode("utf-8")
        req = urllib.request.Request(self.url + path, data=data, method=method)
        req.add_header("Accept", "application/json")
        if data is not None:
            req.add_header("Content-Type", "application/json")
        if self.token:
            req.add_header("Authorization", f"Bearer {self.token}")
        try:
            with urllib.request.urlopen(req, timeout=self.timeout) as resp:  # noqa: S310 - the user's URL
                return json.loads(resp.read().decode("utf-8"))
        except urllib.error.HTTPError as e:
            raw = e.read()
            try:
                err = json.loads(raw.decode("utf-8"))["error"]
                raise ServiceError(e.code, str(err.get("code")), str(err.get("message")), err.get("details")) from None
            except (ValueError, KeyError, TypeError, AttributeError):
                raise ServiceError(e.code, "http_error", raw[:300].decode("utf-8", "replace")) from None
        except (urllib.error.URLError, ConnectionError, TimeoutError, OSError) as e:
            reason = getattr(e, "reason", e)
            raise ServiceUnavailable(0, "unavailable", f"no answer from {self.url}: {reason}") from None
