"""A cheap HTTP load generator for the service benchmarks: ``clients`` asyncio tasks in one thread, each sending
one request per connection (``Connection: close``, as the service answers) and timing it from connect to the
last byte of the response.

Why not the stdlib client in 64 threads: its own cost sets the tail. Against a server that does no work at all
(:func:`null_server`, on these two cores) 64 urllib threads measured p50 43.5 ms and p99 115 ms, and this
generator p50 24.6 ms and p99 33.4 ms, in one run of ``bench/serve_hostile.py --only floor``: with threads a p99
target of 50 ms could not be seen whatever the service did.
"""

from __future__ import annotations

import asyncio
import json
import multiprocessing as mp
import threading
import time
import urllib.error
import urllib.request
from collections.abc import Callable
from dataclasses import dataclass, field

__all__ = ["Request", "Tally", "crowd", "null_server", "threaded_crowd"]


@dataclass(frozen=True)
class Request:
    """One request to send: its kind (the name its latencies are tallied under), method, path and JSON body."""

    kind: str
    method: str
    path: str
    body: object = None


@dataclass
class Tally:
    """What a crowd run saw: latencies (seconds) per request kind, status counts, connection errors."""

    seconds: float
    latencies: dict[str, list[float]] = field(default_factory=dict)
    statuses: dict[int, int] = field(default_factory=dict)
    errors: int = 0

    @property
    def requests(self) -> int:
        return sum(self.statuses.values())

    def count_5xx(self) -> int:
        return sum(n for s, n in self.statuses.items() if s >= 500)


def pct(xs: list[float], q: float) -> float:
    s = sorted(xs)
    return s[min(len(s) - 1, int(round(q * (len(s) - 1))))]


async def _send(host: str, port: int, req: Request, token: str | None) -> int:
    body = b"" if req.body is None else json.dumps(req.body).encode()
    head = f"{req.method} {req.path} HTTP/1.1\r\nHost: {host}:{port}\r\nConnection: close\r\n"
    if token:
        head += f"Authorization: Bearer {token}\r\n"
    if req.body is not None:
        head += f"Content-Type: application/json\r\nContent-Length: {len(body)}\r\n"
    reader, writer = await asyncio.open_connection(host, port)
    try:
        writer.write(head.encode() + b"\r\n" + body)
        await writer.drain()
        status_line = await reader.readline()
        await reader.read()  # the rest, until the service closes the connection
        return int(status_line.split(b" ", 2)[1])
    finally:
        writer.close()


async def _crowd(
    url: str, clients: int, seconds: float, next_request: Callable[[int, int], Request], token: str | None
) -> Tally:
    host, port = url.removeprefix("http://").rsplit(":", 1)
    host = host.strip("[]")
    tally = Tally(seconds)
    stop = time.perf_counter() + seconds

    async def client(i: int) -> None:
        k = 0
        while time.perf_counter() < stop:
            req = next_request(i, k)
            k += 1
            t = time.perf_counter()
            try:
                status = await asyncio.wait_for(_send(host, int(port), req, token), 120)
            except (OSError, asyncio.IncompleteReadError, TimeoutError, ValueError, IndexError):
                tally.errors += 1
                continue
            tally.statuses[status] = tally.statuses.get(status, 0) + 1
            if status < 500:
                tally.latencies.setdefault(req.kind, []).append(time.perf_counter() - t)

    await asyncio.gather(*(client(i) for i in range(clients)))
    return tally


def crowd(
    url: str,
    clients: int,
    seconds: float,
    next_request: Callable[[int, int], Request],
    token: str | None = None,
) -> Tally:
    """``clients`` concurrent clients for ``seconds``; client ``i``'s ``k``-th request is ``next_request(i, k)``."""
    return asyncio.run(_crowd(url, clients, seconds, next_request, token))


def threaded_crowd(url: str, clients: int, seconds: float, next_request: Callable[[int, int], Request]) -> Tally:
    """The same crowd as :func:`crowd` from ``clients`` threads with the stdlib client (urllib), for comparison."""
    tally = Tally(seconds)
    lock = threading.Lock()
    stop = time.perf_counter() + seconds

    def client(i: int) -> None:
        k = 0
        while time.perf_counter() < stop:
            req = next_request(i, k)
            k += 1
            data = None if req.body is None else json.dumps(req.body).encode()
            r = urllib.request.Request(url + req.path, data=data, method=req.method)
            if data is not None:
                r.add_header("Content-Type", "application/json")
            t = time.perf_counter()
            try:
                with urllib.request.urlopen(r, timeout=120) as resp:  # noqa: S310 - a loopback URL
                    resp.read()
                    status = resp.status
            except urllib.error.HTTPError as e:
                status = e.code
            except OSError:
                with lock:
                    tally.errors += 1
                continue
            with lock:
                tally.statuses[status] = tally.statuses.get(status, 0) + 1
                if status < 500:
                    tally.latencies.setdefault(req.kind, []).append(time.perf_counter() - t)

    threads = [threading.Thread(target=client, args=(i,)) for i in range(clients)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    return tally


def _null(port_out: mp.SimpleQueue) -> None:  # type: ignore[type-arg]
    async def handle(reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        body = b'{"predictions": []}'
        try:
            head = await reader.readuntil(b"\r\n\r\n")
            for line in head.split(b"\r\n"):
                if line.lower().startswith(b"content-length:"):
                    await reader.readexactly(int(line.split(b":", 1)[1]))
            writer.write(b"HTTP/1.1 200 OK\r\ncontent-length: %d\r\nconnection: close\r\n\r\n%s" % (len(body), body))
            await writer.drain()
        except (OSError, asyncio.IncompleteReadError, asyncio.LimitOverrunError):
            pass
        finally:
            writer.close()

    async def main() -> None:
        server = await asyncio.start_server(handle, "127.0.0.1", 0)
        port_out.put(server.sockets[0].getsockname()[1])
        await server.serve_forever()

    asyncio.run(main())


class null_server:  # noqa: N801 - used as a context manager, like open()
    """A do-nothing HTTP server in its own process (every request: 200 and a tiny JSON body), to measure a load
    generator's own floor: ``with null_server() as url: crowd(url, ...)``."""

    def __enter__(self) -> str:
        ctx = mp.get_context("spawn")
        q = ctx.SimpleQueue()
        self._proc = ctx.Process(target=_null, args=(q,), daemon=True)
        self._proc.start()
        return f"http://127.0.0.1:{q.get()}"

    def __exit__(self, *exc: object) -> None:
        self._proc.kill()
        self._proc.join(5)
