"""Stage -> PNG with pyrender (headless EGL; Mesa llvmpipe works on CPU), and prompt swatch sheets.

The composed stage is read with payloads loaded and instances expanded; meshes are fan-triangulated,
GeomSubsets with their own bindings become separate primitives, gprims (Cube, Sphere, Cylinder, Cone,
Capsule) are tessellated with trimesh, and world transforms come from ``UsdGeom.XformCache``. A bound
material gives a pyrender metallic-roughness material from our canonical parameters when present,
else from its UsdPreviewSurface constants; unbound geometry uses ``displayColor`` (else grey).
Transmission becomes alpha blending. Z-up stages are rotated to pyrender's Y-up; the camera frames the
scene's bounds unless ``camera`` names a UsdGeom.Camera. Lighting: key, fill and rim lights + ambient.

The rooms: :mod:`.looks` (materials -> looks), :mod:`.scene` (stage -> draw batches), :mod:`.gl` (pyrender),
:mod:`.render` (the public renders), :mod:`.swatches` (swatch sheets).
"""

from __future__ import annotations

from .gl import GL_PACKAGES, gl_available
from .render import PreviewResult, render_stage, render_to_png
from .swatches import render_swatches, swatch_tiles

__all__ = [
    "GL_PACKAGES",
    "PreviewResult",
    "gl_available",
    "render_stage",
    "render_swatches",
    "render_to_png",
    "swatch_tiles",
]
