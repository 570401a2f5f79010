"""Synthetic stages for the scale benchmarks: N meshes under component assets named like a set.

``/World/Set_grp/Zone<k>_grp/<Object><letter>_<i>/Geom/Mesh`` - each asset a ``component`` with a small
cube mesh, object names drawn from :data:`OBJECTS` (50 kinds), plus the matching 50-mention paragraph.
"""

from __future__ import annotations

from pathlib import Path

from pxr import Kind, Sdf, Usd, UsdGeom, Vt

OBJECTS = (
    "Chair", "Table", "Cabinet", "Pot", "Pan", "Cup", "Plate", "Bowl", "Fridge", "Sink", "Lamp", "Vase", "Rug",
    "Book", "Shelf", "Drawer", "Stool", "Bottle", "Jar", "Kettle", "Spoon", "Fork", "Knife", "Clock", "Mirror",
    "Curtain", "Pillow", "Blanket", "Sofa", "Bench", "Door", "Window", "Frame", "Basket", "Bucket", "Candle",
    "Teapot", "Tray", "Box", "Crate", "Barrel", "Ladder", "Rope", "Pipe", "Tile", "Brick", "Plank", "Beam",
    "Railing", "Statue",
)  # fmt: skip
MATERIALS = (
    "worn oak", "brushed steel", "copper", "glossy white porcelain", "red enamel", "polished marble",
    "matte black plastic", "frosted glass", "walnut", "cast iron", "brass", "green velvet", "linen", "leather",
    "rough concrete", "terracotta", "bamboo", "pewter", "silver", "gold", "clear glass", "pine", "cork", "rubber",
    "wool", "silk", "granite", "slate", "chrome", "aluminium", "ceramic", "wicker", "birch", "mahogany", "teak",
    "jade", "ivory", "bronze", "tin", "zinc", "nickel", "cotton", "denim", "suede", "felt", "paper", "cardboard",
    "sandstone", "limestone", "obsidian",
)  # fmt: skip


def paragraph(n_mentions: int = 50) -> str:
    """One sentence per object kind: "The chairs are worn oak." ..."""
    out = []
    for obj, mat in list(zip(OBJECTS, MATERIALS, strict=True))[:n_mentions]:
        out.append(f"The {_plural(obj.lower())} are {mat}.")  # plural: every one of them, in every zone
    return " ".join(out)


def _plural(word: str) -> str:
    if word.endswith(("x", "ch", "sh")):
        return word + "es"
    if word.endswith("f"):
        return word[:-1] + "ves"
    if word.endswith("fe"):
        return word[:-2] + "ves"
    return word + "s"


def write_stage(path: Path, n_meshes: int, tris_per_mesh: int = 12) -> int:
    """Write a stage with ``n_meshes`` meshes; returns the triangle count. Uses Sdf for speed."""
    layer = Sdf.Layer.CreateNew(str(path))
    stage = Usd.Stage.Open(layer)
    UsdGeom.SetStageUpAxis(stage, UsdGeom.Tokens.z)
    UsdGeom.SetStageMetersPerUnit(stage, 0.01)
    world = UsdGeom.Xform.Define(stage, "/World")
    stage.SetDefaultPrim(world.GetPrim())
    Usd.ModelAPI(world.GetPrim()).SetKind(Kind.Tokens.assembly)
    per_zone = 100
    # A cube of `tris_per_mesh` >= 12 triangles (subdivided strips for larger counts).
    quads = max(6, tris_per_mesh // 2)
    pts = [(float(i % 2), float((i // 2) % 2), float(i // 4)) for i in range(8)]
    faces = [0, 1, 3, 2, 4, 6, 7, 5, 0, 4, 5, 1, 2, 3, 7, 6, 0, 2, 6, 4, 1, 5, 7, 3]
    extra = quads - 6
    counts = [4] * 6 + [4] * extra
    idx = faces + [0, 1, 3, 2] * extra
    with Sdf.ChangeBlock():
        for i in range(n_meshes):
            zone = i // per_zone
            obj = OBJECTS[i % len(OBJECTS)]
            letter = "ABC"[(i // len(OBJECTS)) % 3]
            zpath = Sdf.Path(f"/World/Set_grp/Zone{zone}_grp")
            if not layer.GetPrimAtPath(zpath):
                for p in (Sdf.Path("/World/Set_grp"), zpath):
                    if not layer.GetPrimAtPath(p):
                        spec = Sdf.CreatePrimInLayer(layer, p)
                        spec.specifier = Sdf.SpecifierDef
                        spec.typeName = "Xform"
                        spec.SetInfo("kind", "group")
            asset = zpath.AppendChild(f"{obj}{letter}_{i}")
            spec = Sdf.CreatePrimInLayer(layer, asset)
            spec.specifier = Sdf.SpecifierDef
            spec.typeName = "Xform"
            spec.SetInfo("kind", "component")
            t = Sdf.AttributeSpec(spec, "xformOp:translate", Sdf.ValueTypeNames.Double3)
            t.default = ((i % 100) * 3.0, (i // 100 % 100) * 3.0, (i // 10000) * 3.0)
            order = Sdf.AttributeSpec(spec, "xformOpOrder", Sdf.ValueTypeNames.TokenArray, Sdf.VariabilityUniform)
            order.default = Vt.TokenArray(["xformOp:translate"])
            mesh = Sdf.CreatePrimInLayer(layer, asset.AppendChild("Geom").AppendChild("Mesh"))
            mesh.specifier = Sdf.SpecifierDef
            mesh.typeName = "Mesh"
            mesh.nameParent.specifier = Sdf.SpecifierDef
            mesh.nameParent.typeName = "Scope"
            Sdf.AttributeSpec(mesh, "points", Sdf.ValueTypeNames.Point3fArray).default = pts
            Sdf.AttributeSpec(mesh, "faceVertexCounts", Sdf.ValueTypeNames.IntArray).default = counts
            Sdf.AttributeSpec(mesh, "faceVertexIndices", Sdf.ValueTypeNames.IntArray).default = idx
    layer.Save()
    return n_meshes * quads * 2
