"""The lookdev page's scene (usd_text2mat.usd.scene_buffers): one buffer per distinct gprim drawn at every place
it stands - native instances and PointInstancer points - with its parts and starting looks."""

from __future__ import annotations

import base64
from pathlib import Path
from typing import Any

import numpy as np
from pxr import Gf, Sdf, Usd, UsdGeom, UsdShade, Vt

from usd_text2mat.usd.scene_buffers import (
    FORMAT,
    MERGE_TRIANGLES,
    PartLook,
    SceneMesh,
    ScenePart,
    merge_singles,
    scene_buffers,
)

from ..helpers import cube_mesh, instanced_stage


def _floats(b64: str) -> np.ndarray:
    return np.frombuffer(base64.b64decode(b64), np.float32).reshape(-1, 3)


def _corners(mesh: dict[str, Any], key: str) -> np.ndarray:
    """A mesh's ``positions`` or ``normals`` at each triangle corner (through its ``indices``)."""
    return _floats(mesh[key])[np.frombuffer(base64.b64decode(mesh["indices"]), "<u4")]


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
    assert len(_corners(seats[0], "positions")) == 12 * 3  # a cube: 6 quads, 12 triangles, 3 corners each
    assert len(_floats(seats[0]["positions"])) == 8  # smooth (a subdivision surface): its 8 points, shared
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
    pi.CreatePositionsAttr(Vt.Vec3fArray([Gf.Vec3f(0, 0, 0), Gf.Vec3f(5, 0, 0), Gf.Vec3f(0, 0, 7), Gf.Vec3f(9, 9, 9)]))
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
    parts = {p["name"]: p for m in doc["meshes"] for p in m["parts"]}  # one place: merged, a mesh per look
    assert set(parts) == {"Lid", ""} and parts["Lid"]["count"] == 4 and parts[""]["count"] == 8
    assert parts["Lid"]["path"] == "/World/Box/Lid" and parts[""]["path"] == "/World/Box"
    assert abs(parts["Lid"]["color"][0] - 0.8) < 1e-6 and parts["Lid"]["metallic"] == 1.0
    assert parts[""]["metallic"] == 0.0


def test_gprims_drawn_once_are_merged_per_look_in_world_space(tmp_path: Path) -> None:
    """Three boxes drawn once each, two grey and one red: two merged meshes (one per starting look), each part
    with its own path and its triangles moved to where the box stands; an instanced gprim stays its own mesh."""
    stage = Usd.Stage.Open(str(instanced_stage(tmp_path / "chairs.usda")))
    for k, x in enumerate((10.0, 20.0, 30.0)):
        box = cube_mesh(stage, f"/World/Box_{k}")
        UsdGeom.Xformable(box).AddTranslateOp().Set(Gf.Vec3d(x, 0, 0))
    UsdGeom.Gprim(stage.GetPrimAtPath("/World/Box_2")).CreateDisplayColorAttr([Gf.Vec3f(1, 0, 0)])
    doc = scene_buffers(stage).to_json_dict()
    merged = [m for m in doc["meshes"] if m.get("merged")]
    assert len(merged) == 2 and all(m["instances"] == [{"path": "", "matrix": list(np.eye(4).reshape(-1))}]
                                    for m in merged)  # fmt: skip
    by_path = {p["path"]: (m, p) for m in merged for p in m["parts"]}
    assert set(by_path) == {"/World/Box_0", "/World/Box_1", "/World/Box_2"}
    for k, x in enumerate((10.0, 20.0, 30.0)):
        m, p = by_path[f"/World/Box_{k}"]
        pos = _corners(m, "positions")[p["start"] * 3 : (p["start"] + p["count"]) * 3]
        assert p["count"] == 12 and np.allclose(pos.mean(axis=0), [x, 0, 0])  # baked where the box stands
        normals = _corners(m, "normals")[p["start"] * 3 : (p["start"] + p["count"]) * 3]
        assert np.allclose(np.linalg.norm(normals, axis=1), 1.0)
    assert by_path["/World/Box_2"][1]["color"] == [1.0, 0.0, 0.0]
    assert by_path["/World/Box_0"][0] is by_path["/World/Box_1"][0]  # same look, same mesh
    seats = [m for m in doc["meshes"] if any(i["path"].endswith("/Seat") for i in m["instances"])]
    assert len(seats) == 1 and not seats[0].get("merged")  # drawn twice: instanced, not merged
    assert doc["prims"] == 4 + 3 and doc["triangles"] == 7 * 12


def test_merged_meshes_stay_under_the_triangle_budget() -> None:
    tris = MERGE_TRIANGLES // 2 + 1
    single = [SceneMesh(np.zeros((tris * 3, 3), np.float32), None, [], [(f"/M{k}", list(np.eye(4).reshape(-1)))])
              for k in range(3)]  # fmt: skip
    for m in single:
        m.parts.append(ScenePart("", 0, tris, PartLook()))
    out = merge_singles(single)
    assert len(out) == 3 and all(m.merged and len(m.positions) // 3 == tris for m in out)


def test_corners_are_shared_where_position_and_normal_agree() -> None:
    """The page receives each distinct corner once and three indices a triangle: the same triangles back."""
    rng = np.random.default_rng(0)
    points = rng.normal(size=(5, 3)).astype(np.float32)
    tris = np.array([[0, 1, 2], [0, 2, 3], [0, 3, 4]])
    mesh = SceneMesh(points[tris].reshape(-1, 3), None, [ScenePart("", 0, 3, PartLook())], [("/M", [0.0] * 16)])
    doc = mesh.to_json_dict()
    assert len(_floats(doc["positions"])) == 5 and np.array_equal(_corners(doc, "positions"), mesh.positions)
    smooth = SceneMesh(mesh.positions, np.repeat(points, 1, 0)[tris].reshape(-1, 3), mesh.parts, mesh.instances)
    assert np.array_equal(_corners(smooth.to_json_dict(), "normals"), smooth.normals)


def test_merged_gprims_face_out_under_rotation_scale_and_mirror(tmp_path: Path) -> None:
    """Baked into world space, a turned, stretched or mirrored box still faces out: each corner's normal points
    away from the box's centre and agrees with its triangle's winding (what the page draws as the front); a box
    scaled flat on one axis is drawn too, not an error."""
    stage = Usd.Stage.CreateNew(str(tmp_path / "turned.usda"))
    ops = {
        "Turned": lambda x: x.AddRotateXYZOp().Set(Gf.Vec3f(30, 45, 60)),
        "Stretched": lambda x: x.AddScaleOp().Set(Gf.Vec3f(3, 1, 0.5)),
        "Mirrored": lambda x: x.AddScaleOp().Set(Gf.Vec3f(-1, 1, 1)),
        "Flat": lambda x: x.AddScaleOp().Set(Gf.Vec3f(1, 1, 0)),
    }
    for k, (name, op) in enumerate(ops.items()):
        box = cube_mesh(stage, f"/World/{name}")
        UsdGeom.Xformable(box).AddTranslateOp().Set(Gf.Vec3d(4 * k, 0, 0))
        op(UsdGeom.Xformable(box))
    doc = scene_buffers(stage).to_json_dict()
    [mesh] = doc["meshes"]
    pos, nrm = _corners(mesh, "positions"), _corners(mesh, "normals")
    for p in mesh["parts"]:
        rows = slice(p["start"] * 3, (p["start"] + p["count"]) * 3)
        corners, normals = pos[rows].astype(np.float64), nrm[rows].astype(np.float64)
        if p["path"] == "/World/Flat":
            assert np.isfinite(corners).all() and np.isfinite(normals).all()
            continue
        centre = corners.mean(axis=0)
        assert (np.einsum("ij,ij->i", normals, corners - centre) > 0).all(), p["path"]  # away from the centre
        tri = corners.reshape(-1, 3, 3)
        wound = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
        assert (np.einsum("ij,ij->i", wound, normals.reshape(-1, 3, 3).mean(axis=1)) > 0).all(), p["path"]
