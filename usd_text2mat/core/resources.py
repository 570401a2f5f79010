"""Access to files shipped with the package (``shaders/``) through ``importlib.resources``.

In a wheel, the repository's top-level ``shaders/`` is installed as ``usd_text2mat/shaders`` (hatch
``force-include``); in a source checkout or editable install it is read from the repository.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from .errors import AuthoringError

__all__ = ["MODELS_DIR", "WEB_DIR", "shader_text"]

#: The shipped trained models, one folder each (``usd_text2mat/models/<name>``).
MODELS_DIR = Path(__file__).resolve().parent.parent / "models"
#: The browser files: the lookdev page, the 3D view's modules and the vendored three.js (``docs/lookdev.md``).
WEB_DIR = Path(__file__).resolve().parent.parent / "app" / "static"


def shader_text(name: str) -> str:
    """Text of ``shaders/<name>``."""
    packaged = resources.files("usd_text2mat").joinpath("shaders", name)
    if packaged.is_file():
        return packaged.read_text(encoding="utf-8")
    checkout = Path(__file__).resolve().parent.parent.parent / "shaders" / name
    if checkout.is_file():
        return checkout.read_text(encoding="utf-8")
    raise AuthoringError(
        f"shader template {name!r} is missing from the installation (looked in {packaged} and {checkout})"
    )
