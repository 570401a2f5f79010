"""The front door's store of repeatable answers: whole responses by request line and body, bounded in count and
bytes, least recently used dropped first."""

from __future__ import annotations

from collections import OrderedDict

__all__ = ["ANSWERS", "ANSWERS_BYTES", "ANSWER_MAX_BYTES", "Answers"]

#: Answers kept at the door, the bytes they may hold together, and the largest kept (a one-prompt answer is
#: ~1 KB): at most 32 MiB however the requests are shaped.
ANSWERS = 4_096
ANSWERS_BYTES = 32 * 1024 * 1024
ANSWER_MAX_BYTES = 64 * 1024


class Answers:
    """Whole responses (head and body, ``connection: close``) by request line and body; least recently used
    dropped first past ``maxsize`` entries or ``maxbytes`` bytes of keys and answers together."""

    def __init__(self, maxsize: int = ANSWERS, maxbytes: int = ANSWERS_BYTES) -> None:
        self.maxsize, self.maxbytes = maxsize, maxbytes
        self.nbytes = 0
        self._d: OrderedDict[tuple[bytes, bytes], bytes] = OrderedDict()

    def get(self, key: tuple[bytes, bytes]) -> bytes | None:
        answer = self._d.get(key)
        if answer is not None:
            self._d.move_to_end(key)
        return answer

    def put(self, key: tuple[bytes, bytes], answer: bytes) -> None:
        old = self._d.pop(key, None)
        if old is not None:
            self.nbytes -= len(key[0]) + len(key[1]) + len(old)
        self._d[key] = answer
        self.nbytes += len(key[0]) + len(key[1]) + len(answer)
        while self._d and (len(self._d) > self.maxsize or self.nbytes > self.maxbytes):
            (line, body), dropped = self._d.popitem(last=False)
            self.nbytes -= len(line) + len(body) + len(dropped)

    def __len__(self) -> int:
        return len(self._d)
