"""Run ``UsdValidation`` on a stage and separate real findings from known usd-core noise.

usd-core ships no MDL or MaterialX Sdr plugins, so every MDL and ``ND_*`` shader is "not found in
sdrRegistry" and every ``*.mdl`` module is an "unresolvable external dependency". Those, and only those,
are filtered; :data:`KNOWN_NOISE` lists the rules in one place.
"""

from __future__ import annotations

import contextlib
import os
import re
import sys
import tempfile
from collections.abc import Iterator
from dataclasses import asdict, dataclass
from typing import Any

from pxr import Sdf, Usd, UsdValidation

__all__ = ["KNOWN_NOISE", "Finding", "by_layer", "validate_stage"]

#: (validator name, message pattern, why it is noise with usd-core)
KNOWN_NOISE: tuple[tuple[str, str, str], ...] = (
    ("usdShadeValidators:ShaderSdrCompliance", r"sourceType 'mdl'|'mdl'", "usd-core has no MDL Sdr parser"),
    (
        "usdShadeValidators:ShaderSdrCompliance",
        r"'ND_[A-Za-z0-9_]+'|ND_[A-Za-z0-9_]+",
        "usd-core has no MaterialX Sdr plugin",
    ),
    (
        "usdUtilsValidators:MissingReferenceValidator",
        r"\.mdl\b",
        "MDL modules resolve on the renderer's MDL search path",
    ),
)


@dataclass(frozen=True, slots=True)
class Finding:
    """One validator report. ``ignored`` is the reason when it matches :data:`KNOWN_NOISE`."""

    level: str  # "error" | "warning" | "info"
    rule: str
    message: str
    sites: tuple[str, ...]
    ignored: str = ""

    def to_json_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["sites"] = list(self.sites)
        return d


_LEVEL = {
    UsdValidation.ValidationErrorType.Error: "error",
    UsdValidation.ValidationErrorType.Warn: "warning",
}


def _noise(rule: str, message: str) -> str:
    for r, pattern, why in KNOWN_NOISE:
        if rule == r and re.search(pattern, message):
            return why
    return ""


@contextlib.contextmanager
def _quiet_mdl_warnings() -> Iterator[None]:
    """usd-core's asset localisation prints a Tf warning for every unresolvable ``*.mdl`` module straight to
    file descriptor 2; the same fact comes back as a (filtered) finding, so drop those lines only."""
    try:
        saved = os.dup(2)
    except OSError:
        yield
        return
    with tempfile.TemporaryFile() as tmp:
        sys.stderr.flush()
        os.dup2(tmp.fileno(), 2)
        try:
            yield
        finally:
            sys.stderr.flush()
            os.dup2(saved, 2)
            os.close(saved)
            tmp.seek(0)
            text = tmp.read().decode("utf-8", "replace")
    keep = [ln for ln in text.splitlines() if ln and not _MDL_WARNING.search(ln)]
    if keep:
        sys.stderr.write("\n".join(keep) + "\n")


_MDL_WARNING = re.compile(r"Failed to resolve reference @[^@]*\.mdl@")


def validate_stage(stage: Usd.Stage) -> list[Finding]:
    """All findings of every registered validator, in a stable order (known noise marked, not dropped)."""
    reg = UsdValidation.ValidationRegistry()
    ctx = UsdValidation.ValidationContext(reg.GetOrLoadAllValidators())
    out = []
    with _quiet_mdl_warnings():
        errors = ctx.Validate(stage)
    for e in errors:
        validator = e.GetValidator()
        rule = validator.GetMetadata().name if validator else e.GetName()
        msg = e.GetMessage()
        sites = []
        for s in e.GetSites():
            if s.IsPrim():
                sites.append(str(s.GetPrim().GetPath()))
            elif s.IsProperty():
                sites.append(str(s.GetProperty().GetPath()))
        level = _LEVEL.get(e.GetType(), "info")
        out.append(Finding(level, str(rule), msg, tuple(sites), _noise(str(rule), msg)))
    out.sort(key=lambda f: (f.rule, f.sites, f.message))
    return out


def by_layer(findings: list[Finding], layer: Sdf.Layer) -> tuple[list[Finding], list[Finding]]:
    """(findings at a site ``layer`` authors - a prim or property it has a spec for, the input's - every other one,
    site-less findings included): what ``validate --layer`` counts, and what it only lists."""
    ours: list[Finding] = []
    theirs: list[Finding] = []
    for f in findings:
        authored = any(layer.GetObjectAtPath(Sdf.Path(s)) for s in f.sites if Sdf.Path.IsValidPathString(s)[0])
        (ours if authored else theirs).append(f)
    return ours, theirs


def real_errors(findings: list[Finding]) -> list[Finding]:
    return [f for f in findings if f.level == "error" and not f.ignored]
