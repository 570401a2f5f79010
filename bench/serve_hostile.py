"""Issue 23's load and attack measurements against ``usd-text2mat serve`` on loopback. Starts the service,
measures, stops it; prints a Markdown table (or ``--json``). Nothing here is asserted in tests.

    .venv/bin/python bench/serve_hostile.py                 # ~4 minutes
    .venv/bin/python bench/serve_hostile.py --prompts 40000 # the issue's RSS plateau run (longer)

* **RSS plateau**: unique new prompts in requests of 50; the service's resident memory (``/proc/PID/status`` of
  its process and the processes under it) every 5,000 prompts. Warm-up is the first half (the bounded caches
  fill); target: <= +100 MB over the second.
* **64 clients** (``crowd``): 64 concurrent clients of bench/loadgen.py (asyncio, one thread) for 20 s, each
  sending a new predict, a cached predict and a health check in turn; counts of 5xx answers and connection
  errors, and each kind's p50/p99. Target: no 5xx, cached p99 <= 50 ms.
* **cached only**: the same 64 clients sending only the cached predict; and, when ``wrk`` is installed, the
  cached predict from ``wrk`` with 64 connections (a client that costs little CPU). Targets: p99 <= 50 ms,
  >= 1,000 cached requests/s.
* **floor**: the same 64 clients against a server that does nothing (bench/loadgen.py's ``null_server``), from
  the asyncio generator ``crowd`` uses and from 64 stdlib-client threads: what the instrument itself costs.
* **half-open connections**: as many sockets as the file-descriptor limit allows (at most 20,000) connect and
  send an unfinished request line; meanwhile /v1/health is timed. Target: health within 100 ms.
"""

from __future__ import annotations

import argparse
import json
import resource
import socket
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))

import loadgen  # noqa: E402
from loadgen import Request  # noqa: E402
from serve_load import stop  # noqa: E402

from usd_text2mat.app.client import Client, ServiceError, ServiceUnavailable  # noqa: E402

FINISHES = ["matte", "glossy", "brushed", "polished", "worn", "satin", "rough", "hammered", "aged", "frosted"]
COLOURS = ["red", "blue", "green", "black", "white", "grey", "yellow", "orange", "purple", "brown", "pink", "teal"]
NOUNS = [
    "oak", "walnut", "steel", "brass", "copper", "marble", "granite", "glass", "leather", "velvet", "linen", "silk",
    "plastic", "rubber", "ceramic", "porcelain", "concrete", "slate", "bronze", "silver", "gold", "pine", "maple",
    "cherry", "birch", "teak", "cork", "felt", "wool", "cotton", "denim", "suede", "jade", "onyx", "pewter", "tin",
    "zinc", "nickel", "chrome", "aluminium", "terracotta", "sandstone", "limestone", "obsidian", "bamboo", "wicker",
]  # fmt: skip


def unique_prompts(n: int) -> list[str]:
    """``n`` distinct prompts as people write them: finish + colour + material, then a second material."""
    out = []
    for i in range(n):
        f, c = FINISHES[i % len(FINISHES)], COLOURS[(i // len(FINISHES)) % len(COLOURS)]
        a = NOUNS[(i // (len(FINISHES) * len(COLOURS))) % len(NOUNS)]
        b = NOUNS[(i // (len(FINISHES) * len(COLOURS) * len(NOUNS))) % len(NOUNS)]
        out.append(f"{f} {c} {a}" + (f" with {b} inlay" if i >= len(FINISHES) * len(COLOURS) * len(NOUNS) else ""))
    return out


def rss_mb(pid: int) -> float:
    """Resident memory of the service: its process and every process under it (the front door, the apply
    workers), from ``/proc``."""
    total = 0.0
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            total += int(line.split()[1]) / 1024
    for task in Path(f"/proc/{pid}/task").iterdir():
        for child in (task / "children").read_text().split():
            total += rss_mb(int(child))
    return total


def plateau(url: str, pid: int, n: int) -> dict[str, float]:
    """RSS at the start and after every 5,000 prompts. Warm-up: the first half - the bounded in-memory caches
    (``cache.MEMORY_ENTRIES`` = 20,000 entries) fill there; the plateau is the growth over the second half."""
    c = Client(url)
    prompts = unique_prompts(n)
    out: dict[str, float] = {"prompts": n, "rss_at_0_mb": rss_mb(pid)}
    for i in range(0, n, 50):
        c.predict(prompts[i : i + 50])
        if (i + 50) % 5_000 == 0:
            out[f"rss_at_{i + 50}_mb"] = rss_mb(pid)
    half = f"rss_at_{(n // 2) // 5_000 * 5_000}_mb"
    out["growth_over_second_half_mb"] = rss_mb(pid) - out.get(half, out["rss_at_0_mb"])
    return out


def crowd(url: str, clients: int, seconds: float) -> dict[str, float]:
    """``clients`` concurrent clients (bench/loadgen.py), each sending a new predict, a cached predict and a health
    check in turn; the cached predicts' latency percentiles, counts of 5xx and connection errors."""
    cached = "polished brass"
    Client(url).predict([cached])
    fresh = iter(unique_prompts(200_000)[100_000:])  # not among the plateau run's

    def next_request(i: int, k: int) -> Request:
        if k % 3 == 0:
            return Request("new", "POST", "/v1/predict", {"prompts": [next(fresh)]})
        if k % 3 == 1:
            return Request("cached", "POST", "/v1/predict", {"prompts": [cached]})
        return Request("health", "GET", "/v1/health")

    return summary(loadgen.crowd(url, clients, seconds, next_request), clients)


def cached_only(url: str, clients: int, seconds: float) -> dict[str, float]:
    """``clients`` concurrent clients sending only the cached predict (bench/loadgen.py)."""
    cached = Request("cached", "POST", "/v1/predict", {"prompts": ["polished brass"]})
    Client(url).predict(["polished brass"])
    return summary(loadgen.crowd(url, clients, seconds, lambda i, k: cached), clients)


def wrk(url: str, clients: int, seconds: float) -> dict[str, float]:
    """The cached predict from ``wrk`` (a C load generator: ``apt-get install wrk``), one thread and ``clients``
    connections, when it is installed: the service measured with a client that costs little CPU."""
    import re
    import shutil
    import tempfile

    exe = shutil.which("wrk")
    if exe is None:
        return {"installed": 0}
    Client(url).predict(["polished brass"])
    with tempfile.NamedTemporaryFile("w", suffix=".lua", delete=False) as f:
        f.write('wrk.method = "POST"\nwrk.body = \'{"prompts": ["polished brass"]}\'\n')
        f.write('wrk.headers["Content-Type"] = "application/json"\n')
    try:
        cmd = [exe, "-t1", f"-c{clients}", f"-d{int(seconds)}s", "--latency", "-s", f.name, url + "/v1/predict"]
        text = subprocess.run(cmd, capture_output=True, text=True, check=True).stdout
    finally:
        Path(f.name).unlink()

    def ms(label: str) -> float:
        m = re.search(rf"{label}\s+([\d.]+)(us|ms|s)\b", text)
        if m is None:
            return float("nan")
        return float(m.group(1)) * {"us": 0.001, "ms": 1.0, "s": 1000.0}[m.group(2)]

    rate = re.search(r"Requests/sec:\s+([\d.]+)", text)
    non2xx = re.search(r"Non-2xx or 3xx responses:\s+(\d+)", text)
    return {
        "installed": 1,
        "connections": clients,
        "seconds": seconds,
        "requests_per_s": float(rate.group(1)) if rate else float("nan"),
        "non_2xx": int(non2xx.group(1)) if non2xx else 0,
        "p50_ms": ms("50%"),
        "p99_ms": ms("99%"),
    }


def summary(t: loadgen.Tally, clients: int) -> dict[str, float]:
    out: dict[str, float] = {
        "clients": clients,
        "seconds": t.seconds,
        "requests": t.requests,
        "requests_per_s": t.requests / t.seconds,
        "5xx": t.count_5xx(),
        "503": t.statuses.get(503, 0),
        "errors": t.errors,
    }
    for kind, lat in sorted(t.latencies.items()):
        out[f"{kind}_n"] = len(lat)
        out[f"{kind}_p50_ms"] = 1000 * statistics.median(lat)
        out[f"{kind}_p99_ms"] = 1000 * loadgen.pct(lat, 0.99)
    return out


def floor(clients: int, seconds: float) -> dict[str, float]:
    """The load generators' own floors: the same clients against a server that does no work, from bench/loadgen.py
    (asyncio, what ``crowd`` uses) and from threads with the stdlib client."""
    same = Request("cached", "POST", "/v1/predict", {"prompts": ["x"]})
    with loadgen.null_server() as url:
        asyncio_floor = summary(loadgen.crowd(url, clients, seconds, lambda i, k: same), clients)
        threads_floor = summary(loadgen.threaded_crowd(url, clients, seconds, lambda i, k: same), clients)
    keep = ("requests_per_s", "cached_p50_ms", "cached_p99_ms")
    return {
        **{f"asyncio_{k}": v for k, v in asyncio_floor.items() if k in keep},
        **{f"threads_{k}": v for k, v in threads_floor.items() if k in keep},
    }


def half_open(url: str, limit: int) -> dict[str, float]:
    host, port = url.removeprefix("http://").rsplit(":", 1)
    soft, hard = resource.getrlimit(resource.RLIMIT_NOFILE)
    want = min(limit, hard - 100)
    if soft < want + 100:
        resource.setrlimit(resource.RLIMIT_NOFILE, (min(hard, want + 100), hard))
    socks = []
    for _ in range(want):
        try:
            s = socket.create_connection((host.strip("[]"), int(port)), timeout=5)
            s.sendall(b"GET /v1/health HTTP/1.1\r\nHost: 127.0.0.1\r\n")  # never finished
            socks.append(s)
        except OSError:
            break
    c = Client(url)
    times = []
    failures = 0
    for _ in range(20):
        t = time.perf_counter()
        try:
            c.health()
            times.append(time.perf_counter() - t)
        except (ServiceError, ServiceUnavailable, OSError):
            failures += 1
    for s in socks:
        s.close()
    time.sleep(1)
    t = time.perf_counter()
    c.health()
    after = time.perf_counter() - t
    return {
        "connections": len(socks),
        "health_ok": len(times),
        "health_failed": failures,
        "health_p50_ms": 1000 * statistics.median(times) if times else float("nan"),
        "health_max_ms": 1000 * max(times) if times else float("nan"),
        "health_after_ms": 1000 * after,
    }


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--prompts", type=int, default=10_000, help="unique prompts for the RSS plateau (issue: 40000)")
    ap.add_argument("--clients", type=int, default=64)
    ap.add_argument("--seconds", type=float, default=20.0)
    ap.add_argument("--connections", type=int, default=20_000)
    ap.add_argument(
        "--only", nargs="*", default=[], help="sections: plateau crowd cached_only wrk half_open floor (default: all)"
    )
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    want = set(a.only or ["plateau", "crowd", "cached_only", "wrk", "half_open", "floor"])
    exe = Path(sys.executable).with_name("usd-text2mat")
    proc = subprocess.Popen(
        [str(exe), "serve", "--port", "0", "--json"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    try:
        assert proc.stdout is not None
        url = json.loads(proc.stdout.readline())["url"]
        out: dict[str, dict[str, float]] = {}
        if "plateau" in want:
            out["plateau"] = plateau(url, proc.pid, a.prompts)
        if "crowd" in want:
            out["crowd"] = crowd(url, a.clients, a.seconds)
        if "cached_only" in want:
            out["cached_only"] = cached_only(url, a.clients, a.seconds)
        if "wrk" in want:
            out["wrk"] = wrk(url, a.clients, a.seconds)
        if "half_open" in want:
            out["half_open"] = half_open(url, a.connections)
    finally:
        stop(proc)
    if "floor" in want:
        out["floor"] = floor(a.clients, a.seconds)
    if a.json:
        print(json.dumps(out, indent=2))
        return 0
    print("| measurement | value |\n|---|---|")
    for section, vals in out.items():
        for k, v in vals.items():
            print(f"| {section}: {k} | {v:.1f} |" if isinstance(v, float) else f"| {section}: {k} | {v} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
