"""The canonical material record every stage speaks: 8 learned values + 3 looked-up values.

Names follow OpenPBR. All colours are linear Rec.709. ``docs/parameters.md`` maps each field to
UsdPreviewSurface, OmniSurface, OmniPBR and OpenPBR.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field, fields
from typing import Any

from .errors import InputError, ParameterRangeError

__all__ = [
    "LEARNED_FIELDS",
    "LOOKED_UP_FIELDS",
    "PARAM_FIELDS",
    "MaterialParams",
    "MaterialPrediction",
]

RGB = tuple[float, float, float]

#: The paper's 8-value latent, each in [0, 1], in latent order.
LEARNED_FIELDS: tuple[str, ...] = (
    "base_metalness",
    "specular_roughness",
    "specular_weight",
    "specular_roughness_anisotropy",
    "coat_weight",
    "coat_roughness",
    "fuzz_weight",
    "subsurface_weight",
)
#: Values that come from the knowledge base rather than the learned model.
LOOKED_UP_FIELDS: tuple[str, ...] = ("base_color", "transmission_weight", "specular_ior")
PARAM_FIELDS: tuple[str, ...] = LEARNED_FIELDS + LOOKED_UP_FIELDS

IOR_RANGE = (1.0, 3.0)


def _check_unit(name: str, value: float) -> None:
    if not isinstance(value, int | float) or isinstance(value, bool) or math.isnan(value):
        raise ParameterRangeError(name, value, 0.0, 1.0)
    if not 0.0 <= value <= 1.0:
        raise ParameterRangeError(name, value, 0.0, 1.0)


@dataclass(frozen=True, slots=True)
class MaterialParams:
    """Physically based material parameters (OpenPBR names).

    Attributes:
        base_metalness: 0 = dielectric, 1 = conductor.
        specular_roughness: 0 = mirror-smooth, 1 = fully rough.
        specular_weight: dielectric specular strength, 1 = physically correct Fresnel.
        specular_roughness_anisotropy: 0 = isotropic, 1 = fully stretched highlight (brushed).
        coat_weight: amount of clear coat (lacquer, varnish) over the base.
        coat_roughness: roughness of that coat.
        fuzz_weight: sheen / fuzz layer of fabrics and dust.
        subsurface_weight: 0 = opaque diffuse, 1 = fully subsurface (wax, skin, milk).
        base_color: linear Rec.709 RGB, each in [0, 1]; metals use it as F0 tint.
        transmission_weight: 0 = opaque, 1 = fully transmissive (glass).
        specular_ior: index of refraction in [1.0, 3.0].
    """

    base_metalness: float = 0.0
    specular_roughness: float = 0.5
    specular_weight: float = 1.0
    specular_roughness_anisotropy: float = 0.0
    coat_weight: float = 0.0
    coat_roughness: float = 0.1
    fuzz_weight: float = 0.0
    subsurface_weight: float = 0.0
    base_color: RGB = (0.8, 0.8, 0.8)
    transmission_weight: float = 0.0
    specular_ior: float = 1.5

    def __post_init__(self) -> None:
        for name in LEARNED_FIELDS + ("transmission_weight",):
            _check_unit(name, getattr(self, name))
        color = self.base_color
        if not isinstance(color, tuple) or len(color) != 3:
            raise ParameterRangeError("base_color", color, 0.0, 1.0)
        for i, c in enumerate(color):
            _check_unit(f"base_color[{i}]", c)
        ior = self.specular_ior
        if (
            not isinstance(ior, int | float)
            or isinstance(ior, bool)
            or math.isnan(ior)
            or not IOR_RANGE[0] <= ior <= IOR_RANGE[1]
        ):
            raise ParameterRangeError("specular_ior", ior, *IOR_RANGE)

    @classmethod
    def clamped(cls, **values: Any) -> MaterialParams:
        """Build from possibly out-of-range numbers by clamping each to its range (for computed values)."""
        out: dict[str, Any] = {}
        for name, v in values.items():
            if name == "base_color":
                out[name] = tuple(min(1.0, max(0.0, float(c))) for c in v)
            elif name == "specular_ior":
                out[name] = min(IOR_RANGE[1], max(IOR_RANGE[0], float(v)))
            else:
                out[name] = min(1.0, max(0.0, float(v)))
        return cls(**out)

    def with_(self, **changes: Any) -> MaterialParams:
        """Return a copy with some fields changed (clamped to their ranges)."""
        merged = self.to_dict()
        merged.update(changes)
        return MaterialParams.clamped(**merged)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready mapping of the 11 fields; ``base_color`` as a list."""
        d: dict[str, Any] = {name: getattr(self, name) for name in _FIELD_NAMES}
        d["base_color"] = list(self.base_color)
        return d

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> MaterialParams:
        """Inverse of :meth:`to_dict`. Unknown or missing keys are an error naming them."""
        if not isinstance(d, dict):
            raise InputError(f"material params: expected a JSON object, got {type(d).__name__}")
        unknown = sorted(set(d) - set(PARAM_FIELDS))
        missing = sorted(set(PARAM_FIELDS) - set(d))
        if unknown or missing:
            raise InputError(f"material params: unknown keys {unknown}, missing keys {missing}")
        values = dict(d)
        bc = values["base_color"]
        if not isinstance(bc, list | tuple) or len(bc) != 3:
            raise ParameterRangeError("base_color", bc, 0.0, 1.0)
        values["base_color"] = tuple(bc)
        return cls(**values)


_FIELD_NAMES: tuple[str, ...] = tuple(f.name for f in fields(MaterialParams))


@dataclass(frozen=True, slots=True)
class MaterialPrediction:
    """One prompt's material: what the user asked, a prim-safe look name, the parameters, and how."""

    prompt: str
    name: str
    params: MaterialParams
    source: str
    explain: dict[str, Any] = field(default_factory=dict, compare=False)

    def to_json_dict(self) -> dict[str, Any]:
        """The documented JSON form: ``{"prompt", "name", "params", "source"}``."""
        return {"prompt": self.prompt, "name": self.name, "params": self.params.to_dict(), "source": self.source}

    def to_json(self) -> str:
        return json.dumps(self.to_json_dict(), sort_keys=True)

    @classmethod
    def from_json_dict(cls, d: dict[str, Any]) -> MaterialPrediction:
        try:
            return cls(
                prompt=str(d["prompt"]),
                name=str(d["name"]),
                params=MaterialParams.from_dict(d["params"]),
                source=str(d["source"]),
            )
        except KeyError as e:
            raise InputError(f"material prediction JSON: missing key {e.args[0]!r}") from e
