"""Generate the sample kitchen: our own simple geometry, laid out with the Kitchen Set's structure and names.

Run from the repository root: ``python samples/kitchen/make_kitchen.py`` (the outputs are committed).

* ``kitchen.usda`` - root layer, ``defaultPrim = "Kitchen_set"``, Z-up, centimetres (metersPerUnit 0.01),
  hierarchy ``/Kitchen_set/{Arch_grp, Props_grp/{North_grp/..., DiningTable_grp, ...}}``;
* ``kitchen_instanced.usda`` - the same set with every asset reference marked ``instanceable``;
* ``assets/<Name>/<Name>.usd`` - component root with a payload to ``<Name>_payload.usd``, which references
  ``<Name>.geom.usd`` (the geometry), as in the Kitchen Set.

No Kitchen Set file is read or copied; names and nesting mirror its published structure only.
"""

from __future__ import annotations

import math
import shutil
from pathlib import Path

from pxr import Gf, Kind, Sdf, Usd, UsdGeom

HERE = Path(__file__).resolve().parent

# asset name -> list of (part name, shape, size xyz in cm, offset xyz in cm, display colour)
Part = tuple[str, str, tuple[float, float, float], tuple[float, float, float]]
ASSETS: dict[str, list[Part]] = {
    "Refridgerator": [("Body", "box", (70, 70, 180), (0, 0, 90)), ("Handle", "box", (3, 4, 60), (36, 20, 110))],
    "Stove": [("Body", "box", (76, 65, 90), (0, 0, 45)), ("Top", "box", (76, 65, 2), (0, 0, 91))],
    "Sink": [("Basin", "box", (60, 50, 20), (0, 0, 80)), ("Faucet", "cyl", (4, 4, 30), (0, -20, 100))],
    "Countertop": [("Slab", "box", (240, 65, 4), (0, 0, 92))],
    "Cabinet": [("Box", "box", (80, 35, 70), (0, 0, 35)), ("Door", "box", (76, 2, 66), (0, 18, 35))],
    "KitchenTable": [("Top", "box", (160, 90, 4), (0, 0, 74))]
    + [
        (f"Leg{i}", "box", (5, 5, 72), (sx * 70, sy * 38, 36))
        for i, (sx, sy) in enumerate([(1, 1), (1, -1), (-1, 1), (-1, -1)])
    ],
    "Chair": [("Seat", "box", (45, 45, 4), (0, 0, 45)), ("Back", "box", (45, 4, 50), (0, 20, 70))]
    + [
        (f"Leg{i}", "box", (4, 4, 44), (sx * 19, sy * 19, 22))
        for i, (sx, sy) in enumerate([(1, 1), (1, -1), (-1, 1), (-1, -1)])
    ],
    "Pot": [("Body", "cyl", (24, 24, 16), (0, 0, 8)), ("Handle", "box", (30, 3, 2), (0, 0, 14))],
    "Pan": [("Body", "cyl", (26, 26, 5), (0, 0, 2.5)), ("Handle", "box", (22, 3, 2), (24, 0, 4))],
    "CastIron": [("Body", "cyl", (28, 28, 5), (0, 0, 2.5)), ("Handle", "box", (20, 3, 2), (24, 0, 4))],
    "TeaKettle": [("Body", "cyl", (20, 20, 18), (0, 0, 9)), ("Spout", "box", (12, 3, 3), (12, 0, 12))],
    "Cup": [("Body", "cyl", (8, 8, 9), (0, 0, 4.5))],
    "Plate": [("Body", "cyl", (24, 24, 2), (0, 0, 1))],
    "Bowl": [("Body", "cyl", (16, 16, 7), (0, 0, 3.5))],
    "Kitchen": [
        ("Floor", "box", (600, 500, 2), (0, 0, -1)),
        ("NorthWall", "box", (600, 10, 260), (0, 255, 130)),
        ("WestWall", "box", (10, 500, 260), (-305, 0, 130)),
    ],
}

# (prim path under /Kitchen_set, asset, translate xyz in cm, modeling variant letter or "")
LAYOUT: list[tuple[str, str, tuple[float, float, float]]] = [
    ("Arch_grp/Kitchen_1", "Kitchen", (0, 0, 0)),
    ("Props_grp/North_grp/FridgeArea_grp/Refridgerator_1", "Refridgerator", (240, 200, 0)),
    ("Props_grp/North_grp/StoveArea_grp/Stove_1", "Stove", (100, 210, 0)),
    ("Props_grp/North_grp/StoveArea_grp/CookingUtensils_grp/PotA_1", "Pot", (90, 210, 92)),
    ("Props_grp/North_grp/StoveArea_grp/CookingUtensils_grp/PotB_1", "Pot", (115, 200, 92)),
    ("Props_grp/North_grp/StoveArea_grp/CookingUtensils_grp/PanA_1", "Pan", (60, 150, 92)),
    ("Props_grp/North_grp/StoveArea_grp/CookingUtensils_grp/CastIron_1", "CastIron", (140, 150, 92)),
    ("Props_grp/North_grp/StoveArea_grp/CookingUtensils_grp/TeaKettle_1", "TeaKettle", (120, 225, 92)),
    ("Props_grp/North_grp/SinkArea_grp/Sink_grp/Sink_1", "Sink", (-60, 210, 0)),
    ("Props_grp/North_grp/SinkArea_grp/Countertop_grp/Countertop_1", "Countertop", (-60, 210, 0)),
    ("Props_grp/North_grp/SinkArea_grp/Cupboard_grp/CabinetA_1", "Cabinet", (-140, 230, 150)),
    ("Props_grp/North_grp/SinkArea_grp/Cupboard_grp/CabinetA_2", "Cabinet", (-60, 230, 150)),
    ("Props_grp/North_grp/SinkArea_grp/Cupboard_grp/CabinetA_3", "Cabinet", (20, 230, 150)),
    ("Props_grp/DiningTable_grp/KitchenTable_1", "KitchenTable", (-40, -60, 0)),
    ("Props_grp/DiningTable_grp/ChairB_1", "Chair", (-90, -120, 0)),
    ("Props_grp/DiningTable_grp/ChairB_2", "Chair", (10, -120, 0)),
    ("Props_grp/DiningTable_grp/ChairB_3", "Chair", (-40, 10, 0)),
    ("Props_grp/DiningTable_grp/TableTop_grp/PlateA_1", "Plate", (-80, -80, 76)),
    ("Props_grp/DiningTable_grp/TableTop_grp/PlateA_2", "Plate", (0, -80, 76)),
    ("Props_grp/DiningTable_grp/TableTop_grp/CupCBlue_1", "Cup", (-50, -90, 76)),
    ("Props_grp/DiningTable_grp/TableTop_grp/CupCBlue_2", "Cup", (30, -90, 76)),
    ("Props_grp/DiningTable_grp/TableTop_grp/CerealBowl_grp/BowlD_1", "Bowl", (-40, -40, 76)),
]


def mesh_data(shape: str, size: tuple[float, float, float], offset: tuple[float, float, float]):  # type: ignore[no-untyped-def]
    """Points, face counts and indices of a box or a 24-sided cylinder (Z axis)."""
    sx, sy, sz = (s / 2 for s in size)
    ox, oy, oz = offset
    if shape == "box":
        pts = [(ox + x * sx, oy + y * sy, oz + z * sz) for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]
        idx = [0, 1, 3, 2, 4, 6, 7, 5, 0, 4, 5, 1, 2, 3, 7, 6, 0, 2, 6, 4, 1, 5, 7, 3]
        return pts, [4] * 6, idx
    n = 24
    pts = []
    for z in (-1, 1):
        for i in range(n):
            a = 2 * math.pi * i / n
            pts.append((ox + sx * math.cos(a), oy + sy * math.sin(a), oz + z * sz))
    counts, idx = [], []
    for i in range(n):
        j = (i + 1) % n
        counts.append(4)
        idx += [i, j, n + j, n + i]
    counts += [n, n]
    idx += list(reversed(range(n))) + [n + i for i in range(n)]
    return pts, counts, idx


def write_asset(root: Path, name: str, parts: list[Part]) -> None:
    d = root / "assets" / name
    d.mkdir(parents=True, exist_ok=True)
    geom = Usd.Stage.CreateNew(str(d / f"{name}.geom.usda"))
    UsdGeom.SetStageUpAxis(geom, "Z")
    UsdGeom.SetStageMetersPerUnit(geom, 0.01)
    top = UsdGeom.Xform.Define(geom, f"/{name}")
    geom.SetDefaultPrim(top.GetPrim())
    UsdGeom.Scope.Define(geom, f"/{name}/Geom")
    for part, shape, size, offset in parts:
        pts, counts, idx = mesh_data(shape, size, offset)
        m = UsdGeom.Mesh.Define(geom, f"/{name}/Geom/{part}")
        m.CreatePointsAttr([Gf.Vec3f(*p) for p in pts])
        m.CreateFaceVertexCountsAttr(counts)
        m.CreateFaceVertexIndicesAttr(idx)
        m.CreateSubdivisionSchemeAttr("none")
        lo = Gf.Vec3f(*(min(p[i] for p in pts) for i in range(3)))
        hi = Gf.Vec3f(*(max(p[i] for p in pts) for i in range(3)))
        m.CreateExtentAttr([lo, hi])
        m.CreateDisplayColorAttr([Gf.Vec3f(0.6, 0.6, 0.6)])
    geom.GetRootLayer().Save()
    payload = Sdf.Layer.CreateNew(str(d / f"{name}_payload.usda"))
    payload.defaultPrim = name
    spec = Sdf.PrimSpec(payload, name, Sdf.SpecifierDef, "Xform")
    spec.referenceList.Prepend(Sdf.Reference(f"./{name}.geom.usda"))
    payload.Save()
    asset = Usd.Stage.CreateNew(str(d / f"{name}.usda"))
    UsdGeom.SetStageUpAxis(asset, "Z")
    UsdGeom.SetStageMetersPerUnit(asset, 0.01)
    prim = UsdGeom.Xform.Define(asset, f"/{name}").GetPrim()
    asset.SetDefaultPrim(prim)
    Usd.ModelAPI(prim).SetKind(Kind.Tokens.component)
    prim.GetPayloads().AddPayload(f"./{name}_payload.usda")
    asset.GetRootLayer().Save()


def write_set(root: Path, file_name: str, instanced: bool) -> None:
    stage = Usd.Stage.CreateNew(str(root / file_name))
    UsdGeom.SetStageUpAxis(stage, "Z")
    UsdGeom.SetStageMetersPerUnit(stage, 0.01)
    top = UsdGeom.Xform.Define(stage, "/Kitchen_set")
    stage.SetDefaultPrim(top.GetPrim())
    Usd.ModelAPI(top.GetPrim()).SetKind(Kind.Tokens.assembly)
    for path, asset, (x, y, z) in LAYOUT:
        full = Sdf.Path("/Kitchen_set").AppendPath(path)
        for anc in full.GetParentPath().GetPrefixes():  # shallow first: Define would make typeless ancestors
            if not stage.GetPrimAtPath(anc):
                g = UsdGeom.Xform.Define(stage, anc).GetPrim()
                Usd.ModelAPI(g).SetKind(Kind.Tokens.group)
        xf = UsdGeom.Xform.Define(stage, full)
        xf.AddTranslateOp().Set(Gf.Vec3d(x, y, z))
        xf.GetPrim().GetReferences().AddReference(f"./assets/{asset}/{asset}.usda")
        if instanced:
            xf.GetPrim().SetInstanceable(True)
    stage.GetRootLayer().Save()


def main() -> None:
    assets = HERE / "assets"
    if assets.exists():
        shutil.rmtree(assets)
    for name, parts in ASSETS.items():
        write_asset(HERE, name, parts)
    write_set(HERE, "kitchen.usda", instanced=False)
    write_set(HERE, "kitchen_instanced.usda", instanced=True)
    print(f"wrote {HERE / 'kitchen.usda'}, {HERE / 'kitchen_instanced.usda'} and {len(ASSETS)} assets")


if __name__ == "__main__":
    main()
