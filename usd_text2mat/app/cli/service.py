"""The commands that run the HTTP service: ``serve`` and ``lookdev``."""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import sys
from pathlib import Path

from ...core.errors import InputError
from ...core.files import check_input_file


def raise_open_files_limit() -> None:
    """The serve process's soft limit on open files up to its hard limit (a CLI process of our own; the library
    never changes process limits)."""
    import resource

    soft, hard = resource.getrlimit(resource.RLIMIT_NOFILE)
    if hard != resource.RLIM_INFINITY and soft < hard:
        with contextlib.suppress(ValueError, OSError):
            resource.setrlimit(resource.RLIMIT_NOFILE, (hard, hard))


def cmd_serve(args: argparse.Namespace) -> int:
    from ..serve import TOKEN_ENV, ServeConfig, run

    cfg = ServeConfig(
        host=args.host,
        port=args.port,
        roots=tuple(Path(r) for r in args.root or ()),
        token=args.token or os.environ.get(TOKEN_ENV) or None,
        workers=args.workers,
        queue=args.queue,
        timeout_s=args.timeout,
        header_timeout_s=args.header_timeout,
        predictor=args.predictor,
    ).check()
    raise_open_files_limit()  # the service holds a file descriptor per open connection

    def ready(url: str) -> None:
        roots = ", ".join(str(r) for r in cfg.roots) or "none (/v1/apply is refused)"
        if args.json:  # one line, so a launcher can read it and go on
            line = {"url": url, "docs": f"{url}/docs", "roots": [str(r) for r in cfg.roots]}
            sys.stdout.write(json.dumps(line) + "\n")
        else:
            print(f"serving on {url} (API docs at {url}/docs; roots: {roots}); Ctrl-C stops")
        sys.stdout.flush()

    try:
        run(cfg, ready)
    except KeyboardInterrupt:  # Ctrl-C is how a service stops: uvicorn finished its requests and closed
        pass
    sys.stderr.write("stopped\n")
    return 0


def cmd_lookdev(args: argparse.Namespace) -> int:
    """``serve`` on loopback for one stage, printing (or opening) the lookdev page's address."""
    from urllib.parse import quote

    from ..serve import TOKEN_ENV, ServeConfig, run

    stage = check_input_file(args.stage, "stage")
    roots = tuple(Path(r) for r in args.root) if args.root else (stage.parent,)
    token = args.token or os.environ.get(TOKEN_ENV) or None
    cfg = ServeConfig(host="127.0.0.1", port=args.port, roots=roots, predictor=args.predictor, token=token).check()
    rel = next((str(stage.relative_to(r)) for r in cfg.roots if stage.is_relative_to(r)), None)
    if rel is None:
        raise InputError(f"stage {args.stage!r} is outside every --root ({', '.join(map(str, cfg.roots))})")
    raise_open_files_limit()

    def ready(url: str) -> None:
        page = f"{url}/lookdev#stage={quote(rel)}"
        if args.json:
            sys.stdout.write(json.dumps({"url": url, "page": page, "roots": [str(r) for r in cfg.roots]}) + "\n")
        else:
            signin = "  (sign in with any user name and the token as the password)" if token else ""
            print(f"lookdev page: {page}{signin}  (Ctrl-C stops)")
        sys.stdout.flush()
        if args.open:
            import webbrowser  # stdlib; only when asked to open a browser

            webbrowser.open(page)

    try:
        run(cfg, ready)
    except KeyboardInterrupt:
        pass
    sys.stderr.write("stopped\n")
    return 0
