"""Issue 32's attacks against ``usd-text2mat serve`` on loopback, each followed by what a client then sees.

    .venv/bin/python bench/serve_attacks.py          # ~1 minute; prints a Markdown table (or --json)

Starts the service with ``--root`` a temporary folder holding a one-mesh stage, then, in turn:

* **smuggle**: an obs-fold head carrying a pipelined ``/v1/predict`` for "pink rubber" in its "body"; then a
  client's own predict of "polished brass", twice (the second from the door's answer cache): what each got;
* **bare LF**: 256 connections that send a head with a bare LF and a declared body, and then nothing;
* **declared bodies**: 64 connections that declare a 4 MiB body and send nothing; then a POST;
* **dead worker**: one idle worker process killed with SIGKILL; then four applies;
* **health**: ``/v1/health`` timed 20 times during each attack (its sockets still open) and after, max in ms
  (target <= 100 ms);
* **SIGINT**: the seconds the service takes to stop with the bare-LF sockets still open (target <= 5 s).

Timings are wall-clock on this machine; nothing here is asserted in tests (tests/app/test_front.py,
tests/app/test_http_head.py and tests/app/test_workers.py hold the behaviour).
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from urllib.parse import urlparse

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from usd_text2mat.app.client import Client  # noqa: E402

STAGE = (
    '#usda 1.0\n(\n    defaultPrim = "World"\n)\ndef Xform "World"\n{\n    def Mesh "Table"\n    {\n'
    + "        int[] faceVertexCounts = [3]\n        int[] faceVertexIndices = [0, 1, 2]\n"
    + "        point3f[] points = [(0, 0, 0), (1, 0, 0), (0, 1, 0)]\n    }\n}\n"
)


def _connect(url: str) -> socket.socket:
    u = urlparse(url)
    s = socket.create_connection((u.hostname or "127.0.0.1", u.port or 80), timeout=10)
    return s


def _raw(url: str, data: bytes) -> bytes:
    with _connect(url) as s:
        s.sendall(data)
        s.shutdown(socket.SHUT_WR)
        chunks = []
        while chunk := s.recv(65536):
            chunks.append(chunk)
    return b"".join(chunks)


def _health_ms(client: Client, n: int = 20) -> float:
    worst = 0.0
    for _ in range(n):
        t = time.perf_counter()
        client.health()
        worst = max(worst, (time.perf_counter() - t) * 1000)
    return worst


def _held(url: str, n: int, head: bytes) -> list[socket.socket]:
    out = []
    for _ in range(n):
        s = _connect(url)
        s.sendall(head)
        out.append(s)
    return out


def _children(pid: int) -> list[int]:
    out = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid:
                out.append(int(entry.name))
    return out


def _rss_kb(pid: int) -> int:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1])
    return 0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    tmp = Path(tempfile.mkdtemp(prefix="t2m-attacks-"))
    (tmp / "scene.usda").write_text(STAGE)
    exe = Path(sys.executable).with_name("usd-text2mat")
    proc = subprocess.Popen(
        [str(exe), "serve", "--port", "0", "--json", "--root", str(tmp), "--workers", "2"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    out: dict[str, object] = {}
    held: list[socket.socket] = []
    try:
        assert proc.stdout is not None
        url = json.loads(proc.stdout.readline())["url"]
        client = Client(url)
        client.predict(["warm"])
        body = b'{"prompts": ["pink rubber"]}'
        inner = b"POST /v1/predict HTTP/1.1\r\nHost: 127.0.0.1\r\ncontent-length: %d\r\n\r\n%s" % (len(body), body)
        fold = b"POST /v1/predict HTTP/1.1\r\nHost: 127.0.0.1\r\nX-A: a\r\n Content-Length: %d\r\n\r\n%s" % (
            len(inner),
            inner,
        )
        out["smuggle: door answers"] = _raw(url, fold).split(b"\r\n", 1)[0].decode()
        got = [client.predict(["polished brass"])[0]["prompt"] for _ in range(2)]
        out["smuggle: a client's own prompt comes back"] = got == ["polished brass"] * 2
        held = _held(url, 256, b"POST /v1/predict HTTP/1.1\r\nHost: 127.0.0.1\r\nX-A: a\nContent-Length: 19\r\n\r\n")
        out["bare LF x256: health max ms during"] = round(_health_ms(client), 1)
        declared = _held(url, 64, b"POST /v1/predict HTTP/1.1\r\nHost: 127.0.0.1\r\ncontent-length: 4194304\r\n\r\n")
        try:
            out["declared bodies x64: a POST answers"] = client.predict(["oak"])[0]["prompt"] == "oak"
            out["declared bodies x64: health max ms during"] = round(_health_ms(client), 1)
        finally:
            for s in declared:
                s.close()
        client.apply("scene.usda", "The table is oak.", dry_run=True)  # every worker started
        # the worker processes hold the predictor and pxr: the children with the most memory (the front door and
        # multiprocessing's resource tracker hold little)
        victim = max(_children(proc.pid), key=_rss_kb)
        os.kill(victim, signal.SIGKILL)
        time.sleep(0.5)
        codes = []
        for _ in range(4):
            try:
                client.apply("scene.usda", "The table is oak.", dry_run=True)
                codes.append(200)
            except Exception as e:  # noqa: BLE001 - a bench reports what it saw
                codes.append(getattr(e, "status", 0) or 500)
        out["dead worker: four applies answered"] = codes
        out["health max ms after"] = round(_health_ms(client), 1)
        t = time.perf_counter()
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(30)
            out["SIGINT: seconds to stop (256 bare-LF sockets open)"] = round(time.perf_counter() - t, 2)
        except subprocess.TimeoutExpired:
            out["SIGINT: seconds to stop (256 bare-LF sockets open)"] = "did not stop in 30 s"
    finally:
        for s in held:
            s.close()
        if proc.poll() is None:
            proc.kill()
    if a.json:
        print(json.dumps(out, indent=2))
        return 0
    print("| measurement | value |\n|---|---|")
    for k, v in out.items():
        print(f"| {k} | {v} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
