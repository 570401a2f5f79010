"""Opening the user's stage and writing the override layer (plain files - reports, previews, shader modules - are
written with :mod:`usd_text2mat.core.files`).

* :func:`open_stage` opens a user's stage with clear errors (missing, a directory, corrupt) and collects
  composition errors as warnings.
* :func:`override_stage` builds the non-destructive result: an in-memory root layer that sublayers the
  input and carries its ``defaultPrim``, ``upAxis`` and ``metersPerUnit``; every edit lands in it.
* :func:`save_layer` writes that layer atomically (temporary file in the same folder, then rename),
  rewriting the sublayer and asset paths relative to the output, with provenance in ``customLayerData``.
"""

from __future__ import annotations

import hashlib
import os
import re
import tempfile
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from pxr import Sdf, Tf, Usd, UsdGeom, UsdUtils, Vt

from ..core.errors import InputError, OutputError
from ..core.files import atomic_write_bytes, check_input_file
from .prescan import prescan

__all__ = [
    "OpenedStage",
    "OverrideStage",
    "check_output_path",
    "open_override_stage",
    "open_stage",
    "override_stage",
    "save_layer",
    "summarise_composition_errors",
    "unresolved_assets",
    "UnresolvedAssets",
]

USD_EXTS = {".usd", ".usda", ".usdc", ".usdz"}


@dataclass
class OpenedStage:
    stage: Usd.Stage
    path: Path
    warnings: list[str] = field(default_factory=list)


def _open_layer(path: str | os.PathLike[str]) -> tuple[Path, Sdf.Layer]:
    p = check_input_file(path, "stage")
    if p.suffix.lower() not in USD_EXTS:
        raise InputError(
            f"stage {str(path)!r}: expected a file ending in {sorted(USD_EXTS)}, got {p.suffix or 'no extension'!r}"
        )
    if p.stat().st_size == 0:
        raise InputError(f"stage {str(path)!r} is empty (0 bytes)")
    prescan(p.resolve(), shown=str)  # nesting, prim specs, arrays, file sizes of every layer it composes, first
    try:
        layer = Sdf.Layer.FindOrOpen(str(p))
    except Tf.ErrorException as e:
        why = _first_line(e)
        if "bad_alloc" in why:
            raise InputError(f"stage {str(path)!r}: USD ran out of the memory this process may use reading it") from e
        raise InputError(f"stage {str(path)!r} could not be parsed as USD: {why}") from e
    if layer is None:
        raise InputError(f"stage {str(path)!r} could not be parsed as USD")
    return p, layer


def open_stage(path: str | os.PathLike[str], load_payloads: bool = True) -> OpenedStage:
    """Open a USD stage for reading.

    Raises:
        InputNotFoundError: missing, a directory, unreadable.
        InputError: wrong extension, empty, or not parseable as USD.
    """
    p, layer = _open_layer(path)
    load = Usd.Stage.LoadAll if load_payloads else Usd.Stage.LoadNone
    try:
        stage = Usd.Stage.Open(layer, load)
    except Tf.ErrorException as e:
        raise InputError(f"stage {str(path)!r} could not be opened: {_first_line(e)}") from e
    errors = [str(e) for e in stage.GetCompositionErrors()]
    warnings, _ = summarise_composition_errors(errors)
    if line := unresolved_assets(stage, [e for e in errors if ".mtlx" not in e.lower()]).summary():
        warnings.insert(0, line)
    return OpenedStage(stage, p, warnings)


_ASSET = re.compile(r"@([^@]+)@")


#: A composition error naming a file that does not resolve, and the prim whose arc names it.
_UNRESOLVED = re.compile(r"Could not open asset @([^@]+)@ for (\w+) introduced by @[^@]*@<([^>]*)>")


@dataclass(frozen=True, slots=True)
class UnresolvedAssets:
    """Files the stage's composition arcs name that do not open (``count`` of the ``total`` its layers name),
    with the first few as (asset, the prim whose arc names it)."""

    count: int
    total: int
    first: tuple[tuple[str, str], ...] = ()

    def short(self) -> str:
        """ "1 of 7 file(s) the stage's layers name do not resolve", or "" when every file resolves."""
        return f"{self.count} of {self.total} file(s) the stage's layers name do not resolve" if self.count else ""

    def summary(self) -> str:
        """One warning line for all of them, or "" when every file resolves."""
        if not self.count:
            return ""
        asset, prim = self.first[0]
        return (
            f"{self.short()}: the prims whose references or payloads name them have no geometry (first: @{asset}@"
            + f" on <{prim}>; full list in the JSON report's composition_errors)"
        )


def unresolved_assets(stage: Usd.Stage, errors: Sequence[str] | None = None) -> UnresolvedAssets:
    """Which files named by ``stage``'s references, payloads and sublayers do not resolve (from its composition
    errors; ``errors``: those already read)."""
    found = [m for e in (errors if errors is not None else map(str, stage.GetCompositionErrors()))
             if (m := _UNRESOLVED.search(e))]  # fmt: skip
    if not found:
        return UnresolvedAssets(0, 0)
    named = {
        a for layer in stage.GetUsedLayers() if not layer.anonymous for a in layer.GetCompositionAssetDependencies()
    }
    missing = dict.fromkeys(m.group(1) for m in found)
    first = tuple((m.group(1), re.sub(r"\{[^}]*\}", "/", m.group(3)).replace("//", "/")) for m in found[:3])
    return UnresolvedAssets(len(missing), max(len(named), len(missing)), first)


def summarise_composition_errors(errors: Sequence[str]) -> tuple[list[str], list[str]]:
    """(one warning line per cause, every error in full). References to ``.mtlx`` files are one cause:
    usd-core has no MaterialX file-format plug-in, and the looks authored here do not need them. Files that do
    not resolve are another, counted in one line by :func:`open_override_stage`."""
    mtlx = [
        e for e in errors if any(a.split(":SDF_FORMAT_ARGS")[0].lower().endswith(".mtlx") for a in _ASSET.findall(e))
    ]  # noqa: E501
    lines = [f"composition error: {e}" for e in errors if e not in mtlx and not _UNRESOLVED.search(e)]
    if mtlx:
        lines.append(
            f"{len(mtlx)} MaterialX reference(s) not loaded: usd-core has no .mtlx plug-in; the looks authored "
            + "here do not depend on them (full list in the JSON report's composition_errors)"
        )
    return lines, list(errors)


@dataclass
class OverrideStage:
    """The input composed once under a new in-memory root layer that receives every edit."""

    stage: Usd.Stage
    layer: Sdf.Layer
    source_path: Path
    warnings: list[str] = field(default_factory=list)
    composition_errors: list[str] = field(default_factory=list)

    def validate_input(self) -> list[Any]:
        """Validation errors of the input stage alone (composed only when asked: a baseline for new errors)."""
        from .validate import real_errors, validate_stage  # UsdValidation: only when a written layer is checked

        return real_errors(validate_stage(Usd.Stage.Open(str(self.source_path), Usd.Stage.LoadAll)))


def open_override_stage(path: str | os.PathLike[str], load_payloads: bool = True) -> OverrideStage:
    """Open ``path`` for a non-destructive edit: an in-memory root layer that sublayers it and carries its
    ``defaultPrim``, ``upAxis`` and ``metersPerUnit``. The input is composed once, by this stage."""
    p, src_layer = _open_layer(path)
    layer = _edit_layer(src_layer, p)
    try:
        stage = Usd.Stage.Open(layer, Usd.Stage.LoadAll if load_payloads else Usd.Stage.LoadNone)
    except Tf.ErrorException as e:
        raise InputError(f"stage {str(path)!r} could not be opened: {_first_line(e)}") from e
    stage.SetEditTarget(Usd.EditTarget(layer))
    errors = [str(e) for e in stage.GetCompositionErrors()]
    warnings, full = summarise_composition_errors(errors)
    if line := unresolved_assets(stage, [e for e in errors if ".mtlx" not in e.lower()]).summary():
        warnings.insert(0, line)
    return OverrideStage(stage, layer, p, warnings, full)


def _first_line(e: BaseException) -> str:
    try:
        text = " ".join(str(e).split())
    except UnicodeDecodeError:  # USD's message quotes the bytes it choked on, and they are not UTF-8
        return "the file is not valid UTF-8 text (a .usda layer must be UTF-8)"
    return text[:300]


def override_stage(source: OpenedStage) -> tuple[Usd.Stage, Sdf.Layer]:
    """A stage whose root layer (in memory) sublayers ``source`` and holds every new opinion."""
    layer = _edit_layer(source.stage.GetRootLayer(), source.path)
    stage = Usd.Stage.Open(layer, Usd.Stage.LoadAll)
    stage.SetEditTarget(Usd.EditTarget(layer))
    return stage, layer


def _edit_layer(src_layer: Sdf.Layer, path: Path) -> Sdf.Layer:
    """An anonymous root layer that sublayers ``path`` and carries its ``defaultPrim``, ``upAxis`` and
    ``metersPerUnit`` (stage metadata is read from the root layer only, so the resolved values are authored)."""
    layer = Sdf.Layer.CreateAnonymous(".usda")
    UsdUtils.CopyLayerMetadata(src_layer, layer, skipSublayers=True, bakeUnauthoredFallbacks=False)
    if src_layer.HasDefaultPrim():
        layer.defaultPrim = src_layer.defaultPrim
    root = layer.pseudoRoot
    if not root.HasInfo(UsdGeom.Tokens.upAxis):
        root.SetInfo(UsdGeom.Tokens.upAxis, UsdGeom.GetFallbackUpAxis())  # USD's fallback, written down
    if not root.HasInfo(UsdGeom.Tokens.metersPerUnit):
        root.SetInfo(UsdGeom.Tokens.metersPerUnit, 0.01)  # USD's fallback (centimetres), written down
    layer.subLayerPaths.append(str(path))
    return layer


def new_stage(
    up_axis: str = "Z", meters_per_unit: float = 1.0, default_prim: str = "World"
) -> tuple[Usd.Stage, Sdf.Layer]:
    """An empty in-memory stage with explicit up axis, units and a default prim (for ``material``)."""
    layer = Sdf.Layer.CreateAnonymous(".usda")
    stage = Usd.Stage.Open(layer)
    UsdGeom.SetStageUpAxis(stage, up_axis)
    UsdGeom.SetStageMetersPerUnit(stage, meters_per_unit)
    root = UsdGeom.Xform.Define(stage, f"/{default_prim}")
    stage.SetDefaultPrim(root.GetPrim())
    return stage, layer


def composed_inputs(stage_file: Path) -> list[Path]:
    """Every file ``stage_file`` composes, resolved: its layer stack, references, payloads (loaded or not),
    clips and the asset files it names (``UsdUtils.ComputeAllDependencies``). An output must be none of them:
    writing the looks layer over a referenced asset would make the next run compose a cycle."""
    layers, assets, _ = UsdUtils.ComputeAllDependencies(str(stage_file))
    out = {Path(layer.realPath).resolve() for layer in layers if layer.realPath}
    out |= {Path(a).resolve() for a in assets if a}
    return sorted(out)


def check_output_path(
    out: str | os.PathLike[str],
    inputs: Iterable[Path] = (),
    exts: set[str] | None = None,
    stage: Path | None = None,
    overwrite: bool = False,
) -> Path:
    """Validate an output path before any work: parent is a folder, not an input, right extension; an existing
    USD layer there must be one usd_text2mat wrote, unchanged since, and (unless ``overwrite``) for ``stage``."""
    p = Path(out)
    exts = USD_EXTS - {".usdz"} if exts is None else exts
    if p.suffix.lower() not in exts:
        raise OutputError(
            f"output {str(out)!r}: expected a file ending in {sorted(exts)}, got {p.suffix or 'no extension'!r}"
        )
    parent = p.parent if str(p.parent) else Path(".")
    if parent.exists() and not parent.is_dir():
        raise OutputError(f"output {str(out)!r}: its parent {str(parent)!r} is a file, not a folder")
    if not parent.exists():
        raise OutputError(f"output {str(out)!r}: folder {str(parent)!r} does not exist")
    if p.is_dir():
        raise OutputError(f"output {str(out)!r} is a directory; expected a file path")
    if not os.access(parent, os.W_OK):
        raise OutputError(f"output {str(out)!r}: folder {str(parent)!r} is not writable")
    resolved = p.resolve()
    for i in inputs:
        if resolved == Path(i).resolve():
            raise OutputError(
                f"output {str(out)!r} is the same file as an input (the stage or a file it composes:"
                + f" {Path(i).name}); inputs are never overwritten - write the looks layer to a new file"
            )
    if resolved.suffix.lower() in USD_EXTS and os.path.lexists(resolved):
        if not resolved.is_file():
            raise OutputError(f"output {str(out)!r} exists and is not a regular file; expected a new or our own file")
        if not written_by_us(resolved):
            raise OutputError(
                f"output {str(out)!r} is an existing USD layer that usd_text2mat did not write (or that was changed"
                + " since); other layers are never overwritten - remove it first or write to a new file"
            )
        other = looks_layer_of(resolved)
        if stage is not None and not overwrite and other is not None and other != stage.resolve():
            raise OutputError(
                f"output {str(out)!r} is the looks layer of another stage ({other.name}); pass --overwrite to replace"
                + " it, or write to a new file"
            )
    return resolved


#: The provenance field that holds the layer's own digest: a hand-made layer carrying our key is not ours.
DIGEST_KEY = "digest"


def written_by_us(path: Path) -> bool:
    """Whether the USD layer at ``path`` is one an earlier run wrote and nobody changed since, which a re-run may
    replace: it carries our provenance (``customLayerData["usd_text2mat"]``) whose digest is the SHA-256 of its
    own text with the digest blank. Unreadable or not USD: False. Its bytes pass the pre-scan first (whatever sits
    at an output path is read as carefully as an input)."""
    try:
        prescan(path, shown=str)
        layer = Sdf.Layer.OpenAsAnonymous(str(path))
    except (Tf.ErrorException, UnicodeDecodeError, InputError):
        return False
    if layer is None:
        return False
    prov = dict(layer.customLayerData).get("usd_text2mat")
    if not isinstance(prov, dict) or not isinstance(prov.get(DIGEST_KEY), str):
        return False
    return bool(prov[DIGEST_KEY]) and _digest(layer) == prov[DIGEST_KEY]


def looks_layer_of(path: Path) -> Path | None:
    """The stage a looks layer we wrote sublayers (its first sublayer, resolved), or None."""
    try:
        layer = Sdf.Layer.OpenAsAnonymous(str(path), metadataOnly=True)
    except (Tf.ErrorException, UnicodeDecodeError):
        return None
    if layer is None or not layer.subLayerPaths:
        return None
    return (path.parent / layer.subLayerPaths[0]).resolve()


def _digest(layer: Sdf.Layer) -> str:
    """SHA-256 of ``layer``'s text with its provenance digest blank."""
    copy = Sdf.Layer.CreateAnonymous(".usda")
    copy.TransferContent(layer)
    data = dict(copy.customLayerData)
    prov = dict(data.get("usd_text2mat", {}))
    prov[DIGEST_KEY] = ""
    data["usd_text2mat"] = prov
    copy.customLayerData = data
    return hashlib.sha256(str(copy.ExportToString()).encode("utf-8")).hexdigest()


def _relative(asset: str, out_dir: Path) -> str:
    if not asset or not os.path.isabs(asset):
        return asset
    rel = os.path.relpath(asset, out_dir)
    return rel if rel.startswith("..") else f"./{rel}"


def _vt(value: Any) -> Any:
    """Python values -> types Sdf can store in a dictionary (lists of str become ``Vt.StringArray``)."""
    if isinstance(value, dict):
        return {str(k): _vt(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        if all(isinstance(v, str) for v in value):
            return Vt.StringArray(list(value))
        if all(isinstance(v, int | float) for v in value):
            return Vt.DoubleArray([float(v) for v in value])
        return Vt.StringArray([str(v) for v in value])
    return value


def _copy_for(layer: Sdf.Layer, out: Path, provenance: dict[str, Any] | None) -> Sdf.Layer:
    copy = Sdf.Layer.CreateAnonymous(out.suffix or ".usda")
    copy.TransferContent(layer)
    copy.subLayerPaths = [_relative(s, out.parent) for s in layer.subLayerPaths]
    if provenance is not None:
        data = dict(copy.customLayerData)
        data["usd_text2mat"] = _vt({**provenance, DIGEST_KEY: ""})
        copy.customLayerData = data
        data["usd_text2mat"] = _vt({**provenance, DIGEST_KEY: _digest(copy)})
        copy.customLayerData = data
    return copy


def layer_text(layer: Sdf.Layer, out: Path, provenance: dict[str, Any] | None = None) -> str:
    """The ``.usda`` text :func:`save_layer` would write at ``out`` (sublayer paths relative to it)."""
    return str(_copy_for(layer, out.with_suffix(".usda"), provenance).ExportToString())


def save_layer(
    layer: Sdf.Layer, out: Path, provenance: dict[str, Any] | None = None, within: Sequence[Path] = ()
) -> None:
    """Write ``layer`` to ``out`` atomically (:func:`~usd_text2mat.core.files.atomic_write_bytes`, ``within`` its
    allowed folders); absolute sublayer paths become relative to ``out``. A binary layer is exported into a
    private temporary folder first and its bytes written like text.

    ``layer`` itself is left unchanged (a copy is written), so a stage built on it keeps composing.
    """
    copy = _copy_for(layer, out, provenance)
    if out.suffix.lower() == ".usda":
        atomic_write_bytes(out, copy.ExportToString().encode("utf-8"), within)
        return
    with tempfile.TemporaryDirectory(prefix="usd-text2mat-") as d:
        tmp = Path(d) / f"layer{out.suffix}"
        if not copy.Export(str(tmp)):
            raise OutputError(f"could not write {str(out)!r}")
        data = tmp.read_bytes()
    atomic_write_bytes(out, data, within)
