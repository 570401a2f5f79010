"""Finish adjectives: each a documented, physically motivated edit of :class:`MaterialParams`.

An edit is a tuple of operations applied in order. Scalar operations act on one field:
``("set", v)``, ``("mul", f)``, ``("add", d)``, ``("at_least", v)`` and ``("toward", target, amount)``
(linear blend ``x + (target - x) * amount``). Colour operations act on ``base_color``: ``("scale", f)`` multiplies
linear RGB, ``("toward_rgb", (r, g, b), amount)`` blends toward a colour, ``("desaturate", amount)``
blends toward the colour's own luminance; a colour edit of ``base_color`` also edits the body colours a look
gives separately (``transmission_color``, ``subsurface_color``, ``fuzz_color``), and ``("from_base",)`` sets a
colour field to the base colour at full brightness (a glow of the body's hue). A finish with ``oxide`` turns a
copper-alloy metal into its patina (verdigris: a rough green dielectric), as weathering and oxidation do.
Results are clamped to each field's range. The table itself is :mod:`.finish_table`;
``docs/finishes.md`` is generated from :data:`FINISHES` by ``usd-text2mat finishes --markdown``.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from typing import Any

from ..core.params import COLOR_FIELDS, KIND_THRESHOLD, RANGES, MaterialParams
from .colour import luminance
from .finish_table import FINISHES, Finish, Op

__all__ = ["FINISHES", "Finish", "FinishLookup", "apply_finishes", "finish_for", "makes_metal"]

#: How a reader looks a word up in the finish table (evaluation passes one restricted to training words).
FinishLookup = Callable[[str], Finish | None]

_BY_WORD: dict[str, Finish] = {}
for _fin in FINISHES:
    for _w in (_fin.word, *_fin.synonyms):
        _BY_WORD[_w] = _fin


def finish_for(word: str) -> Finish | None:
    """The finish a word names (headword or synonym), or ``None``; British and American spellings of an -ise/-ize
    verb are one word ("galvanised", "galvanized")."""
    low = word.lower()
    found = _BY_WORD.get(low)
    if found is None and (other := _other_spelling(low)) != low:
        found = _BY_WORD.get(other)
    return found


_ISE = re.compile(r"(?<=[a-z]{3})i([sz])(e|ed|es|ing|ation)$")


def _other_spelling(word: str) -> str:
    """The -ise/-ize spelling of ``word`` that it is not ("anodised" <-> "anodized"), or the word itself."""
    return _ISE.sub(lambda m: "i" + ("z" if m.group(1) == "s" else "s") + m.group(2), word)


def _apply_color(c: tuple[float, float, float], op: Op) -> tuple[float, float, float]:
    kind = op[0]
    if kind == "from_base":
        raise ValueError("from_base is applied by apply_finishes")
    if kind == "scale":
        return (c[0] * op[1], c[1] * op[1], c[2] * op[1])
    if kind == "toward_rgb":
        t, a = op[1], op[2]
        return (c[0] + (t[0] - c[0]) * a, c[1] + (t[1] - c[1]) * a, c[2] + (t[2] - c[2]) * a)
    if kind == "desaturate":
        y, a = luminance(c), op[1]
        return (c[0] + (y - c[0]) * a, c[1] + (y - c[1]) * a, c[2] + (y - c[2]) * a)
    raise ValueError(f"unknown colour op {kind!r}; expected scale, toward_rgb or desaturate")


def _apply_scalar(x: float, op: Op) -> float:
    kind = op[0]
    if kind == "set":
        return float(op[1])
    if kind == "mul":
        return x * op[1]
    if kind == "add":
        return x + op[1]
    if kind == "toward":
        return x + (op[1] - x) * op[2]
    if kind == "at_least":
        return max(x, float(op[1]))
    raise ValueError(f"unknown op {kind!r}; expected set, mul, add, toward or at_least")


#: Body colours a base-colour edit also changes when a look gives them separately.
BODY_COLORS = ("transmission_color", "subsurface_color", "fuzz_color")
#: Verdigris, the patina of copper alloys: Werner's Nomenclature "Verdigris Green" as a reflectance (colors.tsv),
#: a rough mineral layer (basic copper carbonates and sulfates).
VERDIGRIS = (0.11196, 0.39649, 0.22738)
PATINA_ROUGHNESS = 0.7


def copper_alloy(values: dict[str, Any]) -> bool:
    """A bare metal whose F0 is copper-red to bronze (red well above blue, not gold's yellow)."""
    r, g, b = values["base_color"]
    return values["base_metalness"] >= KIND_THRESHOLD and r - b >= 0.25 and g - b <= 0.3 and r > g


def patinate(values: dict[str, Any]) -> None:
    """Turn the material in ``values`` (a :meth:`MaterialParams.to_dict`) into its verdigris patina, in place."""
    values.update(base_color=VERDIGRIS, base_metalness=0.0, coat_weight=0.0)
    values["specular_roughness"] = max(values["specular_roughness"], PATINA_ROUGHNESS)


def _clamp_field(name: str, v: Any) -> Any:
    if name in COLOR_FIELDS:
        return None if v is None else tuple(min(1.0, max(0.0, x)) for x in v)
    lo, hi = RANGES.get(name, (0.0, 1.0))
    return min(hi, max(lo, v))


def apply_finishes(params: MaterialParams, finishes: list[Finish]) -> MaterialParams:
    """Apply each finish's edits in order; values are clamped to their ranges."""
    if not finishes:
        return params  # immutable: nothing to copy
    values = params.to_dict()
    for fin in finishes:
        if fin.oxide and copper_alloy(values):
            patinate(values)
            continue
        for field_name, ops in fin.edits.items():
            for op in ops:
                if op[0] == "from_base":
                    c = tuple(values["base_color"])
                    top = max(c) or 1.0
                    values[field_name] = tuple(x / top for x in c)
                elif field_name == "base_color":
                    values[field_name] = _apply_color(tuple(values[field_name]), op)  # type: ignore[arg-type]
                    for body in BODY_COLORS:
                        if values[body] is not None:
                            values[body] = _clamp_field(body, _apply_color(tuple(values[body]), op))  # type: ignore[arg-type]
                elif field_name in COLOR_FIELDS:
                    cur = values[field_name] if values[field_name] is not None else values["base_color"]
                    values[field_name] = _apply_color(tuple(cur), op)  # type: ignore[arg-type]
                else:
                    values[field_name] = _apply_scalar(values[field_name], op)
            values[field_name] = _clamp_field(field_name, values[field_name])
    return MaterialParams.clamped(**values)


def makes_metal(finish: Finish | None) -> bool:
    """Whether a finish turns a surface metallic ("metallic": its metalness edit goes toward 1)."""
    if finish is None:
        return False
    return any(op == "toward" and args[0] >= 0.5 for op, *args in finish.edits.get("base_metalness", ()))
