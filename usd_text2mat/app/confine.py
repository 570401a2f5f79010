"""What a service request may read: paths confined to the ``--root`` folders, and a pre-pass over every layer a
stage composes (inside the roots, regular files, bounded size and nesting) before USD opens any of them."""

from __future__ import annotations

import re
import stat
from collections.abc import Sequence
from pathlib import Path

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


#: Layers one request may compose (the pre-pass stops there) and the largest layer file it opens.
MAX_LAYERS = 10_000
MAX_LAYER_BYTES = 512 * 1024 * 1024


#: What a text layer may hold before USD's parser sees it: brace nesting (prims, dictionaries) and prim specs.
#: (100,000 nested prims crash the parser; 10,000 take gigabytes.) Binary layers are read in the worker process.
MAX_NESTING = 1_000
MAX_PRIM_SPECS = 1_000_000
_USDA_TOKENS = re.compile(
    rb'"""[\s\S]*?"""|\'\'\'[\s\S]*?\'\'\'|"(?:\\.|[^"\\\n])*"|\'(?:\\.|[^\'\\\n])*\'|#[^\n]*|[{}]|\b(?:def|over|class)\b'
)


def _scan_text_layer(path: Path, shown: str) -> None:
    """Refuse a ``#usda`` layer nested deeper than :data:`MAX_NESTING` or with more than :data:`MAX_PRIM_SPECS`
    prim specs, from its text (strings and comments skipped), before USD parses it."""
    with path.open("rb") as fh:
        if not fh.read(5) == b"#usda":
            return
        data = fh.read()
    depth = deepest = prims = 0
    for m in _USDA_TOKENS.finditer(data):
        tok = m.group()
        if tok == b"{":
            depth += 1
            if depth > deepest:
                deepest = depth
                if deepest > MAX_NESTING:
                    raise ServiceError(413, "layer_too_deep", f"{shown} nests more than {MAX_NESTING:,} levels")
        elif tok == b"}":
            depth -= 1
        elif tok[:1].isalpha():
            prims += 1
            if prims > MAX_PRIM_SPECS:
                raise ServiceError(413, "too_many_prims", f"{shown} holds more than {MAX_PRIM_SPECS:,} prim specs")


def confine_composition(stage: Path, roots: Sequence[Path]) -> None:
    """Before the stage is composed: every layer it composes (sublayers, references, payloads, whatever
    variant they sit in) must be a regular file inside the roots - a layer outside them is not opened, nor a FIFO
    or device (which would hang a worker), nor a file over :data:`MAX_LAYER_BYTES`. A pre-pass over each layer's
    own asset paths (``Sdf.Layer.GetCompositionAssetDependencies``), opening only what passed; errors name the
    paths as authored and relative to the root, never a file's contents."""
    from pxr import Sdf, Tf

    def rel(p: Path) -> str:
        for r in roots:
            if p == r or p.is_relative_to(r):
                return str(p.relative_to(r))
        return p.name

    todo, seen = [stage], set()
    while todo:
        path = todo.pop()
        if path in seen:
            continue
        seen.add(path)
        if len(seen) > MAX_LAYERS:
            raise ServiceError(413, "too_many_layers", f"the stage composes more than {MAX_LAYERS:,} layers")
        try:
            st = path.stat()
        except OSError as e:
            raise ServiceError(404, "not_found", f"{rel(path)}: a layer the stage composes is missing") from e
        if not stat.S_ISREG(st.st_mode):
            raise ServiceError(403, "not_a_file", f"{rel(path)}: a layer the stage composes is not a regular file")
        if st.st_size > MAX_LAYER_BYTES:
            msg = f"{rel(path)} is {st.st_size:,} bytes; at most {MAX_LAYER_BYTES:,}"
            raise ServiceError(413, "layer_too_large", msg)
        _scan_text_layer(path, rel(path))
        try:
            layer = Sdf.Layer.FindOrOpen(str(path))
        except Tf.ErrorException:
            layer = None
        if layer is None:
            continue  # not USD: composing reports it (a composition error), nothing of it is read here
        for dep in layer.GetCompositionAssetDependencies():
            target = Path(layer.ComputeAbsolutePath(dep)).resolve()
            if not any(target == r or target.is_relative_to(r) for r in roots):
                raise ServiceError(
                    403, "path_outside_roots", f"{rel(path)} composes {dep!r}, which is outside the --root folders"
                )
            todo.append(target)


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
