"""Python's and USD's warnings during a command, as our one-line ``Warning:`` messages, each said once."""

from __future__ import annotations

import contextlib
import re
from collections.abc import Iterator
from typing import Any

from ...core.options import MdlShader
from .output import WARNED, warn


@contextlib.contextmanager
def python_warnings(debug: bool) -> Iterator[None]:
    """Python warnings (ours: an unwritable cache folder, a rebuilt corrupt cache) as one ``Warning:`` line
    each, without the source line; with ``--debug`` as Python prints them."""
    import warnings

    if debug:
        yield
        return
    with warnings.catch_warnings():

        def show(message: Any, category: Any, filename: str, lineno: int, file: Any = None, line: Any = None) -> None:
            text = " ".join(str(message).split())
            if text not in WARNED:
                warn(text)

        warnings.showwarning = show
        yield


_VALIDATOR_PATH_NOISE = re.compile(r"^Ill-formed SdfPath <[^>]*\.[A-Za-z0-9]+> at character \d+")


_USD_NOISE = re.compile(r"^In <[^>]*>: |\s*\(instantiating stage on stage @[^@]*@ <0x[0-9a-f]+>\)$")


@contextlib.contextmanager
def usd_warnings() -> Iterator[None]:
    """USD's own warnings (a missing reference, say), once each as our ``Warning:`` lines, instead of one
    raw ``Warning: in _ReportErrors at line ... of stage.cpp`` line per stage USD composes. Warnings that
    repeat one we printed already (composition errors) are dropped; on failure only the error is shown."""
    from pxr import Tf

    ours = {f"{m.value}.mdl" for m in MdlShader}  # Omniverse's MDL library: resolves there, not here
    trap_type = getattr(Tf, "DiagnosticTrap", None)
    if trap_type is None:  # an older USD: its warnings print as they always did
        yield
        return
    with trap_type() as trap:
        ok = False
        try:
            yield
            ok = True
        finally:
            for w in trap.GetWarnings() if ok else []:
                text = _USD_NOISE.sub("", " ".join(str(w.commentary).split()))
                assets = set(re.findall(r"@([^@]+)@|<([^>]+)>", text))
                assets = {a or b for a, b in assets}
                if not text or assets & ours or any(a.split(":SDF_FORMAT_ARGS")[0].endswith(".mtlx") for a in assets):
                    continue  # Omniverse's MDL library, and .mtlx references (summarised in one line already)
                if _VALIDATOR_PATH_NOISE.match(text):
                    continue  # UsdValidation's missing-reference check parsing an asset path as a prim path
                told = " ".join(WARNED)
                if text in told or any(a.startswith("/") and f"@{a}@" in told for a in assets):
                    continue  # said already: a composition error names the same missing asset (which USD's
                    # missing-reference validator also turns into an "Ill-formed SdfPath </that/file>" warning)
                warn(f"USD: {text}")
            trap.ClearWarnings()
