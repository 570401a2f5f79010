"""Standalone MDL modules, one per look, filled from ``shaders/usd_text2mat_material.mdl.in``.

The module exports one material named like the look, with the canonical parameters (the paper's 11 and the
lobes: tints, coat colour and IOR, fuzz, thin film, emission, thin walls) as its arguments' defaults, built from
the MDL standard ``df`` module only (no Omniverse libraries needed).
"""

from __future__ import annotations

import math
import re
from string import Template

from ..core.names import look_name
from ..core.params import MaterialPrediction
from ..core.resources import shader_text
from ..core.version import __version__

__all__ = ["TEMPLATE", "mdl_module_text"]

TEMPLATE = "usd_text2mat_material.mdl.in"
_SAFE = re.compile(r"[^A-Za-z0-9 ,.;:()'_+-]")


def _f(x: float) -> str:
    return f"{float(x):.6g}" if "." in f"{float(x):.6g}" or "e" in f"{float(x):.6g}" else f"{float(x):.1f}"


def mdl_module_text(prediction: MaterialPrediction, name: str | None = None) -> str:
    """MDL source of a module exporting material ``name`` (a valid MDL identifier) for ``prediction``."""
    name = look_name(name or prediction.name)
    p = prediction.params
    comment = _SAFE.sub("?", prediction.prompt.replace("\n", " "))[:200]
    values = {k: _f(v) for k, v in p.to_dict().items() if isinstance(v, float | int) and not isinstance(v, bool)}

    def rgb(c: tuple[float, float, float]) -> str:
        return ", ".join(_f(x) for x in c)

    exitance = math.pi * p.emission_luminance / 683.0
    r, g, b = (_f(c) for c in p.base_color)
    values.update(
        transmission_color=rgb(p.resolved_transmission_color),
        subsurface_color=rgb(p.resolved_subsurface_color),
        coat_color=rgb(p.coat_color),
        fuzz_color=rgb(p.resolved_fuzz_color),
        thin_film_thickness_nm=_f(p.thin_film_thickness * 1000.0),
        emission_exitance=rgb(tuple(c * exitance for c in p.emission_color)),  # type: ignore[arg-type]
        thin_walled="true" if p.geometry_thin_walled else "false",
    )
    return Template(shader_text(TEMPLATE)).substitute(
        version=__version__,
        prompt_comment=comment,
        name=name,
        display_name=comment.replace('"', "'"),
        r=r,
        g=g,
        b=b,
        **values,
    )
