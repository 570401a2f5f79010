"""The service's one token check, for the front door and the application alike."""

from __future__ import annotations

import base64
import binascii
import hmac

__all__ = ["CHALLENGE", "token_matches", "wants_challenge"]

#: The challenge a 401 for the lookdev page carries: the browser asks for the token once (any user name, the
#: token as the password) and sends it with every request of the page.
CHALLENGE = 'Basic realm="usd_text2mat lookdev", charset="UTF-8"'


def token_matches(header: bytes, token: str) -> bool:
    """Whether an ``Authorization`` header carries ``token``: ``Bearer <token>`` (API clients), or HTTP Basic with the
    token as the password and any user name (a browser opening the lookdev page: it asks once, then sends the
    same header with every request of the page - so the token is never in a URL)."""
    if hmac.compare_digest(header, f"Bearer {token}".encode()):
        return True
    scheme, _, value = header.partition(b" ")
    if scheme.lower() != b"basic":
        return False
    try:
        _, colon, password = base64.b64decode(value.strip(), validate=True).partition(b":")
    except (binascii.Error, ValueError):
        return False
    return bool(colon) and hmac.compare_digest(password, token.encode())


def wants_challenge(method: str, path: str) -> bool:
    """Whether a 401 carries :data:`CHALLENGE`: a browser opening the lookdev page or fetching its files (``GET``
    or ``HEAD`` of ``/lookdev`` or below it; ``path`` without its query). API routes answer a plain 401."""
    return method.upper() in ("GET", "HEAD") and (path == "/lookdev" or path.startswith("/lookdev/"))
