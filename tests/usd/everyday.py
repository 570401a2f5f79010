"""Issue 14's table of everyday prompts and what any shading reference says each must show.

Used by ``tests/usd/test_plausibility_everyday.py`` (which holds both predictors to >= 95 % with the linter
clean) and by ``bench/everyday_table.py`` (which prints the table and every miss).
"""

from __future__ import annotations

from collections.abc import Callable

from usd_text2mat.core.params import MaterialParams

Check = Callable[[MaterialParams], bool]


def lum(p: MaterialParams) -> float:
    r, g, b = p.base_color
    return 0.2126 * r + 0.7152 * g + 0.0722 * b


def scatters(p: MaterialParams) -> bool:  # skin, wax, milk, jade, marble, soap, leaves
    return p.subsurface_weight >= 0.5 and p.base_metalness < 0.5


def coated(p: MaterialParams) -> bool:  # car paint, lacquer, varnish, glaze, wet surfaces
    return p.coat_weight >= 0.5


def tinted_medium(p: MaterialParams) -> bool:  # syrups, wine, bottle glass, amber: the medium's own tint
    r, g, b = tint = p.resolved_transmission_color
    y = 0.2126 * r + 0.7152 * g + 0.0722 * b
    return p.transmission_weight >= 0.5 and max(tint) - min(tint) >= 0.1 and y >= 0.02


def neutral_bright_metal(p: MaterialParams) -> bool:
    """Bright (F0 luminance >= 0.5) and neutral: CIELAB chroma <= 8, which holds every measured grey metal
    (physicallybased.info nickel 6.8, stainless steel 3.6, aluminium 0.3) and no coloured one (copper, gold)."""
    import numpy as np

    from usd_text2mat.materials.colour import linear_to_lab

    _, a, b = linear_to_lab(np.array(p.base_color))
    return p.base_metalness >= 0.9 and lum(p) >= 0.5 and float(np.hypot(a, b)) <= 8.0


def green_patina(p: MaterialParams) -> bool:  # a rough green-blue mineral layer, not shiny brown metal
    r, g, b = p.base_color
    return p.base_metalness < 0.5 and g > r and p.specular_roughness >= 0.4


def not_black_metal(p: MaterialParams) -> bool:
    return p.base_metalness < 0.5 or lum(p) >= 0.3


def plastic(p: MaterialParams) -> bool:
    return p.base_metalness < 0.5 and p.transmission_weight < 0.5 and 0.015 <= lum(p) <= 0.95


ROWS: list[tuple[str, str, Check]] = [
    *((s, "scatters (subsurface)", scatters) for s in (
        "skin", "pale skin", "dark skin", "candle wax", "beeswax", "milk", "jade", "white marble", "soap",
        "green leaf", "cheddar cheese", "grape")),
    *((s, "coat", coated) for s in (
        "red car paint", "metallic blue car paint", "glossy car paint", "lacquered wood", "varnished oak",
        "glazed ceramic", "wet asphalt", "piano black lacquer")),
    *((s, "tinted medium", tinted_medium) for s in (
        "maple syrup", "honey", "red wine", "green bottle glass", "amber", "cola", "olive oil", "beer",
        "brown bottle glass", "ruby")),
    *((s, "neutral bright metal", neutral_bright_metal) for s in (
        "polished chrome", "stainless steel", "aluminium", "silver", "brushed steel", "nickel", "chrome")),
    *((s, "rough green patina", green_patina) for s in (
        "copper patina", "verdigris", "oxidized copper roof", "bronze patina", "weathered copper")),
    *((s, "not a black metal", not_black_metal) for s in (
        "black cast iron", "dark bronze", "gunmetal", "blackened steel", "black chrome", "dark iron")),
    *((s, "plausible plastic or paint", plastic) for s in (
        "white plastic", "black plastic", "red plastic", "blue plastic", "yellow plastic", "green plastic",
        "black rubber", "white paint", "matte black paint", "orange plastic", "pink plastic", "grey plastic")),
]  # fmt: skip
