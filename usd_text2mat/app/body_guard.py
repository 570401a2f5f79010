"""ASGI middleware in front of the application: the token on every request, and the body limit."""

from __future__ import annotations

from typing import Any

from .auth import CHALLENGE, token_matches, wants_challenge
from .service_api import error_response


async def _drain(receive: Any) -> None:
    while True:
        message = await receive()
        if message.get("type") != "http.request" or not message.get("more_body"):
            return


class BodyGuard:
    """ASGI middleware: the token on every request (:func:`~.auth.token_matches`), and the body limit (the declared
    length, or the bytes of a chunked upload counted as they arrive). An oversize body is read (up to 16x the
    limit) before the 413, so a client still sending reads the answer instead of a reset connection."""

    def __init__(self, app: Any, token: str | None, limit: int) -> None:
        self.app, self.token, self.limit = app, token, limit

    async def __call__(self, scope: Any, receive: Any, send: Any) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        headers = {k.lower(): v for k, v in scope.get("headers", [])}
        if self.token and not token_matches(headers.get(b"authorization", b""), self.token):
            msg = "missing or wrong token; send the header 'Authorization: Bearer <token>'"
            answer = error_response(401, "unauthorized", msg)
            if wants_challenge(str(scope.get("method", "")), str(scope.get("path", ""))):  # a browser asks for it
                answer.headers["www-authenticate"] = CHALLENGE
            await answer(scope, receive, send)
            return
        length = headers.get(b"content-length")
        if length is not None and (not length.isdigit() or int(length) > self.limit):
            if length.isdigit() and int(length) <= 16 * self.limit:
                await _drain(receive)  # read it first: a client still sending would see a reset, not the 413
            msg = f"request body of {length.decode(errors='replace')} bytes; at most {self.limit:,}"
            await error_response(413, "body_too_large", msg, {"limit": self.limit})(scope, receive, send)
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
                await error_response(413, "body_too_large", msg, {"limit": self.limit})(scope, receive, send)
                return
        sent = False

        async def replay() -> Any:
            nonlocal sent
            if sent:
                return await receive()  # (waits for the disconnect, as the server's own receive does)
            sent = True
            return {"type": "http.request", "body": body, "more_body": False}

        await self.app(scope, replay, send)
