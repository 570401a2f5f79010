"""``usd-text2mat`` command line. Thin: parse arguments, call the API, print, map errors to exit codes.

Data goes to stdout (``--json`` for pipelines), diagnostics to stderr. Errors print one line,
``Error: ...``, and exit with the code documented in ``docs/errors.md`` (``--debug`` shows tracebacks).

The rooms: :mod:`.parser` (the arguments and ``--help``), one module of commands per area (:mod:`.materials`,
:mod:`.scenes`, :mod:`.models`, :mod:`.service`), :mod:`.output` (terminal tables and JSON), :mod:`.diagnostics`
(Python's and USD's warnings as our ``Warning:`` lines) and :mod:`.main` (the run: errors to exit codes, the
memory cap). Each command imports what it runs inside its function (the one place in the package that does so
as a rule): ``--help`` and ``--version`` load none of pxr, onnxruntime, chromadb, torch or fastapi, and
``predict`` no pxr.
"""

from __future__ import annotations

from .main import CLI_MEMORY_BYTES, main, run

__all__ = ["CLI_MEMORY_BYTES", "main", "run"]
