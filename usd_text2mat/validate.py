"""Run ``UsdValidation`` on a stage and separate real findings from known usd-core noise.

usd-core ships no MDL or MaterialX Sdr plugins, so every MDL and ``ND_*`` shader is "not found in
sdrRegistry" and every ``*.mdl`` module is an "unresolvable external dependency". Those, and only those,
are filtered; :data:`KNOWN_NOISE` lists the rules in one place.
"""

from __future__ import annotations

import re
from dataclasses import asdict, dataclass
from typing import Any

from pxr import Usd, UsdValidation

__all__ = ["KNOWN_NOISE", "Finding", "validate_stage"]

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


def validate_stage(stage: Usd.Stage) -> list[Finding]:
    """All findings of every registered validator, in a stable order (known noise marked, not dropped)."""
    reg = UsdValidation.ValidationRegistry()
    ctx = UsdValidation.ValidationContext(reg.GetOrLoadAllValidators())
    out = []
    for e in ctx.Validate(stage):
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


def real_errors(findings: list[Finding]) -> list[Finding]:
    return [f for f in findings if f.level == "error" and not f.ignored]
