"""The lookdev page's scene (usd_text2mat.usd.scene_buffers): one buffer per distinct gprim drawn at every place
it stands - native instances and PointInstancer points - with its parts and starting looks."""

from __future__ import annotations

import base64
from pathlib import Path
from typing import Any

import numpy as np
from pxr import Gf, Sdf, Usd, UsdGeom, UsdShade, Vt

from usd_text2mat.usd.scene_buffers import FORMAT, scene_buffers

from .helpers import cube_mesh, instanced_stage


def _where(doc: dict[str, Any], path: str) -> list[np.ndarray]:
    """The world positions (translation rows of USD's row-vector matrices) of every place ``path`` is drawn."""
    places = [i for m in doc["meshes"] for i in m["instances"] if i["path"] == path]
    return [np.asarray(i["matrix"]).reshape(4, 4)[3, :3] for i in places]


def test_native_instances_are_one_mesh_drawn_at_each_instance(tmp_path: Path) -> None:
    stage = Usd.Stage.Open(str(instanced_stage(tmp_path / "chairs.usda")))
    doc = scene_buffers(stage).to_json_dict()
    assert doc["format"] == FORMAT and doc["up"] == "Z"
    seats = [m for m in doc["meshes"] if any(i["path"].endswith("/Seat") for i in m["instances"])]
    assert len(seats) == 1
    assert [i["path"] for i in seats[0]["instances"]] == ["/World/Chair_0/Seat", "/World/Chair_1/Seat"]
    assert [list(p) for p in _where(doc, "/World/Chair_1/Seat")] == [[3.0, 0.0, 0.0]]
    positions = np.frombuffer(base64.b64decode(seats[0]["positions"]), np.float32)
    assert len(positions) == 12 * 3 * 3  # a cube: 6 quads, 12 triangles, 3 corners each, xyz
    assert doc["prims"] == 4 and doc["triangles"] == 4 * 12


def test_point_instancer_prototypes_are_drawn_at_every_point(tmp_path: Path) -> None:
    stage = Usd.Stage.CreateNew(str(tmp_path / "scatter.usda"))
    UsdGeom.Xform.Define(stage, "/World").AddTranslateOp().Set(Gf.Vec3d(0, 10, 0))
    pi = UsdGeom.PointInstancer.Define(stage, "/World/Scatter")
    proto = UsdGeom.Xform.Define(stage, "/World/Scatter/Prototypes/Rock")
    proto.AddTranslateOp().Set(Gf.Vec3d(0, 0, 1))  # the prototype root's own transform is kept
    cube_mesh(stage, "/World/Scatter/Prototypes/Rock/Body", offset=(0, 0, 0))
    UsdGeom.Xform(stage.GetPrimAtPath("/World/Scatter/Prototypes/Rock/Body")).AddTranslateOp().Set(Gf.Vec3d(1, 0, 0))
    pi.CreatePrototypesRel().SetTargets([proto.GetPath()])
    pi.CreateProtoIndicesAttr(Vt.IntArray([0, 0, 0, 0]))
    pi.CreatePositionsAttr(
        Vt.Vec3fArray([Gf.Vec3f(0, 0, 0), Gf.Vec3f(5, 0, 0), Gf.Vec3f(0, 0, 7), Gf.Vec3f(9, 9, 9)])
    )
    # the third point turned 90 degrees about y and scaled 2x: the body's offset (1, 0, 1) from the point becomes
    # (2, 0, -2) - the product's order matters; the fourth point is hidden by its id
    quarter = Gf.Quath(0.70710678, 0, 0.70710678, 0)
    pi.CreateOrientationsAttr(Vt.QuathArray([Gf.Quath(1, 0, 0, 0)] * 2 + [quarter, Gf.Quath(1, 0, 0, 0)]))
    pi.CreateScalesAttr(Vt.Vec3fArray([Gf.Vec3f(1, 1, 1)] * 2 + [Gf.Vec3f(2, 2, 2), Gf.Vec3f(1, 1, 1)]))
    pi.CreateIdsAttr(Vt.Int64Array([10, 11, 12, 13]))
    pi.InvisIds(Vt.Int64Array([13]), Usd.TimeCode.Default())
    hidden = cube_mesh(stage, "/World/Hidden")
    hidden.MakeInvisible()
    doc = scene_buffers(stage).to_json_dict()
    path = "/World/Scatter/Prototypes/Rock/Body"
    got = sorted(tuple(round(float(v), 2) for v in p) for p in _where(doc, path))  # (orientations are halves)
    # body, prototype root, point (turned, scaled), instancer; the hidden point is not drawn
    assert got == [(1.0, 10.0, 1.0), (2.0, 10.0, 5.0), (6.0, 10.0, 1.0)], got
    assert len(doc["meshes"]) == 1 and doc["prims"] == 3  # the prototype is not also drawn where it is defined
    assert not _where(doc, "/World/Hidden")


def test_parts_are_geomsubsets_with_their_bound_looks(tmp_path: Path) -> None:
    stage = Usd.Stage.CreateNew(str(tmp_path / "parts.usda"))
    mesh = cube_mesh(stage, "/World/Box")
    lid = UsdGeom.Subset.CreateGeomSubset(mesh, "Lid", UsdGeom.Tokens.face, Vt.IntArray([0, 1]))
    mat = UsdShade.Material.Define(stage, "/World/Looks/Red")
    ps = UsdShade.Shader.Define(stage, "/World/Looks/Red/PS")
    ps.CreateIdAttr("UsdPreviewSurface")
    ps.CreateInput("diffuseColor", Sdf.ValueTypeNames.Color3f).Set(Gf.Vec3f(0.8, 0.1, 0.1))
    ps.CreateInput("metallic", Sdf.ValueTypeNames.Float).Set(1.0)
    mat.CreateSurfaceOutput().ConnectToSource(ps.ConnectableAPI().CreateOutput("surface", Sdf.ValueTypeNames.Token))
    UsdShade.MaterialBindingAPI.Apply(lid.GetPrim()).Bind(mat)
    doc = scene_buffers(stage).to_json_dict()
    parts = {p["name"]: p for p in doc["meshes"][0]["parts"]}
    assert set(parts) == {"Lid", ""} and parts["Lid"]["count"] == 4 and parts[""]["count"] == 8
    assert abs(parts["Lid"]["color"][0] - 0.8) < 1e-6 and parts["Lid"]["metallic"] == 1.0
    assert parts[""]["metallic"] == 0.0
