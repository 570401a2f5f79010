"""The front door (``app/front.py``) on its own: answers the application marks repeatable are kept and served at the
door, after the token check; nothing else is kept. The upstream here is a small counting HTTP server on a Unix
socket, so the test can see which requests reached it (the real service is driven in tests/app/test_serve.py)."""

from __future__ import annotations

import asyncio
import json
from pathlib import Path

from usd_text2mat.app.front import ANSWER_MAX_BYTES, STORE_HEADER, Answers, Front


class Upstream:
    """Answers every request with 200 and a JSON body naming how many requests it has seen; ``mark`` adds the
    store header; ``status``/``size`` shape the reply."""

    def __init__(self, mark: bool = True, status: int = 200, size: int = 0) -> None:
        self.seen = 0
        self.mark, self.status, self.size = mark, status, size

    async def handle(self, reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        try:
            await self._serve(reader, writer)
        except asyncio.CancelledError:
            pass  # the test's loop is ending (see test_a_connection_cut_short_by_shutdown_ends_quietly)

    async def _serve(self, reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        while True:
            try:
                head = await reader.readuntil(b"\r\n\r\n")
            except (asyncio.IncompleteReadError, ConnectionError):
                break
            for line in head.split(b"\r\n"):
                if line.lower().startswith(b"content-length:"):
                    await reader.readexactly(int(line.split(b":", 1)[1]))
            self.seen += 1
            body = json.dumps({"seen": self.seen, "pad": "x" * self.size}).encode()
            mark = STORE_HEADER + b": repeatable\r\n" if self.mark else b""
            writer.write(
                b"HTTP/1.1 %d X\r\ncontent-type: application/json\r\ncontent-length: %d\r\n%s\r\n%s"
                % (self.status, len(body), mark, body)
            )
            await writer.drain()
        writer.close()


async def exchange(port: int, body: bytes, token: str | None = None) -> tuple[bytes, bytes]:
    reader, writer = await asyncio.open_connection("127.0.0.1", port)
    auth = f"Authorization: Bearer {token}\r\n".encode() if token else b""
    writer.write(
        b"POST /v1/predict HTTP/1.1\r\nHost: x\r\n%scontent-type: application/json\r\ncontent-length: %d\r\n\r\n%s"
        % (auth, len(body), body)
    )
    await writer.drain()
    data = await reader.read()
    writer.close()
    head, _, rest = data.partition(b"\r\n\r\n")
    return head, rest


def run_door(tmp_path: Path, upstream: Upstream, requests: list[tuple[bytes, str | None]], token: str | None = None):  # type: ignore[no-untyped-def]
    async def main() -> list[tuple[bytes, bytes]]:
        sock = str(tmp_path / "app.sock")
        app = await asyncio.start_unix_server(upstream.handle, sock)
        front = Front(sock, token, 65536, 4 * 1024 * 1024)
        door = await asyncio.start_server(front.handle, "127.0.0.1", 0)
        port = door.sockets[0].getsockname()[1]
        out = [await exchange(port, body, tok) for body, tok in requests]
        door.close()
        app.close()
        return out

    return asyncio.run(main())


def test_a_marked_answer_is_served_at_the_door_the_second_time(tmp_path: Path) -> None:
    up = Upstream()
    body = b'{"prompts": ["polished brass"]}'
    (h1, b1), (h2, b2), (h3, b3) = run_door(tmp_path, up, [(body, None), (body, None), (b'{"prompts": ["oak"]}', None)])
    assert up.seen == 2  # the repeat never reached the application; the other body did
    assert b1 == b2 == b'{"seen": 1, "pad": ""}' and json.loads(b3)["seen"] == 2
    for h in (h1, h2, h3):
        assert h.startswith(b"HTTP/1.1 200") and STORE_HEADER not in h.lower() and b"connection: close" in h


def test_unmarked_failed_or_large_answers_are_not_kept(tmp_path: Path) -> None:
    body = b'{"prompts": ["oak"]}'
    for up in (Upstream(mark=False), Upstream(status=422), Upstream(size=ANSWER_MAX_BYTES)):
        answers = run_door(tmp_path, up, [(body, None), (body, None)])
        assert up.seen == 2, (up.mark, up.status, up.size)
        assert json.loads(answers[1][1])["seen"] == 2


def test_the_token_is_checked_before_a_kept_answer_is_served(tmp_path: Path) -> None:
    up = Upstream()
    body = b'{"prompts": ["oak"]}'
    ok, refused = run_door(tmp_path, up, [(body, "t" * 16), (body, None)], token="t" * 16)
    assert ok[0].startswith(b"HTTP/1.1 200") and refused[0].startswith(b"HTTP/1.1 401") and up.seen == 1
    assert json.loads(refused[1])["error"]["code"] == "unauthorized"


def test_answers_are_bounded_least_recently_used_first() -> None:
    a = Answers(maxsize=2)
    a.put((b"r", b"1"), b"one")
    a.put((b"r", b"2"), b"two")
    assert a.get((b"r", b"1")) == b"one"  # now the most recently used
    a.put((b"r", b"3"), b"three")
    assert len(a) == 2 and a.get((b"r", b"2")) is None and a.get((b"r", b"1")) == b"one"


def test_answers_are_bounded_in_bytes_too() -> None:
    a = Answers(maxsize=100, maxbytes=1_000)
    for i in range(10):
        a.put((b"POST /v1/predict HTTP/1.1", str(i).encode()), b"x" * 300)
    assert a.nbytes <= 1_000 and len(a) == 3 and a.get((b"POST /v1/predict HTTP/1.1", b"9")) is not None
    line = b"POST /v1/predict HTTP/1.1"
    a.put((line, b"9"), b"y")  # replacing an answer gives its bytes back: keys 7, 8, 9 remain
    assert a.nbytes == 3 * (len(line) + 1) + 300 + 300 + 1


def test_a_connection_cut_short_by_shutdown_ends_quietly(tmp_path: Path) -> None:
    """Ctrl-C while the door relays a long answer to a client that is not reading: asyncio.run cancels the
    connection's task mid-drain. It ends quietly (Python 3.11 reported a handler that ends cancelled as an
    'Exception in callback' with a traceback: a CI run of the Ctrl-C test in tests/app/test_serve.py caught it)."""
    errors: list[str] = []

    async def main() -> None:
        asyncio.get_running_loop().set_exception_handler(lambda _loop, ctx: errors.append(str(ctx.get("message"))))
        sock = str(tmp_path / "app.sock")
        up = Upstream(mark=False, size=16 * 1024 * 1024)
        await asyncio.start_unix_server(up.handle, sock)
        front = Front(sock, None, 65536, 4 * 1024 * 1024)
        door = await asyncio.start_server(front.handle, "127.0.0.1", 0)
        _, writer = await asyncio.open_connection("127.0.0.1", door.sockets[0].getsockname()[1])
        body = b'{"prompts": ["oak"]}'
        writer.write(b"POST /v1/predict HTTP/1.1\r\nHost: x\r\ncontent-length: %d\r\n\r\n%s" % (len(body), body))
        await writer.drain()
        for _ in range(100):  # until the upstream has answered and the door is writing it out
            if up.seen:
                break
            await asyncio.sleep(0.05)
        await asyncio.sleep(0.5)
        assert up.seen == 1 and front.open == 1  # the door is stuck relaying to a client that does not read
        # returning now: asyncio.run cancels every task left, the door's connection among them, as Ctrl-C does

    asyncio.run(main())
    assert errors == []


async def _raw(port: int, data: bytes) -> bytes:
    reader, writer = await asyncio.open_connection("127.0.0.1", port)
    writer.write(data)
    await writer.drain()
    out = await asyncio.wait_for(reader.read(), 5)
    writer.close()
    return out


def test_a_smuggled_request_is_refused_and_never_reaches_the_application_or_the_answers(tmp_path: Path) -> None:
    """Issue 32: an obs-fold line that h11 folds and a line reader takes for a Content-Length carried a second,
    pipelined request whose answer the door kept for another client. Now: a JSON 400 before anything is
    forwarded; the next client gets its own answer; a bare LF with no body no longer leaves h11 waiting."""
    smuggled = b'POST /v1/predict HTTP/1.1\r\nHost: x\r\ncontent-length: 25\r\n\r\n{"prompts": ["pink rubber"]}'
    fold = b"POST /v1/predict HTTP/1.1\r\nHost: x\r\nX-A: a\r\n Content-Length: %d\r\n\r\n%s" % (
        len(smuggled),
        smuggled,
    )
    bare_lf = b"POST /v1/predict HTTP/1.1\r\nHost: x\r\nX-A: a\nContent-Length: 19\r\n\r\n"

    async def main() -> tuple[list[bytes], tuple[bytes, bytes], int]:
        sock = str(tmp_path / "app.sock")
        up = Upstream()
        app = await asyncio.start_unix_server(up.handle, sock)
        front = Front(sock, None, 65536, 4 * 1024 * 1024)
        door = await asyncio.start_server(front.handle, "127.0.0.1", 0)
        port = door.sockets[0].getsockname()[1]
        refused = [await _raw(port, fold), await _raw(port, bare_lf)]
        own = await exchange(port, b'{"prompts": ["polished brass"]}')
        door.close()
        app.close()
        return refused, own, up.seen

    refused, (head, body), seen = asyncio.run(main())
    for answer in refused:
        assert answer.startswith(b"HTTP/1.1 400") and b'"code": "bad_request"' in answer, answer[:200]
    assert seen == 1 and b" 200 " in head and json.loads(body)["seen"] == 1, "only the plain request was forwarded"


def test_the_body_budget_counts_bytes_that_arrive_not_declarations(tmp_path: Path) -> None:
    """Issue 32: 64 connections that declared a 4 MiB body and sent nothing made every POST 503 for a minute."""

    async def main() -> bytes:
        sock = str(tmp_path / "app.sock")
        app = await asyncio.start_unix_server(Upstream().handle, sock)
        front = Front(sock, None, 65536, 4 * 1024 * 1024)
        door = await asyncio.start_server(front.handle, "127.0.0.1", 0)
        port = door.sockets[0].getsockname()[1]
        idle = []
        for _ in range(80):
            _, w = await asyncio.open_connection("127.0.0.1", port)
            w.write(b"POST /v1/predict HTTP/1.1\r\nHost: x\r\ncontent-length: 4194304\r\n\r\n")
            await w.drain()
            idle.append(w)
        await asyncio.sleep(0.2)
        head, _ = await exchange(port, b'{"prompts": ["oak"]}')
        for w in idle:
            w.close()
        door.close()
        app.close()
        return head

    assert b" 200 " in asyncio.run(main())


def test_chunked_bodies_are_read_by_h11_and_malformed_ones_get_a_json_400(tmp_path: Path) -> None:
    """Issue 32: uvicorn's own 400s were plain text - a malformed chunked body reached it. The door now reads a
    chunked body whole, as h11 reads it, and forwards it with a length; framing errors are its JSON 400."""
    good = (
        b'POST /v1/predict HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: chunked\r\n\r\n5\r\n{"a":\r\n2\r\n1}\r\n0\r\n\r\n'
    )
    bad = b"POST /v1/predict HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: chunked\r\n\r\nZZ\r\nxx\r\n0\r\n\r\n"

    async def main() -> tuple[bytes, bytes, int]:
        sock = str(tmp_path / "app.sock")
        up = Upstream(mark=False)
        app = await asyncio.start_unix_server(up.handle, sock)
        front = Front(sock, None, 65536, 4 * 1024 * 1024)
        door = await asyncio.start_server(front.handle, "127.0.0.1", 0)
        port = door.sockets[0].getsockname()[1]
        answers = (await _raw(port, good), await _raw(port, bad))
        door.close()
        app.close()
        return answers[0], answers[1], up.seen

    ok, refused, seen = asyncio.run(main())
    assert ok.startswith(b"HTTP/1.1 200") and seen == 1, ok[:100]
    assert refused.startswith(b"HTTP/1.1 400") and b'"code": "bad_request"' in refused and b"chunked" in refused


def test_without_a_token_the_door_answers_only_to_its_loopback_names(tmp_path: Path) -> None:
    """Review finding: a DNS-rebinding page (its own domain resolving to 127.0.0.1) could call the token-less
    lookdev service; a request must name the service by a loopback name, and a cross-site Origin is refused."""
    from usd_text2mat.app.front import LOOPBACK_HOSTS

    asks = {
        "own name": b"GET /v1/health HTTP/1.1\r\nHost: 127.0.0.1:8765\r\n\r\n",
        "localhost": b"GET /v1/health HTTP/1.1\r\nHost: localhost:8765\r\nOrigin: http://localhost:8765\r\n\r\n",
        "rebound": b"GET /v1/health HTTP/1.1\r\nHost: evil.example:8765\r\n\r\n",
        "cross-site": b"GET /v1/health HTTP/1.1\r\nHost: 127.0.0.1:8765\r\nOrigin: https://evil.example\r\n\r\n",
    }

    async def main() -> dict[str, bytes]:
        sock = str(tmp_path / "app.sock")
        app = await asyncio.start_unix_server(Upstream(mark=False).handle, sock)
        front = Front(sock, None, 65536, 4 * 1024 * 1024, hosts=LOOPBACK_HOSTS)
        door = await asyncio.start_server(front.handle, "127.0.0.1", 0)
        port = door.sockets[0].getsockname()[1]
        out = {k: (await _raw(port, v)).split(b"\r\n", 1)[0] for k, v in asks.items()}
        door.close()
        app.close()
        return out

    got = asyncio.run(main())
    assert got["own name"].startswith(b"HTTP/1.1 200") and got["localhost"].startswith(b"HTTP/1.1 200")
    assert got["rebound"].startswith(b"HTTP/1.1 421") and got["cross-site"].startswith(b"HTTP/1.1 421"), got
