"""Differentiable material-ball renderer (torch, batched): parameters -> images of a lit sphere.

Used for training (the image-embedding and similarity losses), evaluation (render-space error) and
swatch sheets. It is a real-time-style shading model, not a path tracer; each term is a standard
approximation chosen so that every one of the 8 learned values changes the picture:

* geometry: a unit sphere seen orthographically, over a checkerboard backdrop (so transmission shows);
* lighting: a sky gradient (ambient + prefiltered reflections), a spherical-Gaussian softbox, and a
  directional key and rim light - or, with ``studio=True`` (swatch sheets, the HTML report), a studio: a dark
  room with a large softbox, a strip light, a sharp horizon and a checkered floor, mirrored by smooth metals
  (training and evaluation keep the sky: the shipped models were trained under it);
* specular: GGX microfacet distribution, anisotropic (``specular_roughness_anisotropy`` stretches the
  highlight along the sphere's latitude, OpenPBR's alpha_t/alpha_b mapping), height-correlated Smith
  masking, Schlick Fresnel with F0 from ``specular_ior`` scaled by ``specular_weight`` for dielectrics and
  ``base_color`` for conductors (``base_metalness`` blends the two); environment reflections use Karis'
  analytic split-sum DFG and a roughness-widened spherical Gaussian;
* diffuse: Lambert, wrapped and saturated by ``subsurface_weight`` (light bleeding past the terminator);
* coat: a second GGX lobe (F0 0.04, ``coat_roughness``) over the base, weighted by ``coat_weight``,
  which also darkens and saturates the base as a clear coat does;
* fuzz: a grazing-angle sheen layer (``fuzz_weight``) that brightens the silhouette and dims the base;
* transmission: the backdrop seen through the ball, refracted by ``specular_ior``, tinted by
  ``base_color`` and blurred by roughness.

With ``lobes`` (a ``(B, 19)`` tensor in :data:`LOBE_ORDER`, :func:`lobes_tensor`; swatches and previews pass it,
training does not), the ball also shows the OpenPBR lobes: transmission through ``transmission_color``, scatter
in ``subsurface_color``, a coat tinted by ``coat_color``, fuzz in ``fuzz_color``, thin-film interference (a
two-beam approximation: the film's round-trip phase per RGB wavelength 650/550/450 nm), and emission
(``emission_luminance`` in units of 100-nit SDR white, added before the tone curve).

Input: a ``(B, 11)`` tensor in :data:`PARAM_ORDER` (the 8 learned values, then RGB, transmission, IOR).
Output: ``(B, 3, H, W)`` display-referred (sRGB-encoded) values in [0, 1].
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import numpy as np
import torch

from ..core.params import LEARNED_FIELDS, MaterialParams

__all__ = ["LOBE_ORDER", "PARAM_ORDER", "lobes_tensor", "params_tensor", "render", "render_params", "sphere_geometry"]

#: Column order of the renderer's parameter tensor.
PARAM_ORDER: tuple[str, ...] = LEARNED_FIELDS + ("base_r", "base_g", "base_b", "transmission_weight", "specular_ior")

#: Column order of the optional lobe tensor.
LOBE_ORDER: tuple[str, ...] = (
    *(f"transmission_{c}" for c in "rgb"),
    *(f"subsurface_{c}" for c in "rgb"),
    *(f"coat_{c}" for c in "rgb"),
    *(f"fuzz_{c}" for c in "rgb"),
    *(f"emission_{c}" for c in "rgb"),  # emission_color x emission_luminance / 100 nits
    "thin_film_weight",
    "thin_film_thickness",
    "thin_film_ior",
    "fuzz_roughness",
)
_WHITE_NITS = 100.0
_WAVELENGTHS_UM = (0.65, 0.55, 0.45)

_KEY = (-0.45, 0.55, 0.70)  # upper left, in front
_RIM = (0.75, 0.25, -0.60)  # behind right
_SOFTBOX = (0.35, 0.80, 0.50)
_KEY_I, _RIM_I, _BOX_I, _BOX_SHARP = 2.2, 1.2, 3.0, 60.0


def params_tensor(params: Sequence[MaterialParams]) -> torch.Tensor:
    """Stack canonical parameters into the renderer's ``(B, 11)`` layout."""
    rows = []
    for p in params:
        d = p.to_dict()
        rows.append(
            [d[f] for f in LEARNED_FIELDS] + list(d["base_color"]) + [d["transmission_weight"], d["specular_ior"]]
        )
    return torch.tensor(rows, dtype=torch.float32)


def lobes_tensor(params: Sequence[MaterialParams]) -> torch.Tensor:
    """The lobes of canonical parameters in :data:`LOBE_ORDER` (colours resolved against ``base_color``)."""
    rows = []
    for p in params:
        glow = p.emission_luminance / _WHITE_NITS
        rows.append(
            [
                *p.resolved_transmission_color,
                *p.resolved_subsurface_color,
                *p.coat_color,
                *p.resolved_fuzz_color,
                *(c * glow for c in p.emission_color),
                p.thin_film_weight,
                p.thin_film_thickness,
                p.thin_film_ior,
                p.fuzz_roughness,
            ]
        )
    return torch.tensor(rows, dtype=torch.float32)


def _unit(v: Sequence[float]) -> torch.Tensor:
    t = torch.tensor(v, dtype=torch.float32)
    return t / t.norm()


@lru_cache(maxsize=8)
def sphere_geometry(h: int, w: int) -> dict[str, Any]:
    """Per-pixel sphere geometry for an ``h x w`` frame (cached)."""
    ys, xs = np.meshgrid(
        np.linspace(1, -1, h, dtype=np.float32), np.linspace(-1, 1, w, dtype=np.float32), indexing="ij"
    )
    xs = xs * (w / h) if w > h else xs
    ys = ys * (h / w) if h > w else ys
    r2 = (xs / 0.92) ** 2 + (ys / 0.92) ** 2
    inside = r2 < 1.0
    idx = torch.from_numpy(np.flatnonzero(inside.ravel()))
    x = torch.from_numpy(xs.ravel()[inside.ravel()] / 0.92)
    y = torch.from_numpy(ys.ravel()[inside.ravel()] / 0.92)
    z = torch.sqrt(torch.clamp(1.0 - x * x - y * y, min=1e-6))
    n = torch.stack([x, y, z], -1)  # (P, 3)
    # Tangent along latitude circles (brushed around the vertical axis), bitangent completes the frame.
    t = torch.stack([z, torch.zeros_like(z), -x], -1)
    t = t / torch.clamp(t.norm(dim=-1, keepdim=True), min=1e-6)
    b = torch.cross(n, t, dim=-1)
    u = torch.from_numpy(xs.ravel().copy())
    v = torch.from_numpy(ys.ravel().copy())
    return {"idx": idx, "n": n, "t": t, "b": b, "x_all": u, "y_all": v, "x": x, "y": y}


def _checker(u: torch.Tensor, v: torch.Tensor, freq: float = 3.0) -> torch.Tensor:
    """A smooth (differentiable) checkerboard in [0.2, 0.8]."""
    s = torch.sin(math.pi * freq * u) * torch.sin(math.pi * freq * v)
    return 0.5 + 0.3 * torch.tanh(8.0 * s)


def _sky(dir_y: torch.Tensor) -> torch.Tensor:
    """Radiance of the sky gradient for a direction's up component, RGB on the last axis."""
    up = torch.clamp(dir_y, -1.0, 1.0)[..., None]
    zenith = torch.tensor([1.0, 1.02, 1.1])
    horizon = torch.tensor([0.42, 0.40, 0.38])
    ground = torch.tensor([0.05, 0.045, 0.04])
    a = torch.clamp(up, 0, 1)
    g = torch.clamp(-up, 0, 1)
    return horizon + (zenith - horizon) * a + (ground - horizon) * torch.sqrt(g + 1e-6)


#: The studio: a dark room, a large softbox above left, a strip light at the right, a horizon and a checkered floor.
_STUDIO_ROOM, _STUDIO_FLOOR = 0.05, (0.015, 0.10)
_STRIP = (0.95, 0.10, -0.30)
_STRIP_I, _STRIP_SHARP = 2.5, 18.0
_STUDIO_BOX_I, _STUDIO_BOX_SHARP = 5.0, 9.0


def _studio(d: torch.Tensor) -> torch.Tensor:
    """Studio radiance seen along unit directions ``d`` (..., 3), RGB on the last axis: what a mirror shows."""
    up = d[..., 1:2]
    box = _STUDIO_BOX_I * torch.exp(_STUDIO_BOX_SHARP * ((d * _unit(_SOFTBOX)).sum(-1, keepdim=True) - 1.0))
    strip_dir = _unit(_STRIP)
    # a tall strip: sharp across (horizontal), soft along its height
    across = (d[..., [0, 2]] * strip_dir[[0, 2]] / strip_dir[[0, 2]].norm()).sum(-1, keepdim=True)
    strip = _STRIP_I * torch.exp(_STRIP_SHARP * (across - 1.0)) * torch.exp(-4.0 * (up - 0.2) ** 2)
    below = torch.clamp(-up, min=1e-3)
    fu, fv = d[..., 0:1] / below, d[..., 2:3] / below  # where the ray meets the floor (one unit down)
    lo, hi = _STUDIO_FLOOR
    fade = torch.clamp(4.0 * below, 0, 1)  # the tiles blend to grey towards the horizon (no aliasing there)
    tiles = lo + (hi - lo) * (0.5 + 0.5 * fade * torch.tanh(6.0 * torch.sin(2.0 * fu) * torch.sin(2.0 * fv)))
    floor = torch.sigmoid(-40.0 * up)  # the horizon: a sharp edge between room and floor
    room = _STUDIO_ROOM + 0.04 * torch.clamp(up, 0, 1)
    radiance = room * (1 - floor) + tiles * floor + box + strip
    return radiance.expand(*radiance.shape[:-1], 3)


def _studio_irradiance(n: torch.Tensor) -> torch.Tensor:
    """The studio as a rough surface (or a diffuse one) facing ``n`` sees it: broad lobes of the same lights."""
    box = 0.9 * torch.clamp((n * _unit(_SOFTBOX)).sum(-1, keepdim=True), min=0.0) ** 1.5
    strip = 0.35 * torch.clamp((n * _unit(_STRIP)).sum(-1, keepdim=True), min=0.0)
    room = 0.06 + 0.02 * torch.clamp(-n[..., 1:2], 0, 1)
    return (room + box + strip).expand(*n.shape[:-1], 3)


def _env_dfg(f0: torch.Tensor, rough: torch.Tensor, nv: torch.Tensor) -> torch.Tensor:
    """Karis' analytic fit of the split-sum environment BRDF: F0 * A + B."""
    c0 = torch.tensor([-1.0, -0.0275, -0.572, 0.022])
    c1 = torch.tensor([1.0, 0.0425, 1.04, -0.04])
    r = rough[..., None] * c0 + c1
    a004 = torch.minimum(r[..., 0] * r[..., 0], torch.exp2(-9.28 * nv)) * r[..., 0] + r[..., 1]
    a = a004 * -1.04 + r[..., 2]
    b = a004 * 1.04 + r[..., 3]
    return f0 * a[..., None] + b[..., None]


def _ggx_aniso(
    nh: torch.Tensor, th: torch.Tensor, bh: torch.Tensor, at: torch.Tensor, ab: torch.Tensor
) -> torch.Tensor:
    d = (th / at) ** 2 + (bh / ab) ** 2 + nh**2
    return 1.0 / (math.pi * at * ab * d * d)


def _smith_vis(nl: torch.Tensor, nv: torch.Tensor, a: torch.Tensor) -> torch.Tensor:
    """Height-correlated Smith visibility G2 / (4 NL NV) for GGX."""
    a2 = a * a
    gv = nl * torch.sqrt(nv * nv * (1 - a2) + a2)
    gl = nv * torch.sqrt(nl * nl * (1 - a2) + a2)
    return 0.5 / torch.clamp(gv + gl, min=1e-5)


def _lobe(
    nl: torch.Tensor,
    nv: torch.Tensor,
    nh: torch.Tensor,
    th: torch.Tensor,
    bh: torch.Tensor,
    at: torch.Tensor,
    ab: torch.Tensor,
) -> torch.Tensor:
    return _ggx_aniso(nh, th, bh, at, ab) * _smith_vis(nl, nv, torch.sqrt(at * ab)) * nl


def _sg_reflect(r: torch.Tensor, alpha: torch.Tensor) -> torch.Tensor:
    """The softbox (a spherical Gaussian) convolved with a GGX lobe of roughness alpha, seen along r."""
    d = _unit(_SOFTBOX)
    lam_b = 2.0 / torch.clamp(alpha * alpha, min=1e-4)
    lam = _BOX_SHARP * lam_b / (_BOX_SHARP + lam_b)
    return _BOX_I * (lam / _BOX_SHARP) * torch.exp(lam * ((r * d).sum(-1) - 1.0))


@dataclass(frozen=True)
class _Ball:
    """One batch's shading inputs: the sphere's pixels (normals, tangent frame), the parameters as columns, and
    what every term shares (view, reflection vector, F0). Built by :func:`_ball` in one fixed order: the
    gradients of :func:`render` are those of that order, bit for bit (autograd sums shared terms as it meets
    them)."""

    g: dict[str, Any]
    lobes: torch.Tensor | None
    studio: bool
    metal: torch.Tensor
    rough: torch.Tensor
    spec_w: torch.Tensor
    aniso: torch.Tensor
    coat: torch.Tensor
    coat_r: torch.Tensor
    fuzz: torch.Tensor
    sss: torch.Tensor
    base: torch.Tensor  # (B, 1, 3)
    trans: torch.Tensor
    ior: torch.Tensor
    nv: torch.Tensor  # (1, P)
    refl: torch.Tensor  # (P, 3)
    f0: torch.Tensor  # (B, 1, 3)

    @property
    def n(self) -> torch.Tensor:
        return self.g["n"]

    @property
    def bsz(self) -> int:
        return int(self.metal.shape[0])

    def sky(self) -> tuple[torch.Tensor, torch.Tensor]:
        """The environment as seen by the normal (irradiance-like ambient) and by the reflection, ``(1, P, 3)``."""
        if self.studio:
            return _studio_irradiance(self.n)[None], _studio(self.refl)[None]
        return _sky(self.n[:, 1])[None], _sky(self.refl[:, 1])[None]


def _ball(p: torch.Tensor, h: int, w: int, lobes: torch.Tensor | None, studio: bool) -> _Ball:
    g = sphere_geometry(h, w)
    n = g["n"]
    metal, rough, spec_w, aniso, coat, coat_r, fuzz, sss = (p[:, i : i + 1] for i in range(8))
    base = p[:, None, 8:11]
    trans = p[:, 11:12]
    ior = p[:, 12:13]
    nv = torch.clamp(n[:, 2], min=1e-4)[None]
    refl = 2.0 * n[:, 2:3] * n - _VIEW
    # Fresnel at normal incidence: dielectric from IOR (scaled by specular_weight), conductor from base colour.
    f0_d = ((ior - 1.0) / (ior + 1.0)) ** 2 * spec_w  # (B, 1)
    f0 = f0_d[..., None] * (1 - metal[..., None]) + base * metal[..., None]
    return _Ball(g, lobes, studio, metal, rough, spec_w, aniso, coat, coat_r, fuzz, sss, base, trans, ior, nv, refl, f0)


_VIEW = torch.tensor([0.0, 0.0, 1.0])


def _punctual(b: _Ball, light: Sequence[float], intensity: float, at_: torch.Tensor, ab_: torch.Tensor) -> torch.Tensor:
    n, tan, bit = b.g["n"], b.g["t"], b.g["b"]
    lv = _unit(light)
    hv = (lv + _VIEW) / (lv + _VIEW).norm()
    nl = torch.clamp((n * lv).sum(-1), min=0.0)[None]
    nh = torch.clamp((n * hv).sum(-1), min=0.0)[None]
    th = (tan * hv).sum(-1)[None]
    bh = (bit * hv).sum(-1)[None]
    return intensity * _lobe(nl, b.nv, nh, th, bh, at_, ab_)


def _specular(b: _Ball, sky_n: torch.Tensor, sky_r: torch.Tensor) -> torch.Tensor:
    """The base layer's reflection: environment (split-sum DFG) plus the key and rim highlights."""
    rough, aniso, metal, bsz, n, f0 = b.rough, b.aniso, b.metal, b.bsz, b.n, b.f0
    alpha = torch.clamp(rough * rough, min=2e-3)  # (B, 1)
    at = alpha * torch.sqrt(2.0 / (1.0 + (1.0 - aniso) ** 2))
    ab = torch.clamp((1.0 - aniso) * at, min=2e-3)
    at = torch.clamp(at, min=2e-3)
    spec_w_dfg = b.spec_w[..., None] * (1 - metal[..., None]) + metal[..., None]
    env_dfg = _env_dfg(f0, rough.expand(bsz, n.shape[0]), b.nv) * spec_w_dfg  # (B, P, 3)
    blur = torch.clamp(rough, 0, 1)[..., None]  # rough reflections see the average sky
    box_r = 0.0 if b.studio else _sg_reflect(b.refl[None], alpha)[..., None]  # (the studio's softbox is in sky_r)
    env_spec = env_dfg * (sky_r * (1 - blur) + sky_n * blur + box_r)
    key_l = _unit(_KEY)
    spec_lobe = _punctual(b, _KEY, _KEY_I, at, ab) + _punctual(b, _RIM, _RIM_I, at, ab)  # (B, P)
    vh_key = (key_l + _VIEW) / (key_l + _VIEW).norm()
    f_key = f0 + (1 - f0) * (1 - float((vh_key * _VIEW).sum())) ** 5 * spec_w_dfg
    return env_spec + spec_lobe[..., None] * f_key


def _key_cosine(b: _Ball) -> torch.Tensor:
    return (b.n * _unit(_KEY)).sum(-1)[None]  # (1, P)


def _diffuse(b: _Ball, sky_n: torch.Tensor) -> torch.Tensor:
    """Lambert, with subsurface wrapping light past the terminator and saturating the albedo."""
    metal, sss, trans, base = b.metal, b.sss, b.trans, b.base
    wrap = 0.6 * sss
    nl_wrap = torch.clamp((_key_cosine(b) + wrap) / (1 + wrap), min=0.0)
    scatter = base if b.lobes is None else b.lobes[:, None, 3:6]
    albedo = base * (1 - sss[..., None]) + torch.sqrt(scatter + 1e-6) * scatter * sss[..., None] * 1.15
    irr = sky_n * (1 + 0.5 * sss[..., None]) + (_KEY_I * nl_wrap)[..., None]
    return albedo * irr / math.pi * 1.6 * (1 - metal[..., None]) * (1 - trans[..., None])


def _transmitted(b: _Ball) -> torch.Tensor:
    """The backdrop refracted through the ball, tinted and blurred by roughness."""
    metal, rough, trans, ior, g, n, f0 = b.metal, b.rough, b.trans, b.ior, b.g, b.n, b.f0
    bend = (1.0 - 1.0 / ior) * 0.9  # (B, 1)
    u = g["x"][None] * (1 - bend) - n[:, 0][None] * bend
    v = g["y"][None] * (1 - bend) - n[:, 1][None] * bend
    seen = 0.5 + (_checker(u, v) - 0.5) * (1 - rough) ** 2  # (B, P)
    f_nv = f0 + (1 - f0) * (1 - b.nv[..., None]) ** 5
    tint = torch.sqrt(b.base + 1e-6) if b.lobes is None else b.lobes[:, None, 0:3]
    return seen[..., None] * tint * (1 - f_nv) * trans[..., None] * (1 - metal[..., None])


def _thin_film(b: _Ball, specular: torch.Tensor, lobes: torch.Tensor) -> torch.Tensor:
    """Two-beam interference of the film's round trip, per RGB wavelength, on the specular reflection."""
    nv = b.nv
    film_w, film_d, film_n = lobes[:, 15:16], lobes[:, 16:17], lobes[:, 17:18]
    cos_t = torch.sqrt(torch.clamp(1 - (1 - nv**2) / film_n**2, min=1e-4))  # (B, P)
    lam = torch.tensor(_WAVELENGTHS_UM)
    phase = 4 * math.pi * (film_n * film_d * cos_t)[..., None] / lam  # (B, P, 3)
    fringe = 1.0 + 0.9 * torch.cos(phase + math.pi)  # 0.1 ... 1.9 around the bare reflectance
    return specular * (1 - film_w[..., None] + film_w[..., None] * fringe * 1.6)


def _base_layer(b: _Ball, sky_n: torch.Tensor, sky_r: torch.Tensor) -> torch.Tensor:
    """Diffuse + specular (+ thin film) + transmission under a fuzz sheen at grazing angles (terms made in this
    order: see :class:`_Ball`)."""
    specular = _specular(b, sky_n, sky_r)
    diffuse = _diffuse(b, sky_n)
    transmitted = _transmitted(b)
    fuzz = b.fuzz
    grazing = (1 - b.nv) ** 2.5
    sheen = fuzz * (0.25 + 1.1 * grazing) * (0.6 + 0.4 * torch.clamp(_key_cosine(b), min=0.0))  # (B, P)
    sheen_rgb = 0.8 if b.lobes is None else b.lobes[:, None, 9:12]
    if b.lobes is not None:
        specular = _thin_film(b, specular, b.lobes)
    return (diffuse + specular + transmitted) * (1 - 0.45 * fuzz[..., None]) + sheen[..., None] * sheen_rgb


def _coated(b: _Ball, base_rgb: torch.Tensor, sky_n: torch.Tensor, sky_r: torch.Tensor) -> torch.Tensor:
    """Clear lacquer: darkens/saturates the base and adds its own highlight; then emission."""
    coat, coat_r, nv, bsz = b.coat, b.coat_r, b.nv, b.bsz
    coat_alpha = torch.clamp(coat_r * coat_r, min=2e-3)
    coat_dfg = _env_dfg(torch.full_like(b.f0, 0.04), coat_r.expand(bsz, b.n.shape[0]), nv)
    coat_box = 0.0 if b.studio else _sg_reflect(b.refl[None], coat_alpha)[..., None]
    coat_env = coat_dfg * (sky_r * (1 - coat_r[..., None]) + sky_n * coat_r[..., None] + coat_box)
    coat_spec = coat_env + (_punctual(b, _KEY, _KEY_I, coat_alpha, coat_alpha) * 0.05)[..., None]
    under = base_rgb * (1 - 0.04 - 0.3 * (1 - nv[..., None]) ** 3) * (base_rgb / (base_rgb + 0.35) + 0.45)
    if b.lobes is not None:
        under = under * b.lobes[:, None, 6:9]  # the coat tints what lies below it
    hdr = base_rgb * (1 - coat[..., None]) + (under + coat_spec) * coat[..., None]
    if b.lobes is not None:
        hdr = hdr + b.lobes[:, None, 12:15]  # emission, in SDR-white units
    return hdr


def render(
    p: torch.Tensor, size: int | tuple[int, int] = 64, lobes: torch.Tensor | None = None, studio: bool = False
) -> torch.Tensor:
    """Render a batch of material balls.

    Args:
        p: ``(B, 11)`` parameters in :data:`PARAM_ORDER` (learned values in [0, 1], IOR in [1, 3]).
        size: image side, or ``(height, width)``.
        lobes: optional ``(B, 19)`` lobe values in :data:`LOBE_ORDER` (module doc); None renders as before.
        studio: light the ball in the studio (:func:`_studio`: softbox, strip light, horizon, checkered floor)
            instead of the sky gradient - metals show their colour and dark reflections; swatches use it,
            training keeps the sky (the shipped models were trained under it).

    Returns:
        ``(B, 3, H, W)`` sRGB-encoded images in [0, 1], differentiable with respect to ``p``.
    """
    h, w = (size, size) if isinstance(size, int) else size
    b = _ball(p, h, w, lobes, studio)
    sky_n, sky_r = b.sky()
    hdr = _coated(b, _base_layer(b, sky_n, sky_r), sky_n, sky_r)
    ldr = 1.0 - torch.exp(-1.1 * torch.clamp(hdr, min=0.0))  # soft tone curve
    srgb = torch.clamp(ldr, 1e-6, 1.0) ** (1 / 2.2)
    g, bsz = b.g, b.bsz
    bg = _checker(g["x_all"], g["y_all"]) * 0.55 + 0.1
    img = bg.expand(bsz, 3, h * w).clone()
    img[:, :, g["idx"]] = srgb.transpose(1, 2)
    return img.reshape(bsz, 3, h, w)


def render_params(params: Sequence[MaterialParams], size: int = 128, studio: bool = True) -> np.ndarray:
    """Render canonical parameters to ``(B, H, W, 3)`` uint8 images (no gradients; in the studio by default)."""
    with torch.no_grad():
        img = render(params_tensor(params), size, lobes_tensor(params), studio=studio)
    return (img.permute(0, 2, 3, 1).numpy() * 255.0 + 0.5).astype(np.uint8)
