"""Author looks (UsdShade Materials) and bind them. Functions take a ``Usd.Stage``; only the CLI saves files.

Each look is one ``UsdShade.Material`` under ``/<defaultPrim>/Looks`` with three surface terminals:

* ``outputs:surface`` - ``UsdPreviewSurface`` (universal; Storm, usdview, every Hydra delegate);
* ``outputs:mdl:surface`` (+ ``mdl:displacement``/``mdl:volume``) - OmniSurface (default) or OmniPBR;
* ``outputs:mtlx:surface`` - MaterialX ``ND_open_pbr_surface_surfaceshader``.

The canonical parameters and prompt are kept on the Material as ``customData["usd_text2mat"]``.
``docs/parameters.md`` documents how each parameter maps to each target.

The rooms: :mod:`.shader_inputs`, :mod:`.looks`, :mod:`.binding`, :mod:`.main_surface`, :mod:`.assign`.
"""

from __future__ import annotations

from .assign import AssignResult, author_looks
from .binding import Binding, bind_material, purpose_token
from .looks import CUSTOM_KEY, LOOKS, define_look, looks_scope, looks_scope_note, material_params
from .main_surface import KeptPart, MainSurface, ObjectBinding, bind_object
from .shader_inputs import PREVIEW_WHITE_NITS, openpbr_values, preview_opacity

__all__ = [
    "CUSTOM_KEY",
    "LOOKS",
    "PREVIEW_WHITE_NITS",
    "MainSurface",
    "looks_scope_note",
    "AssignResult",
    "Binding",
    "KeptPart",
    "ObjectBinding",
    "author_looks",
    "bind_material",
    "bind_object",
    "define_look",
    "looks_scope",
    "material_params",
    "openpbr_values",
    "preview_opacity",
    "purpose_token",
]
