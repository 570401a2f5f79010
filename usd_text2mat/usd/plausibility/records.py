"""What the rules read and report: one surface's ``SurfaceValues`` and each ``PhysicsFinding``."""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any


@dataclass(frozen=True)
class SurfaceValues:
    """What the rules read, whichever shader it came from (OpenPBR names)."""

    base_color: tuple[float, float, float] = (0.8, 0.8, 0.8)
    base_weight: float = 1.0
    base_metalness: float = 0.0
    specular_roughness: float = 0.3
    specular_ior: float = 1.5
    transmission_weight: float = 0.0
    transmission_color: tuple[float, float, float] = (1.0, 1.0, 1.0)
    subsurface_weight: float = 0.0
    subsurface_radius: float = 1.0
    coat_weight: float = 0.0
    coat_ior: float = 1.6
    coat_color: tuple[float, float, float] = (1.0, 1.0, 1.0)
    subsurface_color: tuple[float, float, float] = (0.8, 0.8, 0.8)
    fuzz_color: tuple[float, float, float] = (1.0, 1.0, 1.0)
    thin_film_weight: float = 0.0
    thin_film_thickness: float = 0.5
    emission_luminance: float = 0.0
    emission_color: tuple[float, float, float] = (1.0, 1.0, 1.0)
    geometry_opacity: float = 1.0
    #: which inputs the shader authored (others are the schema's fallbacks)
    authored: frozenset[str] = frozenset()
    #: inputs driven by a connection (textures, networks): not judged
    connected: frozenset[str] = frozenset()


@dataclass(frozen=True)
class PhysicsFinding:
    """One rule a shader breaks: where, the value, what was expected, and the source of that range."""

    rule: str
    severity: str
    material: str
    shader: str
    input: str
    value: Any
    expected: str
    message: str
    source: str

    def to_json_dict(self) -> dict[str, Any]:
        return asdict(self)
