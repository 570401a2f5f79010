"""The canonical material record every stage speaks: 8 learned values, 3 looked-up values and the OpenPBR
lobes a material needs beyond them (tinted media, scatter colour, coat colour, fuzz colour, thin film,
emission, thin walls), which come from the knowledge base, finishes and rules - never from the learned model.

Names follow OpenPBR. All colours are linear Rec.709. Lengths are in metres (authored in scene units with the
stage's ``metersPerUnit``), film thickness in micrometres, luminance in nits (cd/m^2). ``docs/parameters.md``
maps each field to UsdPreviewSurface, OmniSurface, OmniPBR and OpenPBR.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field, fields
from typing import Any

from .errors import InputError, ParameterRangeError
from .explain import Explain

__all__ = [
    "LEARNED_FIELDS",
    "LOBE_FIELDS",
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
#: OpenPBR lobes beyond the paper's 11 values (optional in JSON: a missing key takes its default).
LOBE_FIELDS: tuple[str, ...] = (
    "transmission_color",
    "transmission_depth",
    "subsurface_color",
    "subsurface_radius",
    "subsurface_radius_scale",
    "coat_color",
    "coat_ior",
    "fuzz_color",
    "fuzz_roughness",
    "thin_film_weight",
    "thin_film_thickness",
    "thin_film_ior",
    "emission_luminance",
    "emission_color",
    "geometry_thin_walled",
)

IOR_RANGE = (1.0, 3.0)
#: A material is a metal from this metalness, and transmissive from this transmission weight.
KIND_THRESHOLD = 0.5
#: The specular roughness from which a transmissive surface blurs what lies behind it past recognising (frosted
#: glass): below it a clear material is see-through.
SEE_THROUGH_ROUGHNESS = 0.3
#: Ranges of the non-unit scalars: (low, high), in the units docs/parameters.md gives each.
RANGES: dict[str, tuple[float, float]] = {
    "specular_ior": IOR_RANGE,
    "coat_ior": IOR_RANGE,
    "thin_film_ior": IOR_RANGE,
    "transmission_depth": (0.0, 100.0),  # metres
    "subsurface_radius": (0.0, 1.0),  # metres
    "thin_film_thickness": (0.0, 5.0),  # micrometres
    "emission_luminance": (0.0, 1e9),  # nits; the sun's disc is ~1.6e9
}
#: Colour fields; those that may be None ("follows base_color").
COLOR_FIELDS = frozenset({"base_color", "transmission_color", "subsurface_color", "subsurface_radius_scale",
                          "coat_color", "fuzz_color", "emission_color"})  # fmt: skip
FOLLOWS_BASE = frozenset({"transmission_color", "subsurface_color", "fuzz_color"})


def _check_unit(name: str, value: float, lo: float = 0.0, hi: float = 1.0) -> None:
    if not isinstance(value, int | float) or isinstance(value, bool) or math.isnan(value):
        raise ParameterRangeError(name, value, lo, hi)
    if not lo <= value <= hi:
        raise ParameterRangeError(name, value, lo, hi)


def _check_color(name: str, color: object) -> None:
    if not isinstance(color, tuple) or len(color) != 3:
        raise ParameterRangeError(name, color, 0.0, 1.0)
    for i, c in enumerate(color):
        _check_unit(f"{name}[{i}]", c)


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
        transmission_color: the tint a transmissive medium reaches at ``transmission_depth``; None = base_color.
        transmission_depth: metres at which the medium's tint is reached (0 = at the surface).
        subsurface_color: the scattering albedo; None = base_color.
        subsurface_radius: mean free path in metres (the largest channel's).
        subsurface_radius_scale: per-channel multiplier of that radius (red scatters furthest in skin).
        coat_color: tint of the clear coat (what it does to the light passing through it).
        coat_ior: index of refraction of the coat.
        fuzz_color: colour of the fuzz / sheen; None = base_color.
        fuzz_roughness: how spread the sheen is.
        thin_film_weight: coverage of an interference film (soap bubble, oil slick, anodized titanium).
        thin_film_thickness: film thickness in micrometres.
        thin_film_ior: index of refraction of the film.
        emission_luminance: emitted luminance in nits (cd/m^2); 0 = no glow.
        emission_color: chromaticity of the emission.
        geometry_thin_walled: a thin shell (leaf, paper, soap film): light passes through without refracting.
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
    transmission_color: RGB | None = None
    transmission_depth: float = 0.0
    subsurface_color: RGB | None = None
    subsurface_radius: float = 0.003
    subsurface_radius_scale: RGB = (1.0, 0.5, 0.25)
    coat_color: RGB = (1.0, 1.0, 1.0)
    coat_ior: float = 1.5
    fuzz_color: RGB | None = None
    fuzz_roughness: float = 0.5
    thin_film_weight: float = 0.0
    thin_film_thickness: float = 0.5
    thin_film_ior: float = 1.4
    emission_luminance: float = 0.0
    emission_color: RGB = (1.0, 1.0, 1.0)
    geometry_thin_walled: bool = False

    def __post_init__(self) -> None:
        for name in _FIELD_NAMES:
            value = getattr(self, name)
            if name in COLOR_FIELDS:
                if not (value is None and name in FOLLOWS_BASE):
                    _check_color(name, value)
            elif name == "geometry_thin_walled":
                if not isinstance(value, bool):
                    raise InputError(f"geometry_thin_walled: expected true or false, got {value!r}")
            else:
                _check_unit(name, value, *RANGES.get(name, (0.0, 1.0)))

    @property
    def is_metal(self) -> bool:
        """A conductor: ``base_metalness`` at least :data:`KIND_THRESHOLD`."""
        return self.base_metalness >= KIND_THRESHOLD

    @property
    def is_clear(self) -> bool:
        """A transmissive dielectric: not a metal, ``transmission_weight`` at least :data:`KIND_THRESHOLD`."""
        return not self.is_metal and self.transmission_weight >= KIND_THRESHOLD

    @property
    def is_see_through(self) -> bool:
        """Clear (:attr:`is_clear`) and smoother than :data:`SEE_THROUGH_ROUGHNESS`: you see through it."""
        return self.is_clear and self.specular_roughness < SEE_THROUGH_ROUGHNESS

    @property
    def kind(self) -> str:
        """``metal``, ``transparent`` or ``dielectric`` (opaque): what a material *is* to a shading reference."""
        return "metal" if self.is_metal else "transparent" if self.is_clear else "dielectric"

    @property
    def resolved_transmission_color(self) -> RGB:
        """The medium's tint (``base_color`` when not given)."""
        return self.transmission_color if self.transmission_color is not None else self.base_color

    @property
    def resolved_subsurface_color(self) -> RGB:
        """The scattering albedo (``base_color`` when not given)."""
        return self.subsurface_color if self.subsurface_color is not None else self.base_color

    @property
    def resolved_fuzz_color(self) -> RGB:
        """The sheen colour (``base_color`` when not given: fibres scatter their own colour)."""
        return self.fuzz_color if self.fuzz_color is not None else self.base_color

    @classmethod
    def clamped(cls, **values: Any) -> MaterialParams:
        """Build from possibly out-of-range numbers by clamping each to its range (for computed values)."""
        out: dict[str, Any] = {}
        for name, v in values.items():
            if name in COLOR_FIELDS:
                out[name] = None if v is None else tuple(min(1.0, max(0.0, float(c))) for c in v)
            elif name == "geometry_thin_walled":
                out[name] = bool(v)
            else:
                lo, hi = RANGES.get(name, (0.0, 1.0))
                out[name] = min(hi, max(lo, float(v)))
        return cls(**out)

    def with_(self, **changes: Any) -> MaterialParams:
        """Return a copy with some fields changed (clamped to their ranges)."""
        merged = self.to_dict()
        merged.update(changes)
        return MaterialParams.clamped(**merged)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready mapping of every field; colours as lists (None: follows base_color)."""
        d: dict[str, Any] = {name: getattr(self, name) for name in _FIELD_NAMES}
        for name in COLOR_FIELDS:
            if d[name] is not None:
                d[name] = list(d[name])
        return d

    def lobes(self) -> dict[str, Any]:
        """The lobe fields that differ from their defaults (what ``--explain`` and reports show)."""
        d = self.to_dict()
        default = _DEFAULT_LOBES
        return {k: d[k] for k in LOBE_FIELDS if d[k] != default[k]}

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> MaterialParams:
        """Inverse of :meth:`to_dict`. The 11 paper values are required, the lobes optional; unknown or
        missing keys are an error naming them."""
        if not isinstance(d, dict):
            raise InputError(f"material params: expected a JSON object, got {type(d).__name__}")
        unknown = sorted(set(d) - set(PARAM_FIELDS) - set(LOBE_FIELDS))
        missing = sorted(set(PARAM_FIELDS) - set(d))
        if unknown or missing:
            raise InputError(f"material params: unknown keys {unknown}, missing keys {missing}")
        values = dict(d)
        for name in COLOR_FIELDS & set(values):
            c = values[name]
            if c is None and name in FOLLOWS_BASE:
                continue
            if not isinstance(c, list | tuple) or len(c) != 3:
                raise ParameterRangeError(name, c, 0.0, 1.0)
            values[name] = tuple(c)
        return cls(**values)


_FIELD_NAMES: tuple[str, ...] = tuple(f.name for f in fields(MaterialParams))
_DEFAULT_LOBES: dict[str, Any] = {k: v for k, v in MaterialParams().to_dict().items() if k in LOBE_FIELDS}


@dataclass(frozen=True, slots=True)
class MaterialPrediction:
    """One prompt's material: what the user asked, a prim-safe look name, the parameters, and how."""

    prompt: str
    name: str
    params: MaterialParams
    source: str
    explain: Explain | None = field(default=None, compare=False)

    def to_json_dict(self, explain: bool = False) -> dict[str, Any]:
        """The documented JSON form: ``{"prompt", "name", "params", "source"}``, with ``explain`` also
        ``"explain"`` (the typed explanation's JSON, or None) - what ``predict --json`` and ``/v1/predict`` give."""
        d: dict[str, Any] = {
            "prompt": self.prompt,
            "name": self.name,
            "params": self.params.to_dict(),
            "source": self.source,
        }
        if explain:
            d["explain"] = self.explain.to_json_dict() if self.explain else None
        return d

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
