"""The service's front door: a connection guard between the network and uvicorn (asyncio streams only).

uvicorn has no deadline for receiving a request (its keep-alive timer restarts on every byte), so connections
that never finish their headers pile up until file descriptors run out and every request is reset. Here each
connection must deliver its whole request head within :data:`HEADER_TIMEOUT_S` and at most
``max_header_bytes``, a declared body within :data:`BODY_TIMEOUT_S`; the token is checked on the head, before
any body is read; at most :data:`MAX_OPEN` connections are held (past it: 503) and :data:`MAX_IN_FLIGHT`
requests forwarded at once. A request that passes goes whole to uvicorn on a private Unix socket over a pool of
kept-alive connections; the client's connection is closed after its response, so every request on the public
socket passes the same checks. Every refusal is the
service's JSON error.

Answers the application marks as repeatable (the response header :data:`STORE_HEADER`, which is removed before
the client sees it; ``/v1/predict`` sets it) are kept here, keyed by the exact request line and body, and the
same request is then answered at the door, after the token check, without a trip through uvicorn and the
application: at most :data:`ANSWERS` answers of at most :data:`ANSWER_MAX_BYTES` each and
:data:`ANSWERS_BYTES` together, least recently used dropped first.
"""

from __future__ import annotations

import asyncio
import contextlib
import json
import multiprocessing as mp
import re
import socket
from multiprocessing.connection import Connection

import h11

from .answers import ANSWER_MAX_BYTES, ANSWERS, ANSWERS_BYTES, Answers
from .auth import CHALLENGE, token_matches, wants_challenge
from .http_head import BadHead, RequestHead, read_head

__all__ = [
    "ANSWERS",
    "ANSWERS_BYTES",
    "ANSWER_MAX_BYTES",
    "BODY_BUDGET",
    "ANSWER_TIMEOUT_S",
    "BODY_TIMEOUT_S",
    "HEADER_TIMEOUT_S",
    "MAX_IN_FLIGHT",
    "MAX_OPEN",
    "POOL_SIZE",
    "STORE_HEADER",
    "Answers",
    "Front",
    "run_front",
]

HEADER_TIMEOUT_S = 10.0
BODY_TIMEOUT_S = 60.0
#: The longest the door waits for the application's answer to begin (the service passes its request timeout plus
#: the worker's margin): no wait at the door is unbounded.
ANSWER_TIMEOUT_S = 3_700.0
#: Connections held at once (each costs one file descriptor until its head arrives or its deadline passes).
MAX_OPEN = 16_384
#: Requests forwarded to the application at once.
MAX_IN_FLIGHT = 256
#: Idle kept-alive connections to the application kept for the next requests.
POOL_SIZE = 64
#: Bytes of request bodies held at once while they arrive (past it: 503), so many slow uploads cannot fill memory.
BODY_BUDGET = 256 * 1024 * 1024
_REASONS = {400: "Bad Request", 401: "Unauthorized", 408: "Request Timeout", 411: "Length Required",
            403: "Forbidden", 413: "Content Too Large", 421: "Misdirected Request",
            431: "Request Header Fields Too Large",
            503: "Service Unavailable"}  # fmt: skip
#: The application's response field that marks an answer as repeatable for the same request (never forwarded).
STORE_HEADER = b"x-usd-text2mat-answer"
_STORE = re.compile(rb"^" + STORE_HEADER + rb":[^\r\n]*\r\n", re.IGNORECASE | re.MULTILINE)
#: Hop-by-hop fields this door answers itself, never forwarded (``Expect``: it sends the 100 Continue).
_CHUNKED = re.compile(rb"^transfer-encoding:[^\r\n]*\r\n", re.IGNORECASE | re.MULTILINE)
_CONNECTION = re.compile(rb"^(connection|keep-alive|expect):[^\r\n]*\r\n", re.IGNORECASE | re.MULTILINE)


#: The names a service without a token answers to: its loopback addresses.
LOOPBACK_HOSTS = frozenset({"127.0.0.1", "localhost", "::1"})


def _host(value: bytes) -> str:
    """The host of a Host field or an Origin's authority, without port or brackets, lower case."""
    text = value.decode("latin-1").strip().lower()
    if "://" in text:
        text = text.split("://", 1)[1].split("/", 1)[0]
    if text.startswith("["):
        return text[1:].split("]", 1)[0]
    return text.rsplit(":", 1)[0] if text.count(":") == 1 else text


def _foreign(fields: dict[bytes, bytes], hosts: frozenset[str]) -> str:
    """Why a request names this service by another name (its Host, or the Origin of the page that sent it), or "":
    a page served from elsewhere reaches a loopback service only by DNS rebinding or a cross-site request."""
    host = _host(fields.get(b"host", b""))
    if b"host" in fields and host not in hosts:  # (an HTTP/1.0 client without Host is no browser)
        return f"Host {host!r} is not this service's name ({', '.join(sorted(hosts))}); refused (DNS rebinding guard)"
    origin = fields.get(b"origin")
    if origin is not None and origin.strip().lower() != b"null" and _host(origin) not in hosts:
        return f"Origin {origin.decode('latin-1')!r} is another site; refused"
    return ""


def _cross_site(fields: dict[bytes, bytes]) -> str:
    """Why a request to a service with a token comes from a page of another site, or "": its Origin is not the
    address it calls (a browser that signed in to the lookdev page sends the token with any request to this
    service, a foreign page's too - so a foreign Origin is refused before the token is read)."""
    origin = fields.get(b"origin")
    if origin is None or origin.strip().lower() == b"null" or b"host" not in fields:
        return ""
    authority = origin.decode("latin-1").strip().lower().split("://", 1)[-1].split("/", 1)[0]
    if authority != fields[b"host"].decode("latin-1").strip().lower():
        return f"Origin {origin.decode('latin-1')!r} is another site than this service; refused"
    return ""


class _Busy(Exception):
    """The bodies arriving at once would pass :data:`BODY_BUDGET`."""


class _TooLarge(Exception):
    """A chunked body past the service's body limit."""


def _fields(head: bytes) -> dict[bytes, bytes]:
    """The header fields of the application's response head (uvicorn's, well-formed), names lower-cased."""
    out = {}
    for line in head.split(b"\r\n")[1:]:
        name, sep, value = line.partition(b":")
        if sep:
            out[name.strip().lower()] = value.strip()
    return out


async def _discard(reader: asyncio.StreamReader, n: int) -> None:
    """Read and drop ``n`` bytes (a body refused for its size)."""
    while n > 0:
        data = await reader.read(min(65536, n))
        if not data:
            return
        n -= len(data)


def _error(status: int, code: str, message: str, challenge: str | None = None) -> bytes:
    body = json.dumps({"error": {"code": code, "message": message, "details": None}}).encode()
    head = (
        f"HTTP/1.1 {status} {_REASONS.get(status, 'Error')}\r\ncontent-type: application/json\r\n"
        + (f"www-authenticate: {challenge}\r\n" if challenge else "")
        + f"content-length: {len(body)}\r\nconnection: close\r\n\r\n"
    )
    return head.encode() + body


class Front:
    """Accept on the public socket; forward good requests to ``upstream`` (a Unix socket path)."""

    def __init__(
        self,
        upstream: str,
        token: str | None,
        max_header_bytes: int,
        max_body_bytes: int,
        header_timeout_s: float = HEADER_TIMEOUT_S,
        answer_timeout_s: float = ANSWER_TIMEOUT_S,
        hosts: frozenset[str] | None = None,
    ) -> None:
        self.upstream, self.token, self.header_timeout_s = upstream, token, header_timeout_s
        self.answer_timeout_s = answer_timeout_s
        #: without a token, the only names a request may call this service by (a DNS-rebinding page calls it by
        #: its own domain, which resolves here): None accepts any
        self.hosts = hosts
        self.max_header_bytes, self.max_body_bytes = max_header_bytes, max_body_bytes
        self.open = 0
        self.in_flight = 0
        self.buffered = 0  # bytes of request bodies being received
        self._pool: list[tuple[asyncio.StreamReader, asyncio.StreamWriter]] = []
        self.answers = Answers()

    async def handle(self, reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        self.open += 1
        try:
            if self.open > MAX_OPEN:
                await self._reply(writer, 503, "busy", f"more than {MAX_OPEN:,} connections are open; retry shortly")
                return
            await self._one(reader, writer)
        except (ConnectionError, asyncio.IncompleteReadError):
            pass
        except asyncio.CancelledError:
            # the door is shutting down (Ctrl-C, the service ended) mid-answer: this connection ends here, quietly -
            # Python 3.11's stream callback reports a handler that ends cancelled as an error, with a traceback
            pass
        finally:
            self.open -= 1
            writer.close()
            # a second cancellation can arrive while the socket closes (Ctrl-C during shutdown): the handler ends
            # here either way, and a cancelled end would be reported with a traceback
            with contextlib.suppress(Exception, asyncio.CancelledError):
                await writer.wait_closed()

    async def _reply(
        self, writer: asyncio.StreamWriter, status: int, code: str, message: str, challenge: str | None = None
    ) -> None:
        writer.write(_error(status, code, message, challenge))
        with contextlib.suppress(Exception):
            await asyncio.wait_for(writer.drain(), 5)

    async def _one(self, reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        try:
            head = await asyncio.wait_for(reader.readuntil(b"\r\n\r\n"), self.header_timeout_s)
        except TimeoutError:
            msg = f"the request head did not arrive within {self.header_timeout_s:g} s"
            await self._reply(writer, 408, "request_timeout", msg)
            return
        except (asyncio.LimitOverrunError, ValueError):
            msg = f"request line and headers over {self.max_header_bytes:,} bytes"
            await self._reply(writer, 431, "headers_too_large", msg)
            return
        except asyncio.IncompleteReadError:
            return  # the client went away before finishing its request
        try:
            parsed = read_head(head)  # h11's reading, and refused when two readers could frame it differently
        except BadHead as e:
            await self._reply(writer, 400, "bad_request", str(e))
            return
        fields = parsed.fields
        if self.hosts is not None and (why := _foreign(fields, self.hosts)):
            await self._reply(writer, 421, "wrong_host", why)
            return
        if self.hosts is None and (why := _cross_site(fields)):
            await self._reply(writer, 403, "cross_site", why)
            return
        if self.token and not token_matches(fields.get(b"authorization", b""), self.token):
            msg = "missing or wrong token; send the header 'Authorization: Bearer <token>'"
            method, _, rest = parsed.line.decode("latin-1").partition(" ")
            page = wants_challenge(method, rest.split(" ", 1)[0].split("?", 1)[0])
            await self._reply(writer, 401, "unauthorized", msg, CHALLENGE if page else None)
            return
        got = await self._request_body(reader, writer, parsed, head)
        if got is None:
            return  # refused, with its answer
        head, body = got
        key = (parsed.line, body)
        if (answer := self.answers.get(key)) is not None:
            writer.write(answer)
            await asyncio.wait_for(writer.drain(), BODY_TIMEOUT_S)
            return
        if self.in_flight >= MAX_IN_FLIGHT:
            await self._reply(writer, 503, "busy", f"{MAX_IN_FLIGHT} requests are in progress; retry shortly")
            return
        self.in_flight += 1
        try:
            await self._exchange(_CONNECTION.sub(b"", head[:-2]) + b"\r\n" + body, head, writer, key)
        except OSError:
            await self._reply(writer, 503, "unavailable", "the service is starting or stopping; retry shortly")
        finally:
            self.in_flight -= 1

    async def _request_body(
        self, reader: asyncio.StreamReader, writer: asyncio.StreamWriter, parsed: RequestHead, head: bytes
    ) -> tuple[bytes, bytes] | None:
        """(the head to forward, the body), or None when the body was refused (the answer sent): a declared length
        read within the limit and budget, a chunked body read by h11 and forwarded with its length."""
        n = parsed.length
        if n is None and not parsed.chunked:
            return head, b""
        if n is not None and n > self.max_body_bytes:
            if n <= 16 * self.max_body_bytes:  # read and dropped first: a client still sending sees the 413
                with contextlib.suppress(TimeoutError, asyncio.IncompleteReadError):
                    await asyncio.wait_for(_discard(reader, n), BODY_TIMEOUT_S)
            msg = f"request body of {n:,} bytes; at most {self.max_body_bytes:,}"
            await self._reply(writer, 413, "body_too_large", msg)
            return None
        if n is not None and parsed.fields.get(b"expect", b"").lower() == b"100-continue":
            writer.write(b"HTTP/1.1 100 Continue\r\n\r\n")  # (curl waits a second for it before a body)
        # a chunked body is read whole, as h11 reads it, and forwarded with a length: one framing, JSON errors
        read = self._body(reader, n) if n is not None else self._chunked(reader, head)
        try:
            body = await asyncio.wait_for(read, BODY_TIMEOUT_S)
        except TimeoutError:
            msg = f"the request body did not arrive within {BODY_TIMEOUT_S:g} s"
            await self._reply(writer, 408, "request_timeout", msg)
            return None
        except _Busy:
            await self._reply(writer, 503, "busy", "too many request bodies are arriving at once; retry shortly")
            return None
        except _TooLarge:  # read and dropped first (at most 16 times the limit): a client still sending sees it
            with contextlib.suppress(TimeoutError, asyncio.IncompleteReadError, ConnectionError):
                await asyncio.wait_for(_discard(reader, 16 * self.max_body_bytes), 5)
            await self._reply(writer, 413, "body_too_large", f"request body over {self.max_body_bytes:,} bytes")
            return None
        except h11.RemoteProtocolError as e:
            await self._reply(writer, 400, "bad_request", f"malformed chunked body: {e}")
            return None
        if parsed.chunked:
            head = _CHUNKED.sub(b"", head[:-2]) + b"content-length: %d\r\n\r\n" % len(body)
        return head, body

    async def _chunked(self, reader: asyncio.StreamReader, head: bytes) -> bytes:
        """A chunked body read by h11 (the application's parser), counted against :data:`BODY_BUDGET` as it arrives
        and refused past ``max_body_bytes`` (:class:`_TooLarge`); malformed framing raises h11's error."""
        conn = h11.Connection(h11.SERVER)
        conn.receive_data(head)
        conn.next_event()  # the Request, already read by read_head
        parts: list[bytes] = []
        got = held = 0
        try:
            while True:
                event = conn.next_event()
                if isinstance(event, h11.Data):
                    got += len(event.data)
                    if got > self.max_body_bytes:
                        raise _TooLarge
                    parts.append(bytes(event.data))
                elif isinstance(event, h11.EndOfMessage):
                    return b"".join(parts)
                elif event is h11.NEED_DATA:
                    data = await reader.read(65536)
                    if self.buffered + len(data) > BODY_BUDGET:
                        raise _Busy
                    self.buffered += len(data)
                    held += len(data)
                    conn.receive_data(data)  # b"" at the end of the stream: h11 raises on a cut body
                else:
                    raise h11.RemoteProtocolError(f"unexpected {type(event).__name__}")
        finally:
            self.buffered -= held

    async def _body(self, reader: asyncio.StreamReader, n: int) -> bytes:
        """A declared body of ``n`` bytes, counted against :data:`BODY_BUDGET` as its bytes arrive (a declaration
        alone reserves nothing), released once it is whole."""
        parts: list[bytes] = []
        got = 0
        try:
            while got < n:
                data = await reader.read(min(65536, n - got))
                if not data:
                    raise asyncio.IncompleteReadError(b"".join(parts), n)
                if self.buffered + len(data) > BODY_BUDGET:
                    raise _Busy
                self.buffered += len(data)
                got += len(data)
                parts.append(data)
        finally:
            self.buffered -= got
        return b"".join(parts)

    async def _upstream(self) -> tuple[asyncio.StreamReader, asyncio.StreamWriter, bool]:
        """An idle kept-alive connection to the application (reused: True), else a new one."""
        while self._pool:
            up_reader, up_writer = self._pool.pop()
            if not up_writer.is_closing() and not up_reader.at_eof():
                return up_reader, up_writer, True
            up_writer.close()
        up_reader, up_writer = await asyncio.open_unix_connection(self.upstream)
        return up_reader, up_writer, False

    async def _exchange(
        self, request: bytes, head: bytes, writer: asyncio.StreamWriter, key: tuple[bytes, bytes]
    ) -> None:
        """One whole request to the application over a pooled connection; its response to the client, which is
        then closed (every request on the public socket passes the checks above); kept in :attr:`answers` under
        ``key`` when the application marked it repeatable."""
        for attempt in (0, 1):
            up_reader, up_writer, reused = await self._upstream()
            try:
                up_writer.write(request)
                await asyncio.wait_for(up_writer.drain(), BODY_TIMEOUT_S)
                reply = await asyncio.wait_for(up_reader.readuntil(b"\r\n\r\n"), self.answer_timeout_s)
                break
            except TimeoutError:
                up_writer.close()
                msg = f"the application did not answer within {self.answer_timeout_s:g} s"
                await self._reply(writer, 504, "timeout", msg)
                return
            except (ConnectionError, asyncio.IncompleteReadError):
                up_writer.close()
                if not reused or attempt:  # a kept-alive connection the application had closed: once more
                    raise ConnectionError("the application closed the connection") from None
        try:
            reusable = await self._relay(reply, head, up_reader, writer, key)
        except BaseException:
            up_writer.close()  # a client gone mid-response: the application's connection is not reused
            raise
        if reusable and len(self._pool) < POOL_SIZE:
            self._pool.append((up_reader, up_writer))
        else:
            up_writer.close()

    async def _relay(
        self,
        reply: bytes,
        head: bytes,
        up_reader: asyncio.StreamReader,
        writer: asyncio.StreamWriter,
        key: tuple[bytes, bytes] | None = None,
    ) -> bool:
        """The application's response (its head already read) to the client; whether its connection can be reused.
        A whole 200 response marked with :data:`STORE_HEADER` is kept under ``key``."""
        status = reply.split(b" ", 2)[1] if reply.count(b" ") >= 1 else b""
        fields = _fields(reply)
        out_head = _STORE.sub(b"", _CONNECTION.sub(b"", reply[:-2])) + b"connection: close\r\n\r\n"
        writer.write(out_head)
        reusable = fields.get(b"connection", b"").lower() != b"close"
        length = fields.get(b"content-length")
        if (
            key is not None
            and status == b"200"
            and not head.startswith(b"HEAD ")
            and STORE_HEADER in fields
            and length is not None
            and length.isdigit()
            and int(length) <= ANSWER_MAX_BYTES
        ):
            body = await up_reader.readexactly(int(length))
            writer.write(body)
            self.answers.put(key, out_head + body)
        elif head.startswith(b"HEAD ") or status in (b"204", b"304") or status.startswith(b"1"):
            pass  # no body
        elif length is not None and length.isdigit():
            left = int(length)
            while left > 0:
                data = await up_reader.read(min(65536, left))
                if not data:
                    reusable = False
                    break
                writer.write(data)
                left -= len(data)
                await asyncio.wait_for(writer.drain(), BODY_TIMEOUT_S)
        else:  # no length: the body ends with the connection
            reusable = False
            while data := await up_reader.read(65536):
                writer.write(data)
                await asyncio.wait_for(writer.drain(), BODY_TIMEOUT_S)
        await asyncio.wait_for(writer.drain(), BODY_TIMEOUT_S)
        return reusable


def run_front(
    sock: socket.socket,
    upstream: str,
    token: str | None,
    max_header_bytes: int,
    max_body_bytes: int,
    header_timeout_s: float = HEADER_TIMEOUT_S,
    started: Connection | None = None,
    answer_timeout_s: float = ANSWER_TIMEOUT_S,
) -> None:
    """A front door's process: accept on ``sock`` (listening) and forward to ``upstream`` until the process that
    started this one ends, even by SIGKILL (no orphan keeps the port), or SIGINT/SIGTERM. ``started`` is sent
    "accepting" once the door accepts."""
    hosts = None if token else LOOPBACK_HOSTS  # with a token, the token is the guard (and off-loopback hosts vary)
    front = Front(upstream, token, max_header_bytes, max_body_bytes, header_timeout_s, answer_timeout_s, hosts)

    async def main() -> None:
        loop = asyncio.get_running_loop()
        done: asyncio.Future[None] = loop.create_future()

        def parent_ended() -> None:
            if not done.done():
                done.set_result(None)

        parent = mp.parent_process()
        if parent is not None:
            loop.add_reader(parent.sentinel, parent_ended)
        outer = await asyncio.start_server(front.handle, sock=sock, limit=max_header_bytes)
        async with outer:
            if started is not None:
                started.send("accepting")
                started.close()
            await done

    with contextlib.suppress(KeyboardInterrupt):
        asyncio.run(main())
