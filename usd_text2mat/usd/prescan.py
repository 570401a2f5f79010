"""Before USD parses a stage: every layer it composes read as bytes first, so no input can crash or exhaust the
process that opens it - the CLI and the service's workers alike.

Each layer the stage composes (sublayers, references, payloads, value clips, whatever variant they sit in:
``Sdf.Layer.GetCompositionAssetDependencies`` of each layer, and the ``clips`` metadata's asset paths) must be a
regular file of at most :data:`MAX_LAYER_BYTES`; a text (``#usda``) layer may nest at most :data:`MAX_NESTING`
levels, hold at most :data:`MAX_PRIM_SPECS` prim specs and no array literal over :data:`MAX_ARRAY_BYTES` - USD's
text parser segfaults on 100,000 nested prims and takes gigabytes on 10,000, or on a 200 MB array. A layer is
opened with Sdf only after its bytes passed. ``allowed`` (the service's ``--root`` confinement) is asked about
every file before it is read. Refusals are :class:`~usd_text2mat.core.errors.InputTooLargeError` (what and how
much) or :class:`~usd_text2mat.core.errors.InputError` (not a regular file); a refused file's content is never
quoted.
"""

from __future__ import annotations

import re
import stat
import zipfile
from collections.abc import Callable, Sequence
from functools import lru_cache
from pathlib import Path

from pxr import Sdf, Tf

from ..core.errors import InputError, InputNotFoundError, InputTooLargeError, OutsideRootsError

__all__ = [
    "MAX_ARRAY_BYTES",
    "MAX_LAYERS",
    "MAX_LAYER_BYTES",
    "MAX_NESTING",
    "MAX_PRIM_SPECS",
    "inside",
    "prescan",
    "scan_text_layer",
]

#: Layers one stage may compose (the walk stops there) and the largest layer file read.
MAX_LAYERS = 10_000
MAX_LAYER_BYTES = 512 * 1024 * 1024
#: What a text layer may hold before USD's parser sees it: brace nesting (prims, dictionaries), prim specs, and
#: the bytes of one array literal (``[...]``: 64 MiB of text is some 5 million points).
MAX_NESTING = 1_000
MAX_PRIM_SPECS = 1_000_000
MAX_ARRAY_BYTES = 64 * 1024 * 1024
_USDA_TOKENS = re.compile(
    rb'"""[\s\S]*?"""|\'\'\'[\s\S]*?\'\'\'|"(?:\\.|[^"\\\n])*"|\'(?:\\.|[^\'\\\n])*\'|@@@[\s\S]*?@@@|@[^@\n]*@'
    + rb"|#[^\n]*|[{}\[\]]|\b(?:def|over|class)\b"
)  # strings, asset paths (@...@, @@@...@@@) and comments are skipped whole: a brace inside one counts for nothing

#: Called with each file the walk would read and the layer and asset path that name it; raises to refuse it.
Allowed = Callable[[Path, str, str], None]


def inside(roots: Sequence[Path]) -> Allowed:
    """The confinement check the CLI's ``--root`` and the service share: every file the stage composes lies
    inside one of ``roots`` (resolved, symlinks followed), else :class:`OutsideRootsError` naming the path as
    authored, before the file is read."""
    resolved = [Path(r).resolve() for r in roots]

    def check(target: Path, by: str, dep: str) -> None:
        if not any(target == r or target.is_relative_to(r) for r in resolved):
            where = f"{by} composes {dep!r}, which" if by else f"the stage {target.name!r}"
            raise OutsideRootsError(f"{where} is outside the --root folders")

    return check


def scan_text_layer(path: Path, shown: str) -> None:
    """Refuse a ``#usda`` layer nested deeper than :data:`MAX_NESTING`, with more than :data:`MAX_PRIM_SPECS`
    prim specs or an array literal over :data:`MAX_ARRAY_BYTES`, from its text (strings and comments skipped)."""
    st = path.stat()
    _scan(str(path), st.st_mtime_ns, st.st_size, shown)


@lru_cache(maxsize=4096)
def _scan(path: str, _mtime_ns: int, _size: int, shown: str) -> None:
    """One scan per file version (the service's confinement walk and the open that follows read it once); a
    ``.usdz`` package's text layers are scanned entry by entry (a package stores them uncompressed)."""
    if zipfile.is_zipfile(path):
        with zipfile.ZipFile(path) as z:
            for info in z.infolist():
                if info.filename.lower().endswith((".usda", ".usd")) and info.file_size <= MAX_LAYER_BYTES:
                    with z.open(info) as fh:
                        if fh.read(5) == b"#usda":
                            _scan_text(fh.read(), f"{shown}[{info.filename}]")
        return
    with open(path, "rb") as fh:
        if fh.read(5) != b"#usda":
            return
        data = fh.read()
    _scan_text(data, shown)


def _scan_text(data: bytes, shown: str) -> None:
    depth = deepest = prims = 0
    array_at = -1
    for m in _USDA_TOKENS.finditer(data):
        tok = m.group()
        if tok == b"{":
            depth += 1
            if depth > deepest:
                deepest = depth
                if deepest > MAX_NESTING:
                    raise InputTooLargeError("layer_too_deep", f"{shown} nests more than {MAX_NESTING:,} levels")
        elif tok == b"}":
            depth -= 1
        elif tok == b"[":
            if array_at < 0:
                array_at = m.start()
        elif tok == b"]":
            if array_at >= 0 and m.end() - array_at > MAX_ARRAY_BYTES:
                msg = f"{shown} holds an array of {m.end() - array_at:,} bytes of text; at most {MAX_ARRAY_BYTES:,}"
                raise InputTooLargeError("array_too_large", msg)
            array_at = -1
        elif tok[:1].isalpha():
            prims += 1
            if prims > MAX_PRIM_SPECS:
                raise InputTooLargeError("too_many_prims", f"{shown} holds more than {MAX_PRIM_SPECS:,} prim specs")
    if array_at >= 0 and len(data) - array_at > MAX_ARRAY_BYTES:
        raise InputTooLargeError("array_too_large", f"{shown} holds an unclosed array over {MAX_ARRAY_BYTES:,} bytes")


def _clip_assets(layer: Sdf.Layer) -> list[str]:
    """Asset paths of every prim's value clips (``clips`` metadata: assetPaths and manifestAssetPath)."""
    out: list[str] = []

    def visit(path: Sdf.Path) -> None:
        spec = layer.GetPrimAtPath(path)
        if spec is None or not spec.HasInfo("clips"):
            return
        for clip_set in dict(spec.GetInfo("clips")).values():
            template = dict(clip_set).get("templateAssetPath")
            if isinstance(template, str) and template:
                out.extend(_template_matches(layer, template))
            for key in ("assetPaths", "manifestAssetPath", "templateAssetPath"):
                value = dict(clip_set).get(key)
                if value is None:
                    continue
                for a in [value] if isinstance(value, Sdf.AssetPath | str) else list(value):
                    path = a.path if isinstance(a, Sdf.AssetPath) else str(a)
                    if path:
                        out.append(path)

    layer.Traverse(Sdf.Path.absoluteRootPath, visit)
    return out


def _template_matches(layer: Sdf.Layer, template: str) -> list[str]:
    """The files a clip template (``./clips/clip.###.usda``) can name: every file in its folder that matches it -
    each is then checked like any other layer (USD generates their names from the template's times)."""
    folder, _, name = template.replace("\\", "/").rpartition("/")
    base = Path(layer.ComputeAbsolutePath(folder or "."))
    if "#" not in name or not base.is_dir():
        return []
    parts = re.split(r"(#+(?:\.#+)?)", name)  # "clip.###.usda" -> the digits USD puts in place of the #s
    pattern = re.compile("".join(r"-?\d+(?:\.\d+)?" if p.startswith("#") else re.escape(p) for p in parts) + "$")
    return [f"{folder}/{p.name}" if folder else p.name for p in sorted(base.iterdir()) if pattern.match(p.name)]


def prescan(stage: Path, allowed: Allowed | None = None, shown: Callable[[Path], str] = lambda p: p.name) -> None:
    """Walk every layer ``stage`` composes, reading each only after :func:`scan_text_layer` and ``allowed``
    passed it (see the module docstring). ``shown`` names a file in messages."""
    todo, seen = [(stage, "", "")], set()
    while todo:
        path, by, dep = todo.pop()
        if path in seen:
            continue
        seen.add(path)
        if len(seen) > MAX_LAYERS:
            raise InputTooLargeError("too_many_layers", f"the stage composes more than {MAX_LAYERS:,} layers")
        outer = Path(str(path).split("[", 1)[0])  # a layer inside a .usdz: the package is the file
        if allowed is not None:
            allowed(outer, by, dep)
        try:
            st = outer.stat()
        except OSError as e:
            if not by:
                raise InputNotFoundError(f"{shown(path)}: no such stage") from e
            continue  # a file that does not resolve (or a clip template): composing reports it
        if stat.S_ISDIR(st.st_mode) and by:
            continue  # a folder named as a layer: composing reports it; nothing hangs on it
        if not stat.S_ISREG(st.st_mode):
            raise InputError(f"{shown(outer)}: a layer the stage composes is not a regular file")
        if st.st_size > MAX_LAYER_BYTES:
            msg = f"{shown(outer)} is {st.st_size:,} bytes; at most {MAX_LAYER_BYTES:,}"
            raise InputTooLargeError("layer_too_large", msg)
        if outer == path:
            scan_text_layer(path, shown(path))
        try:
            layer = Sdf.Layer.FindOrOpen(str(path))
        except (Tf.ErrorException, UnicodeDecodeError):  # USD's message may quote bytes that are not UTF-8
            layer = None
        if layer is None:
            continue  # not USD: composing reports it, nothing of it is read here
        for asset in [*layer.GetCompositionAssetDependencies(), *_clip_assets(layer)]:
            if not asset:
                continue  # an internal reference or payload (@@): no file
            target = layer.ComputeAbsolutePath(asset)
            if "[" in target:  # "/abs/pkg.usdz[inner.usd]": the package resolved, the inner path kept
                head, _, inner = target.partition("[")
                todo.append((Path(f"{Path(head).resolve()}[{inner}"), shown(path), asset))
            else:
                todo.append((Path(target).resolve(), shown(path), asset))
