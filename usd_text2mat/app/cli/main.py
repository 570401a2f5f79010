"""One run of the command line: arguments checked, the command called, every error one ``Error:`` line and
its exit code, stage commands under a memory cap when the process is ours (:func:`run`)."""

from __future__ import annotations

import argparse
import contextlib
import os
import resource
import sys
import traceback
from collections.abc import Callable, Iterator, Sequence
from typing import NoReturn

from ...core.errors import InputError, Text2MatError
from .diagnostics import python_warnings, usd_warnings
from .materials import cmd_material
from .output import WARNED
from .parser import build_parser
from .scenes import cmd_apply, cmd_assign, cmd_batch, cmd_preview, cmd_validate

Handler = Callable[[argparse.Namespace], int]


#: Commands that compose USD stages (their USD warnings go through :func:`usd_warnings`).
_STAGE_COMMANDS: set[Handler] = {cmd_material, cmd_assign, cmd_validate, cmd_apply, cmd_preview}


def main(argv: Sequence[str] | None = None, memory_cap: int | None = None) -> int:
    WARNED.clear()  # per run: one process (a test, a host's script) may call main() more than once
    # The command-line process is ours: previews render headless through EGL unless the user chose otherwise.
    # (Library code never writes the environment; API users set this themselves, see README.)
    os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
    parser = build_parser()
    args_in = list(sys.argv[1:] if argv is None else argv)
    for i, a in enumerate(args_in):
        try:
            a.encode("utf-8")
        except UnicodeEncodeError as e:  # bytes the locale could not decode arrive as lone surrogates
            sys.stderr.write(
                f"Error: argument {i + 1} is not valid UTF-8 (byte 0x{ord(a[e.start]) & 0xFF:02x} at character"
                + f" {e.start}); expected UTF-8 text\n"
            )
            return InputError.exit_code
    try:
        args = parser.parse_args(args_in)
    except SystemExit as e:
        return int(e.code or 0)
    if not getattr(args, "func", None):
        parser.print_help(sys.stderr)
        return 2
    try:
        with python_warnings(bool(getattr(args, "debug", False))):
            with _capped(memory_cap if args.func in _CAPPED else None):
                if args.func in _STAGE_COMMANDS:
                    with usd_warnings():
                        return int(args.func(args))
                return int(args.func(args))
    except Text2MatError as e:
        if args.debug:
            traceback.print_exc()
        sys.stderr.write(f"Error: {e}\n")
        return e.exit_code
    except KeyboardInterrupt:
        sys.stderr.write("Error: interrupted\n")
        return 130
    except BrokenPipeError:
        return 0
    except Exception as e:  # noqa: BLE001 - the last line of defence: one line, not a traceback
        if args.debug:
            traceback.print_exc()
        sys.stderr.write(f"Error: internal error ({type(e).__name__}: {e}); rerun with --debug and report it\n")
        return 1


#: Data memory (heap and private mappings, ``RLIMIT_DATA``) the ``usd-text2mat`` command may hold while it reads
#: stages: 2 GiB, or ``USD_TEXT2MAT_MEMORY_MB`` (0: no cap). Past it USD's parser fails its allocation and the
#: command ends with one line (exit 4), not the machine's memory.
CLI_MEMORY_BYTES = 2 * 1024**3
_CAPPED: set[Handler] = {cmd_material, cmd_assign, cmd_validate, cmd_apply, cmd_preview, cmd_batch}


def run() -> NoReturn:
    """The ``usd-text2mat`` console script: :func:`main` in a process of its own, whose stage commands run under
    :data:`CLI_MEMORY_BYTES` (the process is ours alone; ``main`` itself, called from a host's Python, caps nothing)."""
    raise SystemExit(main(memory_cap=_memory_cap()))


def _memory_cap() -> int | None:
    raw = os.environ.get("USD_TEXT2MAT_MEMORY_MB", "")
    if not raw.strip():
        return CLI_MEMORY_BYTES
    if not raw.strip().isdigit():
        sys.stderr.write(f"Warning: USD_TEXT2MAT_MEMORY_MB={raw!r} is not a whole number of MiB; using 2048\n")
        return CLI_MEMORY_BYTES
    return int(raw) * 1024**2 or None


@contextlib.contextmanager
def _capped(limit: int | None) -> Iterator[None]:
    """The soft data limit lowered to ``limit`` for one command, restored after."""
    if limit is None:
        yield
        return
    soft, hard = resource.getrlimit(resource.RLIMIT_DATA)
    cap = min(x for x in (limit, soft, hard) if x != resource.RLIM_INFINITY)  # never above the user's own limit
    resource.setrlimit(resource.RLIMIT_DATA, (cap, hard))
    try:
        yield
    finally:
        resource.setrlimit(resource.RLIMIT_DATA, (soft, hard))
