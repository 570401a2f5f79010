"""Where the tool keeps rebuildable state (Chroma database, embedding cache), and a cross-process lock."""

from __future__ import annotations

import contextlib
import fcntl
import os
from collections.abc import Iterator
from pathlib import Path

__all__ = ["cache_dir", "locked"]


def cache_dir() -> Path:
    """``$USD_TEXT2MAT_CACHE``, else ``$XDG_CACHE_HOME/usd_text2mat``, else ``~/.cache/usd_text2mat``."""
    env = os.environ.get("USD_TEXT2MAT_CACHE")
    if env:
        base = Path(env)
    else:
        xdg = os.environ.get("XDG_CACHE_HOME")
        base = (Path(xdg) if xdg else Path.home() / ".cache") / "usd_text2mat"
    base.mkdir(parents=True, exist_ok=True)
    return base


@contextlib.contextmanager
def locked(name: str) -> Iterator[None]:
    """Hold an exclusive advisory lock ``<cache>/<name>.lock`` (blocks other processes, not threads)."""
    path = cache_dir() / f"{name}.lock"
    with open(path, "a+") as fh:
        fcntl.flock(fh, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(fh, fcntl.LOCK_UN)
