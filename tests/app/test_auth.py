"""The service's one token check (usd_text2mat.app.auth): Bearer for API clients, Basic (token as the password)
for a browser opening the lookdev page."""

from __future__ import annotations

import base64

from usd_text2mat.app.auth import token_matches

TOKEN = "s3cret-token-0123"


def _basic(user: str, password: str) -> bytes:
    return b"Basic " + base64.b64encode(f"{user}:{password}".encode())


def test_bearer_and_basic_with_the_token_as_password() -> None:
    assert token_matches(f"Bearer {TOKEN}".encode(), TOKEN)
    assert token_matches(_basic("anyone", TOKEN), TOKEN)
    assert token_matches(_basic("", TOKEN), TOKEN)
    assert token_matches(_basic("x", TOKEN).replace(b"Basic", b"basic"), TOKEN)


def test_everything_else_is_refused() -> None:
    refused = [
        b"",
        f"Bearer {TOKEN}x".encode(),
        f"bearer{TOKEN}".encode(),
        _basic(TOKEN, "wrong"),  # the token as the user name is not the password
        _basic("user", TOKEN + " "),
        b"Basic " + base64.b64encode(TOKEN.encode()),  # no colon: no password at all
        b"Basic not-base64!!",
        b"Basic " + base64.b64encode(f"u:{TOKEN}".encode())[:-2],  # cut: bad padding
        f"Digest {TOKEN}".encode(),
    ]
    for header in refused:
        assert not token_matches(header, TOKEN), header


def test_only_the_page_and_its_files_are_challenged() -> None:
    from usd_text2mat.app.auth import wants_challenge

    assert wants_challenge("GET", "/lookdev") and wants_challenge("HEAD", "/lookdev/static/lookdev.js")
    assert wants_challenge("get", "/lookdev/static/three/three.module.js")
    for method, path in [("POST", "/lookdev"), ("GET", "/lookdevX"), ("GET", "/v1/scene"), ("POST", "/v1/predict")]:
        assert not wants_challenge(method, path), (method, path)
