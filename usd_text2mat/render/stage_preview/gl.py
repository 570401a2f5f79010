"""pyrender under headless EGL: the GL context (one at a time per process), batches uploaded as meshes, the
camera (the stage's or framed), and the key, fill and rim lights."""

from __future__ import annotations

import math
import os
import threading
from typing import Any

import numpy as np

from ...core.errors import InputError, PreviewError
from .looks import preview_roughness, texture_image
from .scene import Batch, stage_camera

GL_PACKAGES = "libegl1 libegl-mesa0 libgl1-mesa-dri"


#: One GL context at a time per process: PyOpenGL keeps the current context per thread, and the service
#: renders from worker threads.
GL_LOCK = threading.Lock()


def load_pyrender() -> Any:
    # PyOpenGL picks its platform from $PYOPENGL_PLATFORM when first imported. The CLI sets "egl" (headless);
    # a library must not change the host's environment, so API users without a display set it themselves.
    try:
        import pyrender
    except Exception as e:  # noqa: BLE001 - missing libEGL surfaces as several exception types
        raise PreviewError(
            f"pyrender/OpenGL could not load ({e}); install the Debian packages {GL_PACKAGES}{_platform_hint()}"
        ) from e
    return pyrender


def _platform_hint() -> str:
    if os.environ.get("PYOPENGL_PLATFORM"):
        return ""
    return "; without a display, set PYOPENGL_PLATFORM=egl before the first preview"


def offscreen_renderer(pr: Any, width: int, height: int) -> Any:
    """An EGL offscreen renderer, or a PreviewError naming the packages to install."""
    try:
        return pr.OffscreenRenderer(width, height)
    except Exception as e:  # noqa: BLE001 - EGL failures surface as several exception types
        raise PreviewError(
            f"no EGL/OpenGL context ({type(e).__name__}: {e}); install the Debian packages {GL_PACKAGES}"
            + _platform_hint()
        ) from e


def gl_available() -> tuple[bool, str]:
    """Whether an offscreen GL context can be made here, and why not."""
    try:
        pr = load_pyrender()
        r = pr.OffscreenRenderer(8, 8)
        r.delete()
        return True, ""
    except Exception as e:  # noqa: BLE001
        return False, f"no EGL/OpenGL context ({type(e).__name__}: {e}); install {GL_PACKAGES}"


def _flat_normals(pos: np.ndarray) -> np.ndarray:
    """Per-corner normals of a triangle soup (each triangle's face normal, three times)."""
    t = pos.reshape(-1, 3, 3).astype(np.float64)
    n = np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0])
    n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-12)
    return np.repeat(n, 3, axis=0).astype(np.float32)


def _gl_texture(pr: Any, b: Batch) -> Any:
    """The batch's diffuse texture as a pyrender texture (8-bit sRGB, as glTF base colour), or None."""
    if b.look.texture is None or b.uvs is None:
        return None
    path = b.look.texture[0]
    img = texture_image(path, os.path.getmtime(path)) if os.path.isfile(path) else None
    if img is None:
        return None
    rgb = img[:, :, :3] if b.look.texture[2] else _linear_to_srgb(img[:, :, :3])
    return pr.Texture(source=(rgb * 255 + 0.5).astype(np.uint8), source_channels="RGB")


def _linear_to_srgb(c: np.ndarray) -> np.ndarray:
    return np.where(c <= 0.0031308, c * 12.92, 1.055 * np.power(np.maximum(c, 0), 1 / 2.4) - 0.055)


def look_at(eye: np.ndarray, target: np.ndarray, up: np.ndarray) -> np.ndarray:
    f = target - eye
    f /= np.linalg.norm(f)
    r = np.cross(f, up)
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    m = np.eye(4)
    m[:3, 0], m[:3, 1], m[:3, 2], m[:3, 3] = r, u, -f, eye
    return m


def add_batch(pr: Any, scene: Any, b: Any, fix: np.ndarray) -> tuple[np.ndarray, np.ndarray, int]:
    """One batch as a pyrender mesh (GL instances for a prototype's instances); returns its bounds (Y-up) and the
    triangles it draws."""
    fix4 = np.eye(4)
    fix4[:3, :3] = fix
    poses = None
    if b.poses is None:
        pos = (b.positions @ fix.T).astype(np.float32)
        lo, hi = pos.min(0), pos.max(0)
    else:  # prototype-space geometry: bounds from its box at every instance
        pos = b.positions.astype(np.float32)
        poses = fix4[None] @ np.transpose(b.poses, (0, 2, 1))  # row-vector USD matrices -> GL column poses
        mn, mx = pos.min(0), pos.max(0)
        box = np.array([[x, y, z, 1.0] for x in (mn[0], mx[0]) for y in (mn[1], mx[1]) for z in (mn[2], mx[2])])
        corners = np.einsum("nij,kj->nki", poses, box)[..., :3].reshape(-1, 3)
        lo, hi = corners.min(0), corners.max(0)
    alpha = float(np.clip(b.look.alpha, 0.0, 1.0))
    image = _gl_texture(pr, b)
    mat = pr.MetallicRoughnessMaterial(
        baseColorFactor=[1.0, 1.0, 1.0, alpha] if image is not None else [*b.look.color, alpha],
        baseColorTexture=image,
        metallicFactor=float(b.look.metallic),
        roughnessFactor=preview_roughness(b.look),
        alphaMode="BLEND" if alpha < 0.999 else "OPAQUE",
        emissiveFactor=list(b.look.emissive),
        doubleSided=True,
    )
    if b.normals is None:
        nrm = _flat_normals(pos)
    else:
        nrm = (b.normals if poses is not None else b.normals @ fix.T).astype(np.float32)
    uv = None if image is None or b.uvs is None else np.c_[b.uvs[:, 0], 1.0 - b.uvs[:, 1]].astype(np.float32)
    prim_gl = pr.Primitive(positions=pos, normals=nrm, texcoord_0=uv, mode=4, material=mat, poses=poses)
    scene.add(pr.Mesh([prim_gl]))
    return lo, hi, len(pos) // 3 * (1 if poses is None else len(poses))


def place_camera(
    stage: Any, camera: str | None, fix: np.ndarray, center: np.ndarray, radius: float
) -> tuple[np.ndarray, float, str | None]:
    """(pose, vertical field of view, the camera prim used or None when framed): the stage's camera (or the one
    asked for), else a three-quarter view framing the bounds."""
    from pxr import UsdGeom

    yfov = math.radians(40)
    if camera is None:
        camera = stage_camera(stage)
    if camera == "frame":
        camera = None
    if camera:
        cam_prim = stage.GetPrimAtPath(camera)
        if not cam_prim or not cam_prim.IsA(UsdGeom.Camera):
            raise InputError(f"--camera {camera}: no UsdGeom.Camera at that path")
        gf = UsdGeom.Camera(cam_prim).GetCamera()
        m = np.asarray(gf.transform, np.float64).T
        cam_pose = np.eye(4)
        cam_pose[:3, :3], cam_pose[:3, 3] = fix @ m[:3, :3], fix @ m[:3, 3]
        return cam_pose, 2 * math.atan(gf.verticalAperture / (2 * gf.focalLength)), camera
    direction = np.array([0.55, 0.45, 0.75])
    direction /= np.linalg.norm(direction)
    dist = radius / math.sin(yfov / 2) * 0.9
    return look_at(center + direction * dist, center, np.array([0.0, 1.0, 0.0])), yfov, None


def add_lights(pr: Any, scene: Any, center: np.ndarray, radius: float) -> None:
    rig = (((0.5, 0.8, 0.6), 2.6), ((-0.7, 0.3, 0.4), 1.0), ((0.0, 0.4, -1.0), 1.3), ((0.2, 1.0, -0.1), 0.8))
    for d, intensity in rig:
        v = np.asarray(d, np.float64)
        scene.add(
            pr.DirectionalLight(color=np.ones(3), intensity=intensity),
            pose=look_at(
                center + v * radius, center, np.array([0.0, 1.0, 0.0]) if abs(v[1]) < 0.99 else np.array([0, 0, 1.0])
            ),
        )
