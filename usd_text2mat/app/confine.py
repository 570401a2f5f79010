"""What a service request may read: paths confined to the ``--root`` folders, and a pre-pass over every layer a
stage composes (inside the roots, regular files, bounded size and nesting) before USD opens any of them."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from ..core.errors import InputError, InputNotFoundError, InputTooLargeError, OutsideRootsError
from .service_api import ServiceError


def confine(path: str, roots: Sequence[Path], what: str, must_exist: bool = True) -> Path:
    """``path`` (relative to the first root, or absolute) resolved, symlinks followed, inside one of ``roots``.

    Refused (403): URLs, ``..`` components, anything that resolves outside every root. ``must_exist=False`` is
    for outputs: the folder must exist inside a root and the file, if present, must not be a symlink.
    """
    if not roots:
        raise ServiceError(403, "no_roots", f"{what}: the service was started without --root; it reads no files")
    if not isinstance(path, str) or not path.strip():
        raise ServiceError(422, "invalid_request", f"{what}: expected a path inside a root, got {path!r}")
    if "://" in path or path.startswith(("file:", "http:", "https:")):
        raise ServiceError(403, "path_outside_roots", f"{what} {path!r}: URLs are not accepted; expected a path")
    raw = Path(path)
    if ".." in raw.parts:
        raise ServiceError(403, "path_outside_roots", f"{what} {path!r}: '..' is not accepted")
    candidate = raw if raw.is_absolute() else roots[0] / raw
    try:
        resolved = candidate.resolve(strict=must_exist) if must_exist else candidate.parent.resolve(strict=True)
    except (FileNotFoundError, NotADirectoryError) as e:
        raise ServiceError(404, "not_found", f"{what} {path!r}: no such file") from e
    except (OSError, RuntimeError) as e:  # symlink loops
        raise ServiceError(403, "path_outside_roots", f"{what} {path!r}: cannot be resolved ({e})") from e
    if not must_exist:
        if candidate.is_symlink():
            raise ServiceError(403, "path_outside_roots", f"{what} {path!r} is a symlink; expected a plain file")
        resolved = resolved / candidate.name
    if not any(resolved == r or resolved.is_relative_to(r) for r in roots):
        raise ServiceError(403, "path_outside_roots", f"{what} {path!r} is outside the service's roots")
    return resolved


def confine_composition(stage: Path, roots: Sequence[Path]) -> None:
    """Before the stage is composed: every layer it composes (sublayers, references, payloads, value clips,
    whatever variant they sit in) must be a regular file inside the roots, within the limits of
    :mod:`usd_text2mat.usd.prescan` (the same pre-pass the CLI runs) - a layer outside them is not opened, nor a
    FIFO or device (which would hang a worker). Errors name the paths as authored and relative to the root, never
    a file's contents; a layer inside a ``.usdz`` is checked as its package."""
    from ..usd.prescan import inside, prescan  # pxr: only in the worker process that composes the stage

    def rel(p: Path) -> str:
        for r in roots:
            if p == r or p.is_relative_to(r):
                return str(p.relative_to(r))
        return p.name

    try:
        prescan(stage, inside(roots), rel)
    except OutsideRootsError as e:
        raise ServiceError(403, "path_outside_roots", str(e)) from e
    except InputTooLargeError as e:
        raise ServiceError(413, e.code, str(e)) from e
    except InputNotFoundError as e:
        raise ServiceError(404, "not_found", str(e)) from e
    except InputError as e:
        raise ServiceError(403, "not_a_file", str(e)) from e


def confine_assets(stage: Path, roots: Sequence[Path]) -> None:
    """Before an HTML report's previews read the stage's own textures: every asset it names (textures, MDL and
    MaterialX files; ``UsdUtils.ComputeAllDependencies``) must resolve inside the roots, else 403 naming it."""
    from pxr import UsdUtils

    _, assets, _ = UsdUtils.ComputeAllDependencies(str(stage))
    for a in assets:
        target = Path(a).resolve()
        if not any(target == r or target.is_relative_to(r) for r in roots):
            raise ServiceError(
                403,
                "path_outside_roots",
                f"the stage names the asset {target.name!r} outside the --root folders; the HTML report's preview"
                + " would read it (apply without html, or move the asset inside a root)",
            )
