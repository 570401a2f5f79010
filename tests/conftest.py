"""Shared fixtures. Tests run offline; the knowledge cache lives in .pytest_cache so reruns are fast."""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
os.environ.setdefault("USD_TEXT2MAT_CACHE", str(ROOT / ".pytest_cache" / "usd_text2mat_cache"))
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")

SHARED_ASSETS = ROOT.parent / "shared" / "usd_assets"


@pytest.fixture(scope="session")
def shared_assets() -> Path:
    if not SHARED_ASSETS.is_dir():
        pytest.skip(f"integration tier: {SHARED_ASSETS} is absent")
    return SHARED_ASSETS


@pytest.fixture()
def teapot_copy(shared_assets: Path, tmp_path: Path) -> Path:
    dst = tmp_path / "Teapot"
    shutil.copytree(shared_assets / "Teapot", dst)
    return dst / "Teapot.usd"


@pytest.fixture()
def carkit_copy(shared_assets: Path, tmp_path: Path) -> Path:
    dst = tmp_path / "USD_Mini_Car_Kit"
    shutil.copytree(shared_assets / "USD_Mini_Car_Kit", dst)
    return dst / "assets" / "vehicles" / "vehicleVariants.usda"


def tree_digest(root: Path) -> dict[str, bytes]:
    """Bytes of every file under ``root`` (to prove inputs are unchanged)."""
    return {str(p.relative_to(root)): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()}
