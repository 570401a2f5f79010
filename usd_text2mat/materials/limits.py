"""Colour words and physical limits applied to every predicted look (retrieval, the learned model, and the
training targets alike), so what a predictor returns is a material, not a display colour.

* A colour word on a dielectric gives its **reflectance** (``knowledge.colors()``: the colour name mapped into
  the albedo range of real surfaces and into Pointer's gamut at build time, ``knowledge/build.py``).
* A colour word on a metal gives a **metal tint** (the colour's hue projected onto the hull of measured metals'
  F0 colours, at metal lightness: "pink gold" is a rose alloy, not a saturated pink). A colour no metal has - a
  dark one ("black cast iron", "blued steel"), a saturated one ("purple metallic paint") - tints a coat over the
  metal (``coat_color``, coat weight at least :data:`COATED`: an oxide film, a dyed anodic layer, a tinted lacquer)
  and the metal keeps its F0: a colour word never changes what a material is.
* A colour word names the body's colour: a medium's tint, its scatter and its fuzz follow it (the entry's own
  ``transmission_color``/``subsurface_color``/``fuzz_color`` give way to the word).
* :func:`plausible` keeps the rest in range: metals transmit nothing and have F0 luminance >= 0.30 (a darker
  "metal" a source names is a film of its colour over aluminium, as above: gunmetal, a black metallic paint; one
  only a learned guess makes a metal is an oxide, a dark dielectric), opaque
  dielectrics keep albedo luminance in 0.03-0.90, a transmissive medium transmits
  something (transmission colour luminance >= 0.02). Ranges and sources: :mod:`usd_text2mat.usd.plausibility`.
"""

from __future__ import annotations

from collections.abc import Sequence

from ..core.params import MaterialParams
from . import knowledge
from .colour import luminance
from .finishes import Finish, apply_finishes

__all__ = [
    "ALBEDO",
    "COATED",
    "DIELECTRIC_IOR",
    "HIGH_INDEX_IOR",
    "MIN_METAL_F0",
    "colour_of",
    "compose",
    "dielectric_ior",
    "keep_tint",
    "plausible",
]

#: Opaque dielectric albedo luminance kept (the build maps colour names into the same range).
ALBEDO = (0.03, 0.90)
#: Metal F0 luminance below which a "metal" is a coat over one (physicallybased.info: silicon 0.37).
MIN_METAL_F0 = 0.30
#: Roughness at least of the oxide or coating a black "metal" nothing names as one is read as.
COATING_ROUGHNESS = 0.3
#: F0 of a material that only its finish makes a metal under a coloured coat: physicallybased.info Aluminum
#: (what anodised parts are made of).
ANODIZED_F0 = (0.916, 0.923, 0.924)
#: Coat weight at least of the tinted coat a colour no metal has puts over the metal: the film covers the part
#: (OpenPBR's coat weight is its coverage; a half-weight tint left half the metal bare: "black chrome" grey).
COATED = 1.0
#: Transmission colour luminance at least (a very dark bottle glass still transmits).
MIN_TRANSMITTANCE = 0.02
#: A dielectric's IOR above this is a metal's or a high-index medium's (diamond 2.42, rutile 2.61; Hecht).
HIGH_INDEX_IOR = 2.0
#: The IOR of the dielectric a metal becomes under paint, enamel, lacquer or an oxide (Hecht: glasses and most
#: polymers 1.45-1.55).
DIELECTRIC_IOR = 1.5


def _scale_to(c: Sequence[float], lum: float) -> tuple[float, float, float]:
    y = luminance(c)
    if y <= 0:
        return (lum, lum, lum)
    k = min(lum / y, 1.0 / max(c))  # never past 1 in a channel: the chromaticity stays
    r, g, b = (x * k for x in c)
    return (r, g, b)


def colour_of(word: str, metal: bool) -> tuple[tuple[float, float, float], bool]:
    """The base colour a colour word gives, and whether the material stays a metal."""
    if metal:
        tint = knowledge.metal_tints().get(word)
        if tint is not None:
            return tint, True
    return knowledge.colors()[word], False


def compose(
    base: MaterialParams, color: str | None, finishes: Sequence[Finish], sourced: bool = True
) -> MaterialParams:
    """A knowledge entry's parameters with a colour word and finish adjectives, physically kept; a metal that
    becomes a dielectric (rust, enamel, paint, an oxide) takes a dielectric's IOR (:func:`dielectric_ior`).
    ``sourced``: the prompt names the entry (else it is the nearest to an unknown word, a guess: see
    :func:`plausible`)."""
    return dielectric_ior(_compose(base, color, finishes, sourced), base)


def dielectric_ior(p: MaterialParams, base: MaterialParams) -> MaterialParams:
    """``p`` with :data:`DIELECTRIC_IOR` when it is a dielectric made from a metal ``base``: a metal's IOR on a
    dielectric is no medium's ("enamelled cast iron" is enamel, IOR ~1.5, not iron's 2.9)."""
    if base.is_metal and not p.is_metal and p.specular_ior != DIELECTRIC_IOR:
        return p.with_(specular_ior=DIELECTRIC_IOR)
    return p


def _compose(base: MaterialParams, color: str | None, finishes: Sequence[Finish], sourced: bool) -> MaterialParams:
    base = plausible(base, sourced_metal=sourced)  # the kind is the plain material's, before any colour word
    p = base
    if color:
        finished = apply_finishes(base, list(finishes))
        metal = finished.is_metal  # e.g. "anodized" makes a metal
        rgb, stays_metal = colour_of(color, metal)
        if metal and not stays_metal:
            # a colour no metal has: a dyed anodic layer, a tinted lacquer or an oxide film over the metal, which
            # stays a metal (the colour word never decides the kind); a material made a metal by its finish
            # ("anodized lemon", "purple metallic paint") is aluminium under the tint
            f0 = finished.base_color if base.is_metal else ANODIZED_F0
            coat = max(finished.coat_weight, COATED)
            return plausible(finished.with_(coat_color=rgb, base_color=f0, coat_weight=coat), sourced_metal=sourced)
        p = p.with_(base_color=rgb, transmission_color=None, subsurface_color=None, fuzz_color=None)
        if stays_metal:
            return plausible(keep_tint(apply_finishes(p, list(finishes)), rgb), sourced_metal=sourced)
    return plausible(apply_finishes(p, list(finishes)), sourced_metal=sourced)


def keep_tint(p: MaterialParams, tint: Sequence[float]) -> MaterialParams:
    """Finishes may darken a metal's F0, not move it off the alloy colours nor brighten it past the tint (a
    brighter F0 of the same chromaticity has more CIELAB chroma than any alloy): ``tint``'s chromaticity at
    ``p``'s luminance, at most the tint's (no-op for a dielectric)."""
    if not p.is_metal:
        return p
    return p.with_(base_color=_scale_to(tint, min(luminance(p.base_color), luminance(tint))))


def plausible(p: MaterialParams, sourced_metal: bool = False) -> MaterialParams:
    """``p`` with the physical limits of the module doc applied (a no-op for plausible values). A metal too dark
    for a metal's F0 is a film of its colour over aluminium when a source makes it a metal (``sourced_metal``: the
    knowledge base's gunmetal, a metallic finish on black car paint), else a dark dielectric (a learned guess)."""
    if p.is_metal:
        if luminance(p.base_color) < MIN_METAL_F0:
            if not sourced_metal:  # a black "metal" nothing names as one: an oxide or coating, a dark dielectric
                return plausible(
                    p.with_(base_metalness=0.0, specular_roughness=max(p.specular_roughness, COATING_ROUGHNESS))
                )
            # a film of that colour over a metal, which stays a metal, as a colour no metal has tints a coat
            film = [min(1.0, c / f) for c, f in zip(p.base_color, ANODIZED_F0, strict=True)]
            if p.coat_color is not None:
                film = [a * b for a, b in zip(film, p.coat_color, strict=True)]
            coat = max(p.coat_weight, COATED)
            return plausible(p.with_(base_color=ANODIZED_F0, coat_color=(film[0], film[1], film[2]), coat_weight=coat))
        return p.with_(transmission_weight=0.0) if p.transmission_weight > 0 else p
    y = luminance(p.base_color)
    if p.is_clear:  # not a metal: returned above
        tint = p.resolved_transmission_color
        if luminance(tint) >= MIN_TRANSMITTANCE:
            return p
        if p.transmission_color is None:
            return p.with_(base_color=_scale_to(tint, MIN_TRANSMITTANCE))
        return p.with_(transmission_color=_scale_to(tint, MIN_TRANSMITTANCE))
    lo, hi = ALBEDO
    if y < lo:
        return p.with_(base_color=_scale_to(p.base_color, lo))
    if y > hi:
        return p.with_(base_color=_scale_to(p.base_color, hi))
    return p
