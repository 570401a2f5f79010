"""The named choices of a run: MDL shader, binding purpose, whole-object override, payload loading, and the
:class:`LookOptions` that carries them together.

Plain string enums with no USD dependency, so the command line can offer them as ``choices`` without importing
``pxr``; :mod:`usd_text2mat.usd.author` maps them to USD tokens.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum

__all__ = ["Load", "LookOptions", "MdlShader", "Override", "Purpose"]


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


@dataclass(frozen=True)
class LookOptions:
    """How looks are made and bound - the options ``apply``, ``assign`` and ``material`` share, passed along as
    one value from the CLI, batch and the service to the pipeline."""

    predictor: str | None = None  # None: the default (learned)
    purpose: Purpose = Purpose.ALL
    mdl: MdlShader = MdlShader.OMNI_SURFACE
    mdl_module_dir: str | None = None  # relative to the output layer: MDL shaders reference modules there
    override: Override = Override.MAIN
    looks: str | None = None  # the scope for new materials (None: /<defaultPrim>/Looks)

    @classmethod
    def of(
        cls,
        predictor: str | None,
        purpose: Purpose | str,
        mdl: MdlShader | str,
        mdl_module_dir: str | None,
        override: Override | str,
        looks: str | None,
    ) -> LookOptions:
        """From the values a user gives (strings are checked against the enums: ``ValueError`` names a bad one)."""
        return cls(predictor, Purpose(purpose), MdlShader(mdl), mdl_module_dir, Override(override), looks)
