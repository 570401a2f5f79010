"""Physical plausibility of UsdShade materials: ``usd-text2mat validate --physics`` and :func:`check_physics`.

Works on any stage, ours or not: every ``UsdPreviewSurface`` and OpenPBR (``ND_open_pbr_surface_surfaceshader``)
shader under a Material is read (authored constant inputs, else the schema's fallback; connected inputs are
textures or networks and are not judged). Each rule says what it checks, the range a real material falls in, and
where that range comes from (:data:`RULES`). Findings are ``implausible`` (no real material has it) or ``check``
(real materials can have it, but rarely; worth a look).

The rooms: :mod:`.rules`, :mod:`.records`, :mod:`.checks` (no USD), :mod:`.reader` (the stage).
"""

from __future__ import annotations

from .checks import check_surface, surface_values
from .reader import check_physics
from .records import PhysicsFinding, SurfaceValues
from .rules import RULES

__all__ = ["PhysicsFinding", "RULES", "SurfaceValues", "check_physics", "check_surface", "surface_values"]
