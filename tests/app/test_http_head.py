"""app/http_head.py: the front door reads request heads as h11 does and refuses every head that another reader
(a plain CRLF line reader, as the door used to be) could frame differently (issue 32: desync and cache poisoning
through obs-fold, a hang through a bare LF)."""

from __future__ import annotations

import h11
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from usd_text2mat.app.http_head import BadHead, read_head

LINE = b"POST /v1/predict HTTP/1.1\r\nHost: x\r\n"


def _line_reader(head: bytes) -> dict[bytes, bytes]:
    """A plain reader: fields split at CRLF, the last of a repeated name wins (the old door's reading)."""
    out = {}
    for line in head.split(b"\r\n")[1:]:
        name, sep, value = line.partition(b":")
        if sep:
            out[name.strip().lower()] = value.strip()
    return out


def _h11_framing(head: bytes) -> tuple[int | None, bool] | None:
    conn = h11.Connection(h11.SERVER)
    try:
        conn.receive_data(head)
        event = conn.next_event()
    except h11.RemoteProtocolError:
        return None
    assert isinstance(event, h11.Request)
    fields = {bytes(k).lower(): bytes(v) for k, v in event.headers.raw_items()}
    cl = fields.get(b"content-length")
    return (int(cl) if cl is not None else None), b"transfer-encoding" in fields


@pytest.mark.parametrize(
    ("extra", "why"),
    [
        (b"X-A: a\r\n Content-Length: 19\r\n", "obs-fold"),
        (b"X-A: a\r\n\tContent-Length: 19\r\n", "obs-fold"),
        (b"X-A: a\nContent-Length: 19\r\n", "bare LF"),
        (b"X-A: a\rContent-Length: 19\r\n", "bare LF or CR"),
        (b"Content-Length: 3\r\nContent-Length: 3\r\n", "more than once"),
        (b"Content-Length: 3\r\nContent-Length: 4\r\n", "Content-Length"),
        (b"Transfer-Encoding: chunked\r\nContent-Length: 3\r\n", "together"),
        (b"Transfer-Encoding: gzip, chunked\r\n", "chunked"),
        (b"Authorization: Bearer a\r\nAuthorization: Bearer b\r\n", "'authorization' appears more than once"),
        (b"Content-Length : 3\r\n", "malformed"),
        (b"Content-Length: -3\r\n", "Content-Length"),
    ],
)
def test_heads_two_readers_could_frame_differently_are_refused(extra: bytes, why: str) -> None:
    with pytest.raises(BadHead, match=why):
        read_head(LINE + extra + b"\r\n")


def test_a_plain_head_is_read_as_h11_reads_it() -> None:
    head = read_head(LINE + b"Content-Length: 12\r\nAuthorization: Bearer t\r\n\r\n")
    assert (head.line, head.length, head.chunked) == (b"POST /v1/predict HTTP/1.1", 12, False)
    assert head.fields[b"authorization"] == b"Bearer t"
    assert read_head(LINE + b"Transfer-Encoding: chunked\r\n\r\n").chunked
    assert read_head(b"GET /v1/health HTTP/1.1\r\nHost: x\r\n\r\n").length is None


_PIECES = [
    b"Content-Length: 5\r\n", b"Content-Length: 7\r\n", b"Transfer-Encoding: chunked\r\n", b"X-A: a\r\n",
    b" Content-Length: 9\r\n", b"\tX-B: b\r\n", b"X-C: c\nContent-Length: 11\r\n", b"X-D: d\rX-E: e\r\n",
    b"Authorization: Bearer a\r\n", b"Authorization: Bearer b\r\n", b"content-length:5\r\n", b"X-F:\r\n",
    b"Content-Length: 5 \r\n", b"Transfer-Encoding: identity\r\n", b"Host: y\r\n",
]  # fmt: skip


@given(st.lists(st.sampled_from(_PIECES), max_size=6), st.binary(max_size=8))
@settings(max_examples=400, deadline=None)
def test_every_head_accepted_is_framed_alike_by_h11_and_by_a_line_reader(pieces: list[bytes], junk: bytes) -> None:
    """A differential fuzz: for every generated head (field pieces, folds, bare LF/CR, duplicates, junk bytes)
    that the door accepts, h11 and a plain CRLF line reader find the same body length, chunking and token."""
    head = LINE + b"".join(pieces) + junk.replace(b"\r\n\r\n", b"") + b"\r\n\r\n"
    try:
        got = read_head(head)
    except BadHead:
        return
    plain = _line_reader(head)
    assert _h11_framing(head) == (got.length, got.chunked)
    length = plain.get(b"content-length")
    assert (int(length) if length is not None else None) == got.length
    assert (b"transfer-encoding" in plain) == got.chunked
    assert plain.get(b"authorization") == got.fields.get(b"authorization")
