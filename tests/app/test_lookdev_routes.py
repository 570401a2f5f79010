"""Every request the lookdev page makes (usd_text2mat.app.lookdev_routes and the service routes it calls) under
the service's hardening: the token on each of them (Bearer, or Basic with the token as the password), paths
confined to the roots, bad input answered as structured JSON errors, and no input file changed."""

from __future__ import annotations

import base64
import json
import shutil
import urllib.error
import urllib.request
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from ..conftest import ROOT, tree_digest
from .test_serve import Server

KITCHEN = ROOT / "samples" / "kitchen"
TOKEN = "lookdev-routes-token-7"
FRIDGE = "/Kitchen_set/Props_grp/North_grp/FridgeArea_grp/Refridgerator_1"


@pytest.fixture(scope="module")
def root(tmp_path_factory: pytest.TempPathFactory) -> Path:
    base = tmp_path_factory.mktemp("lookdev_routes")
    r = base / "root"
    shutil.copytree(KITCHEN, r / "kitchen")
    shutil.copytree(KITCHEN, base / "outside")
    (r / "escape.usda").symlink_to(base / "outside" / "kitchen.usda")
    (r / "notes.txt").write_text("not a stage")
    return r


@pytest.fixture(scope="module")
def server(root: Path) -> Iterator[Server]:
    s = Server("--root", str(root), "--token", TOKEN, "--predictor", "retrieval")
    yield s
    rc, err = s.stop()
    assert rc == 0 and "Traceback" not in err, err


def call(url: str, body: Any = None, auth: str | None = f"Bearer {TOKEN}", raw: bytes | None = None) -> tuple[int, Any]:
    """(status, the JSON answer or the body's first bytes)."""
    data = raw if raw is not None else (None if body is None else json.dumps(body).encode())
    headers = {"Content-Type": "application/json"} if data is not None else {}
    if auth:
        headers["Authorization"] = auth
    req = urllib.request.Request(url, data=data, method="POST" if data is not None else "GET", headers=headers)
    try:
        with urllib.request.urlopen(req, timeout=120) as r:
            status, text = r.status, r.read()
    except urllib.error.HTTPError as e:
        status, text = e.code, e.read()
    try:
        return status, json.loads(text)
    except ValueError:
        return status, text[:64]


def basic(password: str) -> str:
    return "Basic " + base64.b64encode(f"someone:{password}".encode()).decode()


def page_requests(root: Path) -> list[tuple[str, Any]]:
    """Every request the page makes, as (path and query, body or None)."""
    assign = {"stage": "kitchen/kitchen.usda", "output": "kitchen/kitchen.looks.usda",
              "assignments": [{"prim": FRIDGE, "prompt": "brushed copper"}]}  # fmt: skip
    return [
        ("/lookdev", None),
        ("/lookdev/static/lookdev.js", None),
        ("/lookdev/static/three/three.module.js", None),
        ("/v1/scene?stage=kitchen/kitchen.usda", None),
        ("/v1/predict", {"prompts": ["brushed copper"], "explain": True}),
        ("/v1/assign", assign),
        ("/v1/apply", {"stage": "kitchen/kitchen.usda", "text": "The fridge is brushed copper.", "dry_run": True}),
    ]


def test_every_page_request_needs_the_token(server: Server, root: Path) -> None:
    before = tree_digest(root.parent / "outside")
    for path, body in page_requests(root):
        for auth in (None, "Bearer wrong-token-000", basic("wrong-token-000"), basic(""), f"Bearer {TOKEN}x"):
            status, got = call(server.url + path, body, auth)
            assert status == 401, (path, auth, status)
            assert got["error"]["code"] == "unauthorized", (path, auth)
        for auth in (f"Bearer {TOKEN}", basic(TOKEN)):
            status, got = call(server.url + path, body, auth)
            assert status == 200, (path, auth, status, got)
    # the page itself is challenged for the browser's sign-in; API routes are not
    req = urllib.request.Request(server.url + "/lookdev")
    with pytest.raises(urllib.error.HTTPError) as e:
        urllib.request.urlopen(req, timeout=30)
    assert e.value.code == 401 and e.value.headers["www-authenticate"].startswith("Basic realm=")
    status, _ = call(server.url + "/v1/scene?stage=kitchen/kitchen.usda", auth=None)
    assert status == 401
    assert tree_digest(root.parent / "outside") == before


@pytest.mark.parametrize(
    ("stage", "status"),
    [
        ("../outside/kitchen.usda", 403),
        ("/etc/hostname", 403),
        ("escape.usda", 403),  # a symlink inside the root to a file outside
        ("file:///etc/hostname", 403),
        ("kitchen/missing.usda", 404),
        ("notes.txt", 422),  # not a stage file
    ],
)
def test_the_scene_is_read_only_inside_the_roots(server: Server, root: Path, stage: str, status: int) -> None:
    got_status, got = call(server.url + "/v1/scene?stage=" + urllib.request.quote(stage))
    assert got_status == status, got
    assert got["error"]["code"] and got["error"]["message"]


@pytest.mark.parametrize(
    ("change", "status"),
    [
        ({"output": "/tmp/looks.usda"}, 403),
        ({"output": "../outside/looks.usda"}, 403),
        ({"output": "kitchen/kitchen.usda"}, 409),  # never over the input
        ({"output": "nofolder/looks.usda"}, 404),
        ({"stage": "../outside/kitchen.usda"}, 403),
        ({"assignments": []}, 422),
        ({"assignments": [{"prim": "Kitchen", "prompt": "oak"}]}, 422),  # a relative prim path: an input error
        ({"assignments": [{"prim": "/Nowhere", "prompt": "oak"}]}, 404),  # no such prim
        ({"assignments": [{"prim": FRIDGE, "prompt": "   "}]}, 422),
        ({"assignments": [{"prim": FRIDGE, "prompt": "x" * 1001}]}, 422),
        ({"extra": 1}, 422),
    ],
)
def test_assign_refuses_bad_input_and_paths_outside_the_roots(
    server: Server, root: Path, change: dict[str, Any], status: int
) -> None:
    body = {"stage": "kitchen/kitchen.usda", "output": "kitchen/out.looks.usda",
            "assignments": [{"prim": FRIDGE, "prompt": "oak"}], **change}  # fmt: skip
    before = tree_digest(root.parent)
    got_status, got = call(server.url + "/v1/assign", body)
    assert got_status == status, got
    assert got["error"]["code"] and got["error"]["message"]
    assert tree_digest(root.parent) == before, "nothing written, nothing changed"


def test_malformed_bodies_get_json_errors(server: Server) -> None:
    for raw in (b"{not json", b"[1, 2]", b'{"stage": 5}', b"\xff\xfe"):
        status, got = call(server.url + "/v1/assign", raw=raw)
        assert status in (400, 422) and got["error"]["code"], (raw, got)


def test_a_page_of_another_site_is_refused_even_with_the_browsers_token(server: Server) -> None:
    """A browser signed in to the page sends the token with any request to the service - a foreign page's too -
    so with a token the door refuses an Origin that is not the address called (and allows its own)."""
    host = server.url.split("://", 1)[1]
    body = {"prompts": ["oak"]}
    for origin in ("http://evil.example", f"http://{host}.evil.example", "https://" + host.split(":")[0]):
        req = urllib.request.Request(server.url + "/v1/predict", data=json.dumps(body).encode(), method="POST",
                                     headers={"Content-Type": "application/json", "Authorization": basic(TOKEN),
                                              "Origin": origin})  # fmt: skip
        with pytest.raises(urllib.error.HTTPError) as e:
            urllib.request.urlopen(req, timeout=30)
        assert e.value.code == 403 and json.loads(e.value.read())["error"]["code"] == "cross_site", origin
    req = urllib.request.Request(server.url + "/v1/predict", data=json.dumps(body).encode(), method="POST",
                                 headers={"Content-Type": "application/json", "Authorization": basic(TOKEN),
                                          "Origin": f"http://{host}"})  # fmt: skip
    with urllib.request.urlopen(req, timeout=30) as r:
        assert r.status == 200
