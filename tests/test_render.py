"""The differentiable material-ball renderer: every learned value changes the picture, gradients flow."""

from __future__ import annotations

import pytest

torch = pytest.importorskip("torch")

from usd_text2mat.params import LEARNED_FIELDS, MaterialParams  # noqa: E402
from usd_text2mat.render import PARAM_ORDER, params_tensor, render, render_params  # noqa: E402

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
