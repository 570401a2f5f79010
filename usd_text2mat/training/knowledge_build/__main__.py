"""``python -m`` entry point."""

from __future__ import annotations

import sys

from .build import main

raise SystemExit(main(sys.argv[1:]))
