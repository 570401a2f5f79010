"""``python -m usd_text2mat.app.cli``: the ``usd-text2mat`` command."""

from __future__ import annotations

from .main import run

run()
