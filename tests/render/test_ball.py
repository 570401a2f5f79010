"""The differentiable material-ball renderer: every learned value changes the picture, gradients flow."""

from __future__ import annotations

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from usd_text2mat.core.params import LEARNED_FIELDS, MaterialParams  # noqa: E402
from usd_text2mat.render.ball import PARAM_ORDER, lobes_tensor, params_tensor, render, render_params  # noqa: E402

#: For each learned value: a base material in which that value matters (e.g. anisotropy needs a glossy
#: metal, coat roughness needs a coat), and the two settings compared.
CASES = {
    "base_metalness": (MaterialParams(specular_roughness=0.3, base_color=(0.9, 0.6, 0.5)), 0.0, 1.0),
    "specular_roughness": (MaterialParams(base_metalness=1.0, base_color=(0.9, 0.9, 0.9)), 0.05, 0.8),
    "specular_weight": (MaterialParams(specular_roughness=0.2, base_color=(0.1, 0.1, 0.1)), 0.0, 1.0),
    "specular_roughness_anisotropy": (
        MaterialParams(base_metalness=1.0, specular_roughness=0.4, base_color=(0.9, 0.9, 0.9)),
        0.0,
        0.9,
    ),
    "coat_weight": (MaterialParams(specular_roughness=0.8, base_color=(0.5, 0.05, 0.05)), 0.0, 1.0),
    "coat_roughness": (
        MaterialParams(coat_weight=1.0, specular_roughness=0.8, base_color=(0.5, 0.05, 0.05)),
        0.02,
        0.8,
    ),
    "fuzz_weight": (MaterialParams(specular_roughness=0.9, base_color=(0.4, 0.1, 0.1)), 0.0, 1.0),
    "subsurface_weight": (MaterialParams(specular_roughness=0.6, base_color=(0.9, 0.7, 0.5)), 0.0, 1.0),
}
#: Mean absolute sRGB difference over the frame that counts as visible (about 2/255 on average, i.e. far
#: more in the pixels the value affects).
VISIBLE = 0.008


def test_output_shape_and_range() -> None:
    img = render(params_tensor([MaterialParams(), MaterialParams(base_metalness=1.0)]), (48, 64))
    assert img.shape == (2, 3, 48, 64)
    assert float(img.min()) >= 0.0 and float(img.max()) <= 1.0
    assert len(PARAM_ORDER) == 13 and PARAM_ORDER[:8] == LEARNED_FIELDS


@pytest.mark.parametrize("field", LEARNED_FIELDS)
def test_each_learned_value_changes_the_image(field: str) -> None:
    base, lo, hi = CASES[field]
    imgs = render(params_tensor([base.with_(**{field: lo}), base.with_(**{field: hi})]), 64)
    diff = float((imgs[0] - imgs[1]).abs().mean())
    assert diff > VISIBLE, f"{field}: {lo} -> {hi} changed the image by only {diff:.4f}"


def test_gradients_reach_every_parameter() -> None:
    p = params_tensor([MaterialParams(base_metalness=0.5, specular_roughness=0.4, coat_weight=0.5, coat_roughness=0.3,
                                      fuzz_weight=0.5, subsurface_weight=0.5, specular_roughness_anisotropy=0.5,
                                      transmission_weight=0.5)])  # fmt: skip
    p.requires_grad_(True)
    render(p, 32).mean().backward()
    assert p.grad is not None
    zero = [name for name, g in zip(PARAM_ORDER, p.grad[0].tolist(), strict=True) if abs(g) < 1e-7]
    assert not zero, f"no gradient for {zero}"


def test_transmission_shows_the_backdrop_and_metal_differs_from_matte() -> None:
    opaque, glass = render_params(
        [MaterialParams(), MaterialParams(transmission_weight=1.0, specular_roughness=0.0)], 64
    )

    def edges(img):  # type: ignore[no-untyped-def]
        c = img[20:44, 20:44].astype(float)
        return float(abs(c[:, 1:] - c[:, :-1]).mean())

    assert edges(glass) > 2 * edges(opaque)  # the checkerboard's edges are seen through the glass
    metal, matte = render_params(
        [MaterialParams(base_metalness=1.0, specular_roughness=0.05), MaterialParams(specular_roughness=0.9)], 64
    )
    assert metal.max() - metal.min() > matte.max() - matte.min()  # a sharp highlight vs a soft shading ramp


def test_without_lobes_the_training_render_is_unchanged() -> None:
    """Training renders (no lobes tensor) and swatches of a look whose lobes are at their defaults and whose
    tints follow the base colour agree away from the two places the lobe path differs by design (the
    transmission tint and the sheen colour), so what the model trained on is what swatches show."""
    p = [MaterialParams(base_color=(0.6, 0.3, 0.2), specular_roughness=0.4, coat_weight=0.5)]
    a = render(params_tensor(p), 48)
    b = render(params_tensor(p), 48, lobes_tensor(p))
    assert torch.allclose(a, b, atol=1e-6)


@pytest.mark.parametrize(
    ("name", "base", "changed"),
    [
        ("transmission_color", MaterialParams(transmission_weight=1.0, base_color=(0.9, 0.9, 0.9)),
         {"transmission_color": (0.9, 0.45, 0.05)}),
        ("subsurface_color", MaterialParams(subsurface_weight=1.0, base_color=(0.8, 0.8, 0.8)),
         {"subsurface_color": (0.8, 0.3, 0.2)}),
        ("coat_color", MaterialParams(coat_weight=1.0, base_metalness=1.0, base_color=(0.9, 0.9, 0.9)),
         {"coat_color": (0.8, 0.05, 0.05)}),
        ("fuzz_color", MaterialParams(fuzz_weight=1.0, base_color=(0.3, 0.3, 0.3)), {"fuzz_color": (0.9, 0.2, 0.6)}),
        ("thin_film", MaterialParams(specular_roughness=0.05, base_color=(0.03, 0.03, 0.03)),
         {"thin_film_weight": 1.0, "thin_film_thickness": 0.4}),
        ("emission", MaterialParams(base_color=(0.05, 0.05, 0.05)),
         {"emission_luminance": 300.0, "emission_color": (1.0, 0.2, 0.02)}),
    ],
)  # fmt: skip
def test_each_lobe_changes_the_swatch(name: str, base: MaterialParams, changed: dict[str, object]) -> None:
    a, b = render_params([base, base.with_(**changed)], 48).astype(float) / 255.0
    assert abs(a - b).mean() > VISIBLE, name


def test_emission_glows_in_its_colour_and_tint_colours_the_glass() -> None:
    dark = MaterialParams(base_color=(0.05, 0.05, 0.05), specular_roughness=0.8)
    ember = dark.with_(emission_luminance=400.0, emission_color=(1.0, 0.1, 0.0))
    a, b = render_params([dark, ember], 48).astype(float)
    centre = (slice(20, 28), slice(20, 28))
    assert b[centre][..., 0].mean() > a[centre][..., 0].mean() + 60  # red rises
    assert b[centre][..., 0].mean() > b[centre][..., 2].mean() + 60  # in its own colour
    amber = MaterialParams(transmission_weight=1.0, specular_roughness=0.0, transmission_color=(0.9, 0.5, 0.05))
    img = render_params([amber], 48)[0].astype(float)
    assert img[centre][..., 0].mean() > img[centre][..., 2].mean() + 40  # seen through amber, the backdrop is amber


def test_the_studio_is_mirrored_by_a_smooth_metal_and_not_by_a_matte_ball() -> None:
    """Issue 24: under the studio light a chrome ball mirrors the horizon and the checkered floor (strong
    contrast in its lower half), a matte white ball shows none of it, and gold keeps its hue."""
    chrome = MaterialParams(base_metalness=1.0, specular_roughness=0.03, base_color=(0.9, 0.9, 0.9))
    matte = MaterialParams(base_metalness=0.0, specular_roughness=0.9, base_color=(0.9, 0.9, 0.9))
    gold = MaterialParams(base_metalness=1.0, specular_roughness=0.15, base_color=(1.0, 0.77, 0.34))
    imgs = render_params([chrome, matte, gold], 96, studio=True).astype(float)
    lower = imgs[:, 50:70, 30:66].mean(-1)  # inside the ball, where it mirrors the horizon and the floor
    detail = [float(np.abs(np.diff(x, n=2, axis=1)).mean() + np.abs(np.diff(x, n=2, axis=0)).mean()) for x in lower]
    assert detail[0] > 4 * detail[1] and detail[0] > 2  # the floor's tiles and edges, mirrored; a matte ball is smooth
    r, g, b = imgs[2, 20:50, 20:76].reshape(-1, 3).mean(0)
    assert r > g > b  # gold stays gold
    sky = render_params([chrome], 96, studio=False)
    assert not np.array_equal(sky[0], imgs[0].astype(np.uint8))  # the training light is a different one
