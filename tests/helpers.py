"""Small builders and checks shared by tests (explicit imports, no kitchen-sink module)."""

from __future__ import annotations

from pathlib import Path

from pxr import Gf, Sdf, Usd, UsdGeom, UsdShade

from usd_text2mat.usd.validate import real_errors, validate_stage


def cube_mesh(
    stage: Usd.Stage, path: str, size: float = 1.0, offset: tuple[float, float, float] = (0, 0, 0)
) -> UsdGeom.Mesh:
    """An 8-vertex, 6-quad cube mesh."""
    s = size / 2
    pts = [
        Gf.Vec3f(x * s + offset[0], y * s + offset[1], z * s + offset[2])
        for x in (-1, 1)
        for y in (-1, 1)
        for z in (-1, 1)
    ]
    mesh = UsdGeom.Mesh.Define(stage, path)
    mesh.CreatePointsAttr(pts)
    mesh.CreateFaceVertexCountsAttr([4] * 6)
    mesh.CreateFaceVertexIndicesAttr([0, 1, 3, 2, 4, 6, 7, 5, 0, 4, 5, 1, 2, 3, 7, 6, 0, 2, 6, 4, 1, 5, 7, 3])
    mesh.CreateExtentAttr([Gf.Vec3f(-s, -s, -s) + Gf.Vec3f(*offset), Gf.Vec3f(s, s, s) + Gf.Vec3f(*offset)])
    return mesh


def instanced_stage(path: Path) -> Path:
    """/World/Chair_0 and /World/Chair_1 instancing /Proto (Seat, Legs), each with an existing binding inside."""
    stage = Usd.Stage.CreateNew(str(path))
    UsdGeom.SetStageUpAxis(stage, "Z")
    UsdGeom.SetStageMetersPerUnit(stage, 1.0)
    world = UsdGeom.Xform.Define(stage, "/World")
    stage.SetDefaultPrim(world.GetPrim())
    proto = UsdGeom.Xform.Define(stage, "/Proto")
    proto.GetPrim().SetSpecifier(Sdf.SpecifierClass)
    cube_mesh(stage, "/Proto/Seat")
    cube_mesh(stage, "/Proto/Legs", 0.5, (0, 0, -1))
    mat = UsdShade.Material.Define(stage, "/Proto/Looks/Old")
    ps = UsdShade.Shader.Define(stage, "/Proto/Looks/Old/PS")
    ps.CreateIdAttr("UsdPreviewSurface")
    mat.CreateSurfaceOutput().ConnectToSource(ps.ConnectableAPI().CreateOutput("surface", Sdf.ValueTypeNames.Token))
    UsdShade.MaterialBindingAPI.Apply(stage.GetPrimAtPath("/Proto/Seat")).Bind(mat)
    for i in range(2):
        inst = UsdGeom.Xform.Define(stage, f"/World/Chair_{i}")
        inst.AddTranslateOp().Set(Gf.Vec3d(3 * i, 0, 0))
        inst.GetPrim().GetInherits().AddInherit("/Proto")
        inst.GetPrim().SetInstanceable(True)
    stage.GetRootLayer().Save()
    return path


def bound(stage: Usd.Stage, path: str, purpose: str = UsdShade.Tokens.allPurpose) -> str | None:
    m, _ = UsdShade.MaterialBindingAPI(stage.GetPrimAtPath(path)).ComputeBoundMaterial(purpose)
    return str(m.GetPath()) if m else None


def new_errors(before: Usd.Stage, after: Usd.Stage) -> list[str]:
    seen = {(f.rule, f.message) for f in real_errors(validate_stage(before))}
    return [f"{f.rule}: {f.message}" for f in real_errors(validate_stage(after)) if (f.rule, f.message) not in seen]
