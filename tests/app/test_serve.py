"""``usd-text2mat serve``: the real server (uvicorn on a free loopback port) driven by the stdlib client."""

from __future__ import annotations

import contextlib
import dataclasses
import json
import os
import shutil
import signal
import subprocess
import sys
import threading
import time
import urllib.error
import urllib.request
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from usd_text2mat.app.client import Client, ServiceError, ServiceUnavailable
from usd_text2mat.usd.apply_report import BindingRow

from ..conftest import ROOT, tree_digest

EXE = Path(sys.executable).with_name("usd-text2mat")
KITCHEN = ROOT / "samples" / "kitchen"
TEXT = "The cabinets are worn oak and the fridge is brushed steel."


class Server:
    def __init__(self, *args: str) -> None:
        self.proc = subprocess.Popen(
            [str(EXE), "serve", "--port", "0", "--json", *args],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            env={**os.environ, "PYOPENGL_PLATFORM": "egl"},
        )
        assert self.proc.stdout is not None
        line = self.proc.stdout.readline()
        if not line:
            raise RuntimeError(f"server did not start: {self.proc.stderr.read() if self.proc.stderr else ''}")
        self.url = json.loads(line)["url"]

    def stop(self) -> tuple[int, str]:
        self.proc.send_signal(signal.SIGINT)
        _, err = self.proc.communicate(timeout=30)
        return self.proc.returncode, err


@pytest.fixture(scope="module")
def root(tmp_path_factory: pytest.TempPathFactory) -> Path:
    base = tmp_path_factory.mktemp("serve")
    r = base / "root"
    shutil.copytree(KITCHEN, r / "kitchen")
    outside = base / "outside"
    shutil.copytree(KITCHEN, outside)
    (r / "escape.usda").symlink_to(outside / "kitchen.usda")  # a file symlink leading out
    (r / "elsewhere").symlink_to(outside, target_is_directory=True)  # a folder symlink leading out
    (r / "out").mkdir()
    return r


@pytest.fixture(scope="module")
def server(root: Path) -> Iterator[Server]:
    s = Server("--root", str(root))
    yield s
    rc, err = s.stop()
    assert rc == 0 and "Traceback" not in err, err


@pytest.fixture()
def client(server: Server) -> Client:
    return Client(server.url, timeout=120)


def raw(url: str, body: bytes, headers: dict[str, str] | None = None) -> tuple[int, dict[str, Any]]:
    hdrs = {"Content-Type": "application/json", **(headers or {})}
    req = urllib.request.Request(url, data=body, method="POST", headers=hdrs)
    try:
        with urllib.request.urlopen(req, timeout=60) as r:
            return r.status, json.loads(r.read())
    except urllib.error.HTTPError as e:
        return e.code, json.loads(e.read())


def flat(params: dict[str, Any]) -> dict[str, float]:
    """Every value as a float (colours per channel; a colour that follows base_color as -1)."""
    out: dict[str, float] = {}
    for k, v in params.items():
        if isinstance(v, list):
            out.update({f"{k}{i}": float(c) for i, c in enumerate(v)})
        else:
            out[k] = -1.0 if v is None else float(v)
    return out


def test_health(client: Client, root: Path) -> None:
    h = client.health()
    assert h["status"] == "ok" and h["predictor"] == "learned" and h["model"] == "default"
    assert h["roots"] == [str(root.resolve())] and h["text_encoder"].startswith("minilm-l6-v2:")
    assert any("mtlx" in c for c in h["render_contexts"]) and any("mdl" in c for c in h["render_contexts"])


def test_predict_answers_what_the_api_answers(client: Client) -> None:
    from usd_text2mat import predict

    prompts = ["polished brass", "weathered teal oak", "matte black rubber"]
    got = client.predict(prompts)
    want = [p.to_json_dict() for p in predict(prompts)]
    assert [g["prompt"] for g in got] == prompts
    for g, w in zip(got, want, strict=True):
        assert g["name"] == w["name"] and g["source"] == w["source"]
        assert flat(g["params"]) == pytest.approx(flat(w["params"]), abs=1e-6)
    explained = client.predict("polished brass", explain=True)[0]
    want_explain = predict(["polished brass"])[0].explain
    assert want_explain is not None and explained["explain"] == json.loads(json.dumps(want_explain.to_json_dict()))
    assert explained["explain"]["identity"]["kind"] == "metal"
    assert "explain" not in got[0]


def test_predict_offers_candidate_looks_the_api_predicts_too(client: Client, server: Server) -> None:
    from usd_text2mat import predict

    got = client.predict("worn oak", candidates=4)[0]
    offered = [c["prompt"] for c in got["candidates"]]
    assert len(offered) == 3 and all(c.startswith("worn ") and c != "worn oak" for c in offered), offered
    for c, want in zip(got["candidates"], predict(offered), strict=True):
        assert flat(c["params"]) == pytest.approx(flat(want.to_json_dict()["params"]), abs=1e-6)
    assert "candidates" not in client.predict("worn oak")[0]
    status, body = raw(f"{server.url}/v1/predict", b'{"prompts": ["worn oak"], "candidates": 9}')
    assert status == 422 and body["error"]["code"] == "invalid_request"
    many = json.dumps({"prompts": [f"worn oak {i}" for i in range(80)], "candidates": 8}).encode()
    status, body = raw(f"{server.url}/v1/predict", many)  # 560 candidates: more than the 512 prompts a request
    assert status == 413 and body["error"]["code"] == "too_many_candidates", body


def test_looks_layer_is_a_usd_layer_with_every_render_context(client: Client) -> None:
    from pxr import Sdf, Usd, UsdShade

    res = client.looks(["worn oak", "brushed steel"], mdl="OmniPBR")
    layer = Sdf.Layer.CreateAnonymous(".usda")
    assert layer.ImportFromString(res["layer"])
    stage = Usd.Stage.Open(layer)
    paths = [m["path"] for m in res["materials"]]
    assert len(paths) == 2
    for p in paths:
        mat = UsdShade.Material(stage.GetPrimAtPath(p))
        assert mat, p
        for ctx in ("", "mdl", "mtlx"):
            assert mat.GetSurfaceOutput(ctx).HasConnectedSource(), (p, ctx)


def test_looks_can_carry_materialx_documents(client: Client) -> None:
    mx = pytest.importorskip("MaterialX")
    from usd_text2mat.usd.mtlx import validate_document

    res = client.looks(["polished brass", "frosted glass"], mtlx=True)
    assert sorted(res["mtlx"]) == ["Frosted_Glass", "Polished_Brass"]
    for text in res["mtlx"].values():
        doc = mx.createDocument()
        mx.readFromXmlString(doc, text)
        assert validate_document(doc) == [] and doc.getMaterialNodes()
    assert "mtlx" not in client.looks(["polished brass"])


def test_apply_returns_the_layer_and_writes_only_the_output(client: Client, root: Path) -> None:
    before = tree_digest(root / "kitchen")
    res = client.apply("kitchen/kitchen.usda", TEXT)
    assert res["report"]["output"] is None and "Worn_Oak" in res["layer"]
    assert {b["mention"] for b in res["report"]["bindings"]} >= {"cabinets", "fridge"}
    assert tree_digest(root / "kitchen") == before and not list((root / "out").iterdir())
    res = client.apply(str(root / "kitchen" / "kitchen.usda"), TEXT, output="out/kitchen.looks.usda", html=True)
    written = root / "out" / "kitchen.looks.usda"
    assert res["report"]["output"] == str(written) and written.read_text() == res["layer"]
    assert "../kitchen/kitchen.usda" in res["layer"]  # the sublayer path stays relative to the output
    assert res["html"].startswith("<!doctype html>") and "Worn_Oak" in res["html"]
    assert tree_digest(root / "kitchen") == before
    dry = client.apply("kitchen/kitchen.usda", TEXT, dry_run=True)
    assert dry["layer"] is None and dry["report"]["bindings"]


def test_answers_are_what_openapi_documents(client: Client, server: Server, root: Path) -> None:
    """Issue 25: every answer validates against its declared response model (extra fields forbidden), and
    /openapi.json documents those models down to the report's binding rows."""
    from usd_text2mat.app import service_api as api

    api.HealthAnswer.model_validate(client.health())
    for body in (
        b'{"prompts": ["polished brass"], "explain": true}',
        b'{"prompts": ["worn oak"]}',
        b'{"prompts": ["worn oak"], "candidates": 3}',
    ):
        status, answer = raw(f"{server.url}/v1/predict", body)
        assert status == 200 and api.PredictAnswer.model_validate(answer).predictions
    api.LooksAnswer.model_validate(client.looks(["frosted glass"]))
    for res in (
        client.apply("kitchen/kitchen.usda", TEXT, dry_run=True),
        client.apply("kitchen/kitchen.usda", TEXT, output="out/typed.looks.usda"),
    ):
        answer = api.ApplyAnswer.model_validate(res)
        assert answer.report.bindings and answer.model_dump(exclude_unset=True) == res
    status, body = raw(f"{server.url}/v1/predict", b'{"prompts": []}')
    assert status == 422 and api.ErrorAnswer.model_validate(body).error.code == "invalid_request"
    with urllib.request.urlopen(f"{server.url}/openapi.json", timeout=30) as r:
        schemas = json.loads(r.read())["components"]["schemas"]
    assert {"ApplyAnswer", "ApplyReport", "BindingRow", "Unmatched", "PredictAnswer", "ErrorAnswer"} <= set(schemas)
    assert set(schemas["BindingRow"]["properties"]) == {f.name for f in dataclasses.fields(BindingRow)}
    paths_doc = json.loads(urllib.request.urlopen(f"{server.url}/openapi.json", timeout=30).read())["paths"]
    ok = paths_doc["/v1/apply"]["post"]["responses"]["200"]["content"]["application/json"]["schema"]
    assert ok["$ref"].endswith("/ApplyAnswer")


@pytest.mark.parametrize(
    ("stage", "output", "status"),
    [
        ("../outside/kitchen.usda", None, 403),
        ("kitchen/../../outside/kitchen.usda", None, 403),
        ("/etc/hostname", None, 403),
        ("escape.usda", None, 403),  # a symlink inside the root to a file outside
        ("elsewhere/kitchen.usda", None, 403),  # a folder symlink leading out
        ("file:///etc/hostname", None, 403),
        ("https://example.com/x.usda", None, 403),
        ("kitchen/missing.usda", None, 404),
        ("kitchen/kitchen.usda", "/tmp/looks.usda", 403),
        ("kitchen/kitchen.usda", "../looks.usda", 403),
        ("kitchen/kitchen.usda", "elsewhere/looks.usda", 403),
        ("kitchen/kitchen.usda", "kitchen/kitchen.usda", 409),  # never the input
        ("kitchen/kitchen.usda", "nofolder/looks.usda", 404),
    ],
)
def test_paths_stay_inside_the_roots(client: Client, root: Path, stage: str, output: str | None, status: int) -> None:
    before = tree_digest(root.parent)
    with pytest.raises(ServiceError) as e:
        client.apply(stage, TEXT, output=output)
    assert e.value.status == status, e.value
    assert e.value.message and e.value.code
    assert tree_digest(root.parent) == before


def test_bad_requests_get_structured_errors(server: Server) -> None:
    url = server.url + "/v1/predict"
    cases: list[tuple[bytes, int, str]] = [
        (b"{not json", 400, "bad_json"),
        (json.dumps({"prompts": "polished brass"}).encode(), 422, "invalid_request"),
        (json.dumps({"prompts": [1, 2]}).encode(), 422, "invalid_request"),
        (json.dumps({"prompts": ["oak"], "colour": "red"}).encode(), 422, "invalid_request"),
        (json.dumps({"prompts": []}).encode(), 422, "invalid_request"),
        (json.dumps({"prompts": ["x" * 1001]}).encode(), 422, "prompt_too_long"),
        (json.dumps({"prompts": ["oak"] * 513}).encode(), 413, "too_many_prompts"),
        (json.dumps({"prompts": ["   "]}).encode(), 422, "input"),
        (b"[1, 2, 3]", 422, "invalid_request"),
    ]
    for body, status, code in cases:
        got_status, got = raw(url, body)
        assert (got_status, got["error"]["code"]) == (status, code), (body[:40], got)
        assert got["error"]["message"]
    status, got = raw(server.url + "/v1/nothing", b"{}")
    assert status == 404 and got["error"]["code"] == "not_found"


def test_oversize_bodies_are_refused(server: Server) -> None:
    big = json.dumps({"prompts": ["oak " * 100] * 20000}).encode()  # ~8 MB
    status, got = raw(server.url + "/v1/predict", big)
    assert status == 413 and got["error"]["code"] == "body_too_large"

    def chunks() -> Iterator[bytes]:  # no Content-Length: counted as it arrives
        yield b'{"prompts": ['
        for _ in range(6000):
            yield b'"' + b"oak " * 250 + b'",'
        yield b'"oak"]}'

    req = urllib.request.Request(server.url + "/v1/predict", data=chunks(), method="POST")
    req.add_header("Content-Type", "application/json")
    req.add_header("Transfer-Encoding", "chunked")
    with pytest.raises(urllib.error.HTTPError) as e:
        urllib.request.urlopen(req, timeout=60)
    assert e.value.code == 413 and json.loads(e.value.read())["error"]["code"] == "body_too_large"


def test_concurrent_clients_each_get_their_own_answers(client: Client) -> None:
    prompts = [f"{f} {c} {n}" for f, c, n in zip(["polished", "rough", "brushed", "worn"] * 2,
               ["red", "teal", "ivory", "amber", "olive", "navy", "rust", "grey"],
               ["oak", "steel", "marble", "brass", "leather", "glass", "copper", "walnut"], strict=True)]  # fmt: skip
    alone = {p: client.predict(p)[0] for p in prompts}
    results: dict[int, list[dict[str, Any]]] = {}

    def worker(i: int) -> None:
        mine = prompts[i:] + prompts[:i]
        results[i] = client.predict(mine)

    threads = [threading.Thread(target=worker, args=(i,)) for i in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(120)
    assert len(results) == 8
    for i, got in results.items():
        assert [g["prompt"] for g in got] == prompts[i:] + prompts[:i]
        for g in got:
            assert flat(g["params"]) == pytest.approx(flat(alone[g["prompt"]]["params"]), abs=1e-6)


def test_token_is_required_off_loopback_and_checked_on_every_request(root: Path) -> None:
    r = subprocess.run(
        [str(EXE), "serve", "--host", "0.0.0.0", "--port", "0"], capture_output=True, text=True, timeout=60
    )
    assert r.returncode == 4 and "token is required" in r.stderr and "Traceback" not in r.stderr
    s = Server("--host", "0.0.0.0", "--token", "s3cret-token", "--root", str(root))
    try:
        url = s.url.replace("0.0.0.0", "127.0.0.1")
        for token in (None, "wrong"):
            with pytest.raises(ServiceError) as e:
                Client(url, token=token or "").health()
            assert e.value.status == 401 and e.value.code == "unauthorized"
        status, got = raw(url + "/v1/predict", b'{"prompts": ["oak"]}')
        assert status == 401
        assert Client(url, token="s3cret-token").predict(["oak"])[0]["name"] == "Oak"
    finally:
        rc, err = s.stop()
    assert rc == 0, err


def test_full_queue_answers_503_and_slow_requests_504(root: Path) -> None:
    s = Server("--root", str(root), "--workers", "1", "--queue", "0", "--timeout", "0.3")
    try:
        c = Client(s.url)
        errors: list[ServiceError] = []

        def slow() -> None:
            try:
                c.apply("kitchen/kitchen.usda", TEXT, html=True)  # seconds of work: renders
            except ServiceError as e:
                errors.append(e)

        t = threading.Thread(target=slow)
        t.start()
        time.sleep(0.15)
        with pytest.raises(ServiceError) as busy:
            c.predict(["a prompt never seen before 7781"])
        t.join(60)
        assert busy.value.status == 503 and busy.value.code == "busy"
        assert [e.status for e in errors] == [504]
        for _ in range(300):  # the timed-out work still holds the only slot until it finishes (a minute at most)
            try:
                assert c.predict(["oak"])[0]["name"] == "Oak"
                break
            except ServiceError as e:
                assert e.status == 503
                time.sleep(0.2)
        else:
            pytest.fail("the slot was never freed")
    finally:
        rc, err = s.stop()
    assert rc == 0, err


#: What a plug-in copies to use the client (docs/serve.md lists the same files).
CLIENT_FILES = (
    "usd_text2mat/__init__.py",
    "usd_text2mat/core/__init__.py",
    "usd_text2mat/core/version.py",
    "usd_text2mat/app/__init__.py",
    "usd_text2mat/app/client.py",
)


def test_client_needs_only_the_standard_library(server: Server, tmp_path: Path) -> None:
    """As inside a DCC's Python: no site-packages at all, only the files of the package it imports."""
    for name in CLIENT_FILES:
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(ROOT / name, tmp_path / name)
    code = "\n".join(
        [
            f"import sys; sys.path.insert(0, {str(tmp_path)!r})",
            "from usd_text2mat.app.client import Client",
            f"c = Client({server.url!r})",
            "print(c.predict(['polished brass'])[0]['name'], c.health()['status'])",
            "assert not {'numpy', 'pxr', 'fastapi', 'pydantic'} & set(sys.modules), sorted(sys.modules)",
        ]
    )
    r = subprocess.run([sys.executable, "-I", "-S", "-c", code], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    assert r.stdout.split() == ["Polished_Brass", "ok"]


def test_unreachable_service_is_a_clear_error() -> None:
    with pytest.raises(ServiceUnavailable, match="no answer from http://127.0.0.1:9"):
        Client("http://127.0.0.1:9", timeout=5).health()


@pytest.mark.parametrize(
    ("endpoint", "body", "status", "code"),
    [
        ("apply", json.dumps({"stage": "kitchen/kitchen\u0000.usda", "text": "The fridge is steel."}).encode(), 422,
         "invalid_request"),
        ("predict", b'{"prompts": ["\\ud800 oak"]}', 422, "invalid_request"),
        ("predict", b'{"prompts": ' + b"[" * 5000 + b"]" * 5000 + b"}", 400, "bad_json"),
        ("apply", json.dumps({"stage": "bad.usda", "text": "The table is oak."}).encode(), 422, "input"),
    ],
)  # fmt: skip
def test_issue23_hostile_bodies_get_json_errors(
    server: Server, root: Path, endpoint: str, body: bytes, status: int, code: str
) -> None:
    """Issue 23: a NUL byte in a path, a lone surrogate in a prompt, JSON nested past the parser and a .usda with
    a byte that is not UTF-8 were 500s with plain-text bodies (or 'http_error'); each is the documented JSON error
    now, and the service keeps answering."""
    (root / "bad.usda").write_bytes(b'#usda 1.0\ndef Xform "W\xff" {}\n')
    got, doc = raw(f"{server.url}/v1/{endpoint}", body)
    assert (got, doc["error"]["code"]) == (status, code), doc
    assert Client(server.url).health()["status"] == "ok"


def test_issue23_oversized_headers_are_refused_and_health_answers(server: Server) -> None:
    """Issue 23: there was no header size limit (a 96 MB header slowed /v1/health to 5 s); past MAX_HEADER_BYTES
    the request is refused at once and the service keeps answering."""
    import socket
    from urllib.parse import urlparse

    from usd_text2mat.app.serve import MAX_HEADER_BYTES

    u = urlparse(server.url)
    with socket.create_connection((u.hostname, u.port), timeout=10) as s:
        s.sendall(
            b"GET /v1/health HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Big: " + b"a" * (3 * MAX_HEADER_BYTES) + b"\r\n\r\n"
        )
        status = s.recv(64).split(b" ")[1]
    assert status in (b"400", b"431")
    assert Client(server.url).health()["status"] == "ok"


def test_issue23_cached_predicts_do_not_queue_behind_applies(root: Path) -> None:
    """Issue 23: under load every request shared the queue's slots, so cached predicts got 503s too; a prompt
    answered before is served from the service's own cache while the only slot is taken by an apply."""
    s = Server("--root", str(root), "--workers", "1", "--queue", "0", "--timeout", "30")
    try:
        c = Client(s.url)
        assert c.predict(["worn oak"])[0]["name"] == "Worn_Oak"  # now cached
        done: list[Any] = []
        t = threading.Thread(target=lambda: done.append(c.apply("kitchen/kitchen.usda", TEXT, html=True)))
        t.start()
        time.sleep(0.15)
        with pytest.raises(ServiceError) as busy:
            c.predict(["a prompt never seen before 9913"])
        assert busy.value.status == 503
        assert c.predict(["worn oak"])[0]["name"] == "Worn_Oak"  # no slot needed
        t.join(120)
        assert done
    finally:
        rc, err = s.stop()
    assert rc == 0, err


def test_issue23_layers_outside_the_roots_and_special_files_are_never_opened(server: Server, root: Path) -> None:
    """Issue 23: a stage inside the root that sublayers a file outside it got that file's text back in its
    composition errors, and a FIFO sublayer hung a worker; both are refused (403) before anything is composed,
    the error names the authored path, not the contents, and the service keeps answering."""
    secret = root.parent / "outside" / "secret.usda"
    secret.write_text("password=hunter2\n")
    (root / "leak.usda").write_text('#usda 1.0\n(\n    subLayers = [@../outside/secret.usda@]\n)\ndef Xform "W" {}\n')
    fifo = root / "fifo.usda"
    if not fifo.exists():
        os.mkfifo(fifo)
    (root / "hang.usda").write_text('#usda 1.0\n(\n    subLayers = [@./fifo.usda@]\n)\ndef Xform "W" {}\n')
    for stage, code in (("leak.usda", "path_outside_roots"), ("hang.usda", "not_a_file")):
        got, doc = raw(f"{server.url}/v1/apply", json.dumps({"stage": stage, "text": "The wall is oak."}).encode())
        assert (got, doc["error"]["code"]) == (403, code), doc
        assert "hunter2" not in json.dumps(doc)
    assert Client(server.url).health()["status"] == "ok"


def test_issue23_deep_and_huge_text_layers_are_refused_before_usd_parses_them(server: Server, root: Path) -> None:
    """Issue 23: 100,000 nested prims segfaulted USD's parser and took the service down; 10,000 took 3.2 GB. A
    text scan refuses such a layer (413) - here as a sublayer of an innocent stage - and health keeps answering."""
    n = 100_000
    (root / "deep.usda").write_text("#usda 1.0\n" + 'def Xform "a"\n{\n' * n + "}\n" * n)
    (root / "innocent.usda").write_text('#usda 1.0\n(\n    subLayers = [@./deep.usda@]\n)\ndef Xform "W" {}\n')
    for stage in ("deep.usda", "innocent.usda"):
        got, doc = raw(f"{server.url}/v1/apply", json.dumps({"stage": stage, "text": "The wall is oak."}).encode())
        assert (got, doc["error"]["code"]) == (413, "layer_too_deep"), doc
        assert "deep.usda" in doc["error"]["message"]
    assert Client(server.url, timeout=5).health()["status"] == "ok"  # answers within the client's deadline


def test_issue23_an_apply_past_its_time_limit_frees_its_worker(root: Path, tmp_path: Path) -> None:
    """The apply runs in a worker process: past --timeout it is stopped (504), health answers meanwhile, and
    the next apply gets a fresh worker."""
    sys.path.insert(0, str(ROOT / "bench"))
    from synthetic import write_stage

    write_stage(root / "big.usdc", 20_000)  # about 8 s to apply here; the kitchen's dry run about 0.05 s
    s = Server("--root", str(root), "--timeout", "3", "--workers", "1")
    try:
        c = Client(s.url)
        with pytest.raises(ServiceError) as slow:
            c.apply("big.usdc", "The chairs are oak. The tables are walnut.")
        assert (slow.value.status, slow.value.code) == (504, "timeout")
        assert Client(s.url, timeout=5).health()["status"] == "ok"  # answers within the client's deadline
        assert c.apply("kitchen/kitchen.usda", TEXT, dry_run=True)["report"]["bindings"]
    finally:
        rc, err = s.stop()
    assert rc == 0 and "Traceback" not in err, err


def test_issue23_unfinished_request_heads_cannot_exhaust_the_service(root: Path) -> None:
    """Issue 23: 20,000 connections that never finished their headers exhausted file descriptors and every
    request was reset. The front door gives each connection --header-timeout to send its head (then a JSON 408),
    checks the token before any body is read, and answers oversized heads with a JSON 431; health keeps answering
    within a 5 s client deadline while 2,000 half-open connections are held (the latency itself: bench/)."""
    import resource
    import socket as socketlib

    soft, hard = resource.getrlimit(resource.RLIMIT_NOFILE)
    if soft < 2_500:
        resource.setrlimit(resource.RLIMIT_NOFILE, (min(hard, 4_096), hard))  # this test process's own limit
    s = Server("--root", str(root), "--header-timeout", "2", "--token", "t" * 16)
    try:
        host, port = s.url.removeprefix("http://").rsplit(":", 1)
        held = []
        for _ in range(2_000):
            c = socketlib.create_connection((host, int(port)), timeout=5)
            c.sendall(b"GET /v1/health HTTP/1.1\r\nHost: 127.0.0.1\r\n")  # never finished
            held.append(c)
        client = Client(s.url, token="t" * 16, timeout=5)
        for _ in range(10):  # each within the client's deadline while the 2,000 are held
            assert client.health()["status"] == "ok"
        held[0].settimeout(10)
        answer = held[0].recv(4096)
        assert b" 408 " in answer.split(b"\r\n")[0] and b'"request_timeout"' in answer
        for c in held:
            c.close()
        # the token is checked on the head: a huge declared body is never waited for
        c = socketlib.create_connection((host, int(port)), timeout=10)
        c.sendall(b"POST /v1/predict HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Length: 1000000\r\n\r\n")
        answer = c.recv(4096)
        c.close()
        assert b" 401 " in answer.split(b"\r\n")[0] and b'"unauthorized"' in answer
        big = {"X-Big": "x" * 70_000, "Authorization": "Bearer " + "t" * 16}
        got, doc = raw(f"{s.url}/v1/predict", b'{"prompts": ["oak"]}', headers=big)
        assert (got, doc["error"]["code"]) == (431, "headers_too_large")
    finally:
        rc, err = s.stop()
    assert rc == 0 and "Traceback" not in err, err


def test_issue23_an_html_report_never_reads_a_texture_outside_the_roots(server: Server, root: Path) -> None:
    """The HTML report's previews read the stage's UsdUVTexture files: one outside the roots is refused (403),
    named, never read; without the report the apply goes on."""
    (root.parent / "outside" / "secret.png").write_bytes(b"\x89PNG not really")
    (root / "textured.usda").write_text(
        '#usda 1.0\n(\n    defaultPrim = "W"\n)\ndef Xform "W"\n{\n'
        + '    def Mesh "Wall"\n    {\n        int[] faceVertexCounts = [3]\n'
        + "        int[] faceVertexIndices = [0, 1, 2]\n"
        + "        point3f[] points = [(0, 0, 0), (1, 0, 0), (0, 1, 0)]\n    }\n"
        + '    def Material "M"\n    {\n        def Shader "T"\n        {\n'
        + '            uniform token info:id = "UsdUVTexture"\n'
        + "            asset inputs:file = @../outside/secret.png@\n        }\n    }\n}\n"
    )
    body = {"stage": "textured.usda", "text": "The wall is oak.", "html": True}
    got, doc = raw(f"{server.url}/v1/apply", json.dumps(body).encode())
    assert (got, doc["error"]["code"]) == (403, "path_outside_roots") and "secret.png" in doc["error"]["message"]
    got, doc = raw(f"{server.url}/v1/apply", json.dumps({**body, "html": False}).encode())
    assert got == 200, doc


def test_issue23_the_front_door_answers_expect_100_continue(server: Server) -> None:
    """curl sends bodies over 1 KiB with "Expect: 100-continue" and waits for it: the front door answers it
    at once, and forwards the request without the field (one response, not two)."""
    import socket as socketlib

    host, port = server.url.removeprefix("http://").rsplit(":", 1)
    body = json.dumps({"prompts": ["worn oak"] * 200}).encode()
    c = socketlib.create_connection((host, int(port)), timeout=10)
    head = "POST /v1/predict HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n"
    head += f"Content-Length: {len(body)}\r\n"
    c.sendall((head + "Expect: 100-continue\r\n\r\n").encode())
    c.settimeout(5)  # the interim answer comes before any body is sent, within this deadline
    first = c.recv(64)
    assert first.startswith(b"HTTP/1.1 100 Continue")
    c.sendall(body)
    answer = b""
    while chunk := c.recv(65536):
        answer += chunk
    c.close()
    status, _, rest = answer.partition(b"\r\n")
    assert b" 200 " in status and answer.count(b"HTTP/1.1 ") == 1 and b'"Worn_Oak"' in rest


@pytest.mark.parametrize(
    "wire",
    [
        b"\x00\xff\xfe garbage\r\n\r\n",
        b"GET / HTTP/9.9\r\n\r\n",
        b"POST /v1/predict HTTP/1.1\r\nContent-Length: -5\r\n\r\n",
        b"POST /v1/predict HTTP/1.1\r\nContent-Length: 99999999999999999999\r\n\r\n",
        b"GET /v1/health HTTP/1.0\r\n\r\n",
        b"GET /v1/health HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n"
        + b"GET /v1/health HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n",  # pipelined
        b"GET /v1/health HTTP/1.1\r\nX-\xc3\x28: \xff\r\n\r\n",  # bytes that are not UTF-8 in a header
    ],
)
def test_issue23_malformed_wire_input_never_takes_the_service_down(server: Server, wire: bytes) -> None:
    """Whatever bytes a client sends, it gets an HTTP answer (or a closed connection) and the service keeps
    serving; an answer from the front door is the JSON error."""
    import socket as socketlib

    host, port = server.url.removeprefix("http://").rsplit(":", 1)
    c = socketlib.create_connection((host, int(port)), timeout=15)
    c.sendall(wire)
    answer = b""
    with contextlib.suppress(TimeoutError, ConnectionError):
        while chunk := c.recv(65536):
            answer += chunk
    c.close()
    assert not answer or answer.startswith(b"HTTP/1.")
    if b"Content-Length: -5" in wire or b"99999999999999999999" in wire:  # refused by the front door, as JSON
        assert answer.split(b"\r\n")[0].split(b" ")[1] in (b"400", b"413") and b'"error"' in answer
    assert Client(server.url, timeout=5).health()["status"] == "ok"  # answers within the client's deadline


def test_the_front_door_process_ends_with_the_service_even_when_killed(root: Path) -> None:
    """The public socket is served by a front-door process of its own (cached answers do not wait on the
    application's threads); when the service's process is killed outright, the door stops accepting too, so no
    orphan keeps the port."""
    import socket as socketlib

    s = Server("--root", str(root))
    host, port = s.url.removeprefix("http://").rsplit(":", 1)
    assert Client(s.url).health()["status"] == "ok"
    s.proc.kill()
    s.proc.communicate(timeout=30)
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline:
        try:
            socketlib.create_connection((host, int(port)), timeout=1).close()
        except ConnectionRefusedError:
            break
        time.sleep(0.1)
    else:
        pytest.fail(f"something still accepts on {s.url} 10 s after the service was killed")


def test_ctrl_c_in_a_terminal_stops_every_process_quietly(root: Path) -> None:
    """A terminal's Ctrl-C sends SIGINT to the whole process group - the service, its front door and its apply
    workers: the service exits 0 and nothing prints a traceback (the workers used to)."""
    proc = subprocess.Popen(
        [str(EXE), "serve", "--port", "0", "--json", "--root", str(root)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,  # its own process group, as a terminal gives it
    )
    assert proc.stdout is not None
    url = json.loads(proc.stdout.readline())["url"]
    try:
        assert Client(url).apply("kitchen/kitchen.usda", TEXT, dry_run=True)["report"]["bindings"]  # workers up
        os.killpg(proc.pid, signal.SIGINT)
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    assert proc.returncode == 0 and "Traceback" not in err and "KeyboardInterrupt" not in err, err
