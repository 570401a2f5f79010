"""The named choices of a run: MDL shader, binding purpose, whole-object override, payload loading.

Plain string enums with no USD dependency, so the command line can offer them as ``choices`` without importing
``pxr``; :mod:`usd_text2mat.usd.author` maps them to USD tokens.
"""

from __future__ import annotations

from enum import StrEnum

__all__ = ["Load", "MdlShader", "Override", "Purpose"]


class MdlShader(StrEnum):
    """The Omniverse MDL material written for ``outputs:mdl:surface``."""

    OMNI_SURFACE = "OmniSurface"
    OMNI_PBR = "OmniPBR"


class Purpose(StrEnum):
    """The material purpose a binding is made for (``allPurpose``, ``full``, ``preview``)."""

    ALL = "all"
    FULL = "full"
    PREVIEW = "preview"


class Override(StrEnum):
    """How a look given to a whole object treats parts that carry looks of their own."""

    MAIN = "main"  # restyle the main surface (the look covering most area), keep distinct parts' looks
    ALL = "all"  # restyle every part (strongerThanDescendants)


class Load(StrEnum):
    """Which payloads ``apply`` loads before matching: all, or none (prims inside them cannot match)."""

    ALL = "all"
    NONE = "none"
