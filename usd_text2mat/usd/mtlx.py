"""Looks as MaterialX documents: the OpenPBR shader of a UsdShade Material, written as a ``.mtlx`` file that
MaterialX-native tools load, and checked by MaterialX itself against ``ND_open_pbr_surface_surfaceshader``.

Needs the ``materialx`` package (the ``mtlx`` extra; ``make setup`` installs it).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ..core.errors import InputError, OutputError
from ..core.files import atomic_write_bytes

__all__ = [
    "OPENPBR_NODEDEF",
    "available",
    "material_document",
    "validate_document",
    "validated_documents",
    "write_mtlx",
]

OPENPBR_NODEDEF = "ND_open_pbr_surface_surfaceshader"
#: Sdf value type -> MaterialX type
_TYPES = {"float": "float", "color3f": "color3", "bool": "boolean", "vector3f": "vector3", "int": "integer"}


def _mx() -> Any:
    try:
        import MaterialX as mx
    except ImportError as e:
        raise InputError("MaterialX output needs the materialx package: pip install 'usd_text2mat[mtlx]'") from e
    return mx


def available() -> None:
    """Raise :class:`InputError` now when materialx is missing (before a command does any work)."""
    _mx()


def _openpbr_shader(material: Any) -> Any:
    from pxr import Usd, UsdShade

    for prim in Usd.PrimRange(material.GetPrim()):
        if prim.IsA(UsdShade.Shader):
            shader = UsdShade.Shader(prim)
            if shader.GetIdAttr().Get() == OPENPBR_NODEDEF:
                return shader
    return None


def material_document(material: Any) -> Any:
    """A MaterialX document holding ``material``'s OpenPBR shader (constant inputs) and a surfacematerial."""
    mx = _mx()
    shader = _openpbr_shader(material)
    if shader is None:
        raise InputError(f"material {material.GetPath()}: no {OPENPBR_NODEDEF} shader to write as MaterialX")
    name = material.GetPath().name
    doc = mx.createDocument()
    node = doc.addNode("open_pbr_surface", f"SR_{name}", "surfaceshader")
    for inp in shader.GetInputs():
        if inp.HasConnectedSource():
            continue  # textures and networks are not carried over
        value = inp.Get()
        typ = _TYPES.get(str(inp.GetTypeName()))
        if value is None or typ is None:
            continue
        if typ == "color3":
            node.setInputValue(inp.GetBaseName(), mx.Color3(*(float(x) for x in value)), typ)
        elif typ == "vector3":
            node.setInputValue(inp.GetBaseName(), mx.Vector3(*(float(x) for x in value)), typ)
        elif typ == "boolean":
            node.setInputValue(inp.GetBaseName(), bool(value), typ)
        elif typ == "integer":
            node.setInputValue(inp.GetBaseName(), int(value), typ)
        else:
            node.setInputValue(inp.GetBaseName(), float(value), typ)
    doc.addMaterialNode(name, node)
    return doc


_LIBRARY: Any = None


def validate_document(doc: Any) -> list[str]:
    """MaterialX's own validation of ``doc`` with the standard libraries (every input's name and type checked
    against its node definition); plus that the shader resolves to :data:`OPENPBR_NODEDEF`. Empty: valid."""
    global _LIBRARY
    mx = _mx()
    if _LIBRARY is None:
        lib = mx.createDocument()
        mx.loadLibraries(mx.getDefaultDataLibraryFolders(), mx.getDefaultDataSearchPath(), lib)
        _LIBRARY = lib
    check = mx.createDocument()
    check.copyContentFrom(doc)
    check.importLibrary(_LIBRARY)
    ok, message = check.validate()
    problems = [line for line in message.splitlines() if line.strip()] if not ok else []
    for node in check.getNodes():
        if node.getType() == "surfaceshader":
            nd = node.getNodeDef()
            if nd is None or nd.getName() != OPENPBR_NODEDEF:
                problems.append(f"{node.getName()}: resolves to {nd.getName() if nd else 'no nodedef'}")
    return problems


def validated_documents(materials: dict[str, Any]) -> dict[str, str]:
    """Look name -> the ``.mtlx`` XML of its OpenPBR shader; every document is validated first and an invalid
    one is an :class:`~usd_text2mat.core.errors.OutputError`, not text."""
    mx = _mx()
    out = {}
    for mat in materials.values():
        name = mat.GetPath().name
        doc = material_document(mat)
        problems = validate_document(doc)
        if problems:
            raise OutputError(f"MaterialX document for {name} is invalid: {'; '.join(problems[:3])}")
        out[name] = str(mx.writeToXmlString(doc))
    return out


def write_mtlx(materials: dict[str, Any], folder: Path, overwrite: bool = False) -> list[Path]:
    """One ``<Look>.mtlx`` per material in ``folder`` (:func:`validated_documents`; clashes checked before any
    file is written)."""
    docs = validated_documents(materials)
    paths = {name: folder / f"{name}.mtlx" for name in docs}
    clash = sorted(p.name for p in paths.values() if p.exists())
    if clash and not overwrite:
        raise OutputError(f"--mtlx {str(folder)!r} already holds {', '.join(clash[:3])}; pass --overwrite to replace")
    folder.mkdir(parents=True, exist_ok=True)
    for name, text in docs.items():
        atomic_write_bytes(paths[name], text.encode("utf-8"))
    return list(paths.values())
