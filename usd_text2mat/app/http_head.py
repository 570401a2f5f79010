"""One reading of an HTTP request head: h11's, the parser uvicorn runs behind the front door (``http="h11"``).

The door reads every head with h11 and refuses, before anything is forwarded, each head that two readers could
frame differently - so the door and the application always agree on where a request ends and the next begins:

* a bare LF or CR in the head (h11 reads a bare LF as a line end, other readers do not);
* an obs-fold continuation line (h11 joins it to the previous field: ``X-A: a\\r\\n Content-Length: 5`` is one
  field to h11 and a length to a line reader);
* more than one ``Content-Length``, ``Transfer-Encoding`` or ``Authorization``, or ``Transfer-Encoding`` beside
  ``Content-Length``, or a transfer coding other than ``chunked``;
* anything h11 itself refuses (a space before a colon, a malformed request line, ...).
"""

from __future__ import annotations

from dataclasses import dataclass

import h11

__all__ = ["BadHead", "RequestHead", "read_head"]

#: Fields that may appear once: the framing and the credential.
SINGLE = (b"content-length", b"transfer-encoding", b"authorization")


class BadHead(ValueError):
    """A request head the door refuses (400), and why."""


@dataclass(frozen=True, slots=True)
class RequestHead:
    """What the door needs of a head: the request line as sent, fields by lower-case name (each once), and the
    framing - ``chunked``, or ``length`` (None: no body)."""

    line: bytes
    fields: dict[bytes, bytes]
    chunked: bool
    length: int | None


def read_head(head: bytes) -> RequestHead:
    """The head (request line and fields, ending ``\\r\\n\\r\\n``) read by h11, or :class:`BadHead`."""
    body = head[:-4] if head.endswith(b"\r\n\r\n") else head
    if b"\n" in body.replace(b"\r\n", b"") or b"\r" in body.replace(b"\r\n", b""):
        raise BadHead("the request head has a bare LF or CR; lines end with CRLF")
    lines = body.split(b"\r\n")
    if any(line[:1] in (b" ", b"\t") for line in lines[1:]):
        raise BadHead("the request head folds a field over two lines (obs-fold); send each field on one line")
    conn = h11.Connection(h11.SERVER)
    try:
        conn.receive_data(body + b"\r\n\r\n")
        event = conn.next_event()
    except h11.RemoteProtocolError as e:
        raise BadHead(f"malformed request head: {e}") from None
    if not isinstance(event, h11.Request):
        raise BadHead("malformed request head: no request line")
    names = [line.partition(b":")[0].strip().lower() for line in lines[1:]]
    for key in SINGLE:
        if names.count(key) > 1:  # h11 keeps one of two equal Content-Lengths: refused all the same
            raise BadHead(f"the field {key.decode()!r} appears more than once")
    fields = {bytes(name).lower(): bytes(value) for name, value in event.headers.raw_items()}
    te, cl = fields.get(b"transfer-encoding"), fields.get(b"content-length")
    if te is not None and cl is not None:
        raise BadHead("Transfer-Encoding and Content-Length together; send one")
    if te is not None and te.strip().lower() != b"chunked":
        raise BadHead(f"transfer coding {te.decode(errors='replace')!r}: only 'chunked' is accepted")
    if cl is not None and not cl.strip().isdigit():
        raise BadHead("Content-Length is not a number")
    return RequestHead(lines[0], fields, te is not None, int(cl) if cl is not None else None)
