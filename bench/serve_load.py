"""Bounded load test of ``usd-text2mat serve`` on loopback: ``/v1/predict`` latency for new and cached prompts
at 1 and 4 concurrent clients, cached requests per second, and (after the service stopped) the text encoder's
cost per prompt at batch sizes 1, 4 and 16. Starts the service, measures, stops it.

    .venv/bin/python bench/serve_load.py            # ~1 minute; prints a Markdown table
    .venv/bin/python bench/serve_load.py --json

A "new" prompt is finish + colour + known noun, checked absent from the embedding cache, one per request;
a "cached" prompt is one the service answered before. Latency is measured by the stdlib client (urllib), so it
includes HTTP and JSON on both sides. Targets (issue 16, this 2-core machine): new p50 <= 10 ms and p99 <= 30 ms
with 4 clients; >= 200 cached requests/s.
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import statistics
import subprocess
import sys
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))

from loadgen import pct  # noqa: E402
from run import fresh_prompts  # noqa: E402

from usd_text2mat.app.client import Client  # noqa: E402


def stop(proc: subprocess.Popen[str]) -> None:
    """Stop a started service as Ctrl-C does; kill it if it does not stop within 30 s."""
    proc.send_signal(signal.SIGINT)
    try:
        proc.wait(30)
    except subprocess.TimeoutExpired:
        proc.kill()


def load(client: Client, prompts: list[str], clients: int) -> list[float]:
    """Each of ``clients`` threads sends its share of ``prompts``, one per request; latencies in seconds."""
    lat: list[float] = []
    lock = threading.Lock()

    def worker(mine: list[str]) -> None:
        c = Client(client.url, token=client.token)
        for p in mine:
            t = time.perf_counter()
            c.predict([p])
            dt = time.perf_counter() - t
            with lock:
                lat.append(dt)

    threads = [threading.Thread(target=worker, args=(prompts[i::clients],)) for i in range(clients)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(300)
    return lat


def throughput(client: Client, prompt: str, clients: int, seconds: float) -> float:
    done = [0] * clients
    stop = time.perf_counter() + seconds

    def worker(i: int) -> None:
        c = Client(client.url)
        while time.perf_counter() < stop:
            c.predict([prompt])
            done[i] += 1

    threads = [threading.Thread(target=worker, args=(i,)) for i in range(clients)]
    t0 = time.perf_counter()
    for t in threads:
        t.start()
    for t in threads:
        t.join(seconds + 60)
    return sum(done) / (time.perf_counter() - t0)


def encoder_batches(sizes: tuple[int, ...] = (1, 4, 16), n: int = 160) -> dict[int, float]:
    """The text encoder alone (in this process): median seconds per prompt at each batch size."""
    from usd_text2mat.text.encode import MiniLMEncoder, default_encoder

    enc = MiniLMEncoder()
    enc.encode(["warm up"])
    prompts = fresh_prompts(default_encoder(), n * len(sizes), 99)
    out = {}
    for k, b in enumerate(sizes):
        mine = prompts[k * n : (k + 1) * n]
        per = []
        for i in range(0, n, b):
            t = time.perf_counter()
            enc.encode(mine[i : i + b])
            per.append((time.perf_counter() - t) / b)
        out[b] = statistics.median(per)
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, default=200, help="new prompts per configuration (default 200)")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()

    from usd_text2mat.text.encode import default_encoder

    exe = Path(sys.executable).with_name("usd-text2mat")
    proc = subprocess.Popen(
        [str(exe), "serve", "--port", "0", "--json", "--workers", "2"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=dict(os.environ),
    )
    rows = []
    try:
        assert proc.stdout is not None
        url = json.loads(proc.stdout.readline())["url"]
        client = Client(url)
        client.predict(["polished brass"])  # warm: the first request pays for nothing else
        enc = default_encoder()
        for clients, seed in ((1, 11), (4, 12)):
            new = fresh_prompts(enc, args.n, seed)
            lat = load(client, new, clients)
            rows.append(("new prompt", clients, lat))
            cached = (new * 3)[: args.n]  # answered before by this service
            rows.append(("cached prompt", clients, load(client, cached, clients)))
        rps = {c: throughput(client, "polished brass", c, 3.0) for c in (1, 4)}
    finally:
        stop(proc)
    out = [
        {
            "prompts": kind,
            "clients": c,
            "requests": len(lat),
            "p50_ms": round(1000 * statistics.median(lat), 2),
            "p99_ms": round(1000 * pct(lat, 0.99), 2),
        }
        for kind, c, lat in rows
    ]
    batches = encoder_batches()  # after the service stopped: the cores are the encoder's alone
    if args.json:
        print(json.dumps({"latency": out, "cached_requests_per_s": rps, "encoder_s_per_prompt": batches}, indent=2))
        return 0
    print("| prompts | clients | requests | p50 ms | p99 ms |\n|---|---|---|---|---|")
    for r in out:
        print(f"| {r['prompts']} | {r['clients']} | {r['requests']} | {r['p50_ms']:.2f} | {r['p99_ms']:.2f} |")
    print()
    for c, v in rps.items():
        print(f"cached requests/s with {c} client(s): {v:.0f}")
    print("encoder alone, per prompt: " + ", ".join(f"batch {b}: {1000 * v:.2f} ms" for b, v in batches.items()))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
