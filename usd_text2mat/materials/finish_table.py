"""The finish table: every finish word, its synonyms, its edits of :class:`MaterialParams` fields and why
(the operations are described in :mod:`.finishes`, which applies them)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

__all__ = ["FINISHES", "Finish", "Op"]

Op = tuple[Any, ...]


@dataclass(frozen=True, slots=True)
class Finish:
    word: str
    edits: dict[str, tuple[Op, ...]]
    why: str
    synonyms: tuple[str, ...] = ()
    oxide: bool = False  # a copper-alloy metal becomes its patina (see module doc)


def _f(
    word: str, why: str, synonyms: tuple[str, ...] = (), oxide: bool = False, **edits: Op | tuple[Op, ...]
) -> Finish:
    norm = {k: (v if isinstance(v[0], tuple) else (v,)) for k, v in edits.items()}
    return Finish(word, norm, why, synonyms, oxide)  # type: ignore[arg-type]


R, M, S, A = "specular_roughness", "base_metalness", "specular_weight", "specular_roughness_anisotropy"
C, CR, FZ, SS, T, IOR, COL = (
    "coat_weight",
    "coat_roughness",
    "fuzz_weight",
    "subsurface_weight",
    "transmission_weight",
    "specular_ior",
    "base_color",
)

FINISHES: tuple[Finish, ...] = (
    # The paper's ten most frequent appearance words.
    _f(
        "metallic",
        "conductors reflect with a tinted Fresnel and no diffuse lobe",
        (),
        base_metalness=("toward", 1.0, 0.9),
    ),
    _f(
        "shiny",
        "a smooth surface concentrates the specular lobe",
        ("gleaming",),
        specular_roughness=("mul", 0.35),
        specular_weight=("toward", 1.0, 0.5),
    ),
    _f("smooth", "fewer microfacet slopes: narrower highlight", (), specular_roughness=("mul", 0.6)),
    _f(
        "polished",
        "abrasion removes micro-roughness down to a near mirror",
        ("burnished",),
        specular_roughness=("mul", 0.25),
        specular_roughness_anisotropy=("mul", 0.5),
    ),
    _f(
        "rough",
        "a wide microfacet slope distribution blurs the highlight",
        ("coarse",),
        specular_roughness=("toward", 1.0, 0.6),
    ),
    _f(
        "matte",
        "diffuse-dominated: very rough specular, no coat",
        ("matt", "flat"),
        specular_roughness=("toward", 1.0, 0.7),
        coat_weight=("mul", 0.2),
    ),
    _f(
        "reflective",
        "strong, sharp specular",
        ("mirrored",),
        specular_roughness=("mul", 0.3),
        specular_weight=("set", 1.0),
    ),
    _f(
        "glossy",
        "a sharp highlight, often from a clear top layer",
        ("gloss",),
        specular_roughness=("mul", 0.3),
        coat_weight=("toward", 1.0, 0.3),
        coat_roughness=("mul", 0.5),
    ),
    _f(
        "dull",
        "a scattered, weak highlight",
        (),
        specular_roughness=("toward", 1.0, 0.55),
        specular_weight=("mul", 0.7),
    ),
    _f("dark", "lower albedo (linear RGB scaled down)", ("deep",), base_color=("scale", 0.3)),
    # Common studio vocabulary.
    _f(
        "brushed",
        "parallel scratches stretch the highlight along one direction",
        ("satin-finished",),
        specular_roughness_anisotropy=("toward", 0.85, 0.9),
        specular_roughness=("toward", 0.35, 0.7),
    ),
    _f(
        "worn",
        "wear roughens the surface and strips coatings",
        ("distressed", "used"),
        specular_roughness=("toward", 1.0, 0.3),
        coat_weight=("mul", 0.4),
        base_color=("desaturate", 0.15),
    ),
    _f(
        "weathered",
        "sun and rain bleach, grey and roughen",
        ("aged", "faded"),
        True,
        specular_roughness=("toward", 1.0, 0.45),
        base_color=(("desaturate", 0.4), ("toward_rgb", (0.35, 0.35, 0.33), 0.25)),
        coat_weight=("mul", 0.2),
    ),
    _f(
        "lacquered",
        "a thick glossy clear coat over the base",
        (),
        coat_weight=("set", 1.0),
        coat_roughness=("set", 0.03),
    ),
    _f(
        "varnished",
        "a clear resin coat, slightly less perfect than lacquer",
        ("sealed", "finished"),
        coat_weight=("toward", 1.0, 0.85),
        coat_roughness=("set", 0.08),
    ),
    _f(
        "frosted",
        "etched surface: rough transmission, still see-through",
        ("etched", "frost"),
        specular_roughness=("toward", 0.5, 0.8),
        transmission_weight=("toward", 0.9, 0.5),
    ),
    _f(
        "satin",
        "between matte and gloss: moderately blurred highlight",
        ("semi-gloss", "eggshell"),
        specular_roughness=("toward", 0.35, 0.7),
    ),
    _f(
        "velvety",
        "short upright fibres give a grazing-angle sheen",
        ("velvet-like", "plush"),
        fuzz_weight=("toward", 1.0, 0.8),
        specular_roughness=("toward", 0.9, 0.5),
    ),
    _f(
        "waxy",
        "light enters and scatters under a soft sheen",
        ("wax-like",),
        subsurface_weight=("toward", 0.8, 0.7),
        specular_roughness=("toward", 0.4, 0.5),
    ),
    _f(
        "translucent",
        "light scatters through the body",
        ("semi-transparent", "milky"),
        subsurface_weight=("toward", 0.9, 0.6),
        transmission_weight=("toward", 0.4, 0.5),
    ),
    _f(
        "transparent",
        "light passes straight through",
        ("see-through",),
        transmission_weight=("toward", 1.0, 0.9),
        specular_roughness=("mul", 0.3),
        subsurface_weight=("mul", 0.2),
    ),
    _f(
        "clear",
        "fully transmissive and smooth",
        ("crystal-clear",),
        transmission_weight=("toward", 1.0, 0.9),
        specular_roughness=("mul", 0.2),
    ),
    _f(
        "oxidised",
        "an oxide layer darkens and dulls metal; copper alloys turn to green verdigris",
        ("oxidized", "patinated", "patinaed"),
        True,
        specular_roughness=("toward", 0.75, 0.5),
        base_color=(("scale", 0.6), ("desaturate", 0.3)),
        base_metalness=("mul", 0.7),
    ),
    _f(
        "tarnished",
        "a thin tarnish film (silver sulfide, copper oxide) darkens and dulls a metal that stays a metal; a"
        + " patina is 'oxidised' or 'weathered'",
        ("tarnish",),
        specular_roughness=("toward", 0.6, 0.3),
        base_color=(("scale", 0.75), ("desaturate", 0.15)),
    ),
    _f(
        "rusty",
        "iron oxide is a rough, dielectric orange-brown",
        ("rusted", "corroded"),
        base_metalness=("mul", 0.25),
        specular_roughness=("toward", 0.9, 0.7),
        base_color=("toward_rgb", (0.23, 0.07, 0.02), 0.7),
    ),
    _f(
        "scratched",
        "random scratches add roughness and a little anisotropy",
        ("scuffed",),
        specular_roughness=("toward", 0.6, 0.35),
        specular_roughness_anisotropy=("toward", 0.3, 0.4),
    ),
    _f(
        "sandblasted",
        "abrasive blasting leaves a uniform, fine, rough texture",
        ("bead-blasted",),
        specular_roughness=("toward", 0.7, 0.85),
        specular_roughness_anisotropy=("set", 0.0),
    ),
    _f(
        "hammered", "dents scatter the highlight into many facets", ("beaten",), specular_roughness=("toward", 0.3, 0.5)
    ),
    _f(
        "painted",
        "an opaque paint layer: dielectric, moderately rough",
        (),
        base_metalness=("set", 0.0),
        specular_roughness=("toward", 0.45, 0.5),
        transmission_weight=("set", 0.0),
    ),
    _f(
        "pale",
        "a lighter, less saturated body colour",
        ("pastel",),
        base_color=(("toward_rgb", (1.0, 1.0, 1.0), 0.45), ("desaturate", 0.3)),
    ),
    _f("light", "a lighter body colour", ("bright",), base_color=("toward_rgb", (1.0, 1.0, 1.0), 0.35)),
    _f(
        "glazed",
        "a glassy vitreous layer over ceramic",
        (),
        coat_weight=("set", 1.0),
        coat_roughness=("set", 0.05),
        specular_roughness=("mul", 0.5),
    ),
    _f(
        "powder-coated",
        "a polyester or epoxy powder fused into an opaque paint film over metal: dielectric, satin",
        ("powdercoated",),
        base_metalness=("set", 0.0),
        specular_roughness=("toward", 0.4, 0.6),
        transmission_weight=("set", 0.0),
    ),
    _f(
        "non-stick",
        "a polytetrafluoroethylene (PTFE) coating sintered onto cookware (Encyclopaedia Britannica,"
        + " 'polytetrafluoroethylene'): an opaque dielectric film over the metal, dark grey as sold, satin",
        ("nonstick", "ptfe-coated", "teflon-coated"),
        base_metalness=("set", 0.0),
        base_color=("toward_rgb", (0.04, 0.04, 0.045), 0.85),
        specular_roughness=("toward", 0.4, 0.6),
        transmission_weight=("set", 0.0),
    ),
    _f(
        "pre-seasoned",
        "seasoning: cooking oil baked onto cast iron or carbon steel until it polymerises into a hard black film"
        + " (a dielectric over the metal), slightly glossy",
        ("preseasoned",),
        base_metalness=("set", 0.0),
        base_color=("toward_rgb", (0.02, 0.018, 0.016), 0.9),
        specular_roughness=("toward", 0.35, 0.6),
        transmission_weight=("set", 0.0),
    ),
    _f(
        "enamelled",
        "fused glass over metal or ceramic: dielectric, glossy",
        ("enameled",),
        base_metalness=("set", 0.0),
        coat_weight=("set", 1.0),
        coat_roughness=("set", 0.04),
    ),
    _f(
        "japanned",
        "japanning: a black asphaltum varnish baked on in layers over tinplate, iron or wood, a European imitation"
        + " of Asian lacquer (Encyclopaedia Britannica, 'japanning'): a glossy black dielectric",
        (),
        base_metalness=("set", 0.0),
        base_color=("toward_rgb", (0.02, 0.018, 0.015), 0.95),
        specular_roughness=("set", 0.15),
        coat_weight=("set", 1.0),
        coat_roughness=("set", 0.05),
    ),
    _f(
        "anodized",
        "an oxide layer coloured by dye: metal under a thin transparent film (a colour word tints the film;"
        + " anodic alumina's IOR ~1.65, Hecht)",
        ("anodised",),
        base_metalness=("toward", 1.0, 0.8),
        specular_roughness=("toward", 0.3, 0.5),
        coat_weight=("set", 1.0),
        coat_roughness=("set", 0.05),
        coat_ior=("set", 1.65),
    ),
    _f(
        "chrome-plated",
        "a chromium electroplate: near-perfect neutral mirror",
        ("chromed",),
        base_metalness=("set", 1.0),
        specular_roughness=("mul", 0.15),
        base_color=("toward_rgb", (0.55, 0.56, 0.55), 0.8),
    ),
    _f(
        "galvanised",
        "a hot-dip zinc coating on steel (ISO 1461): what shows is zinc, a bright satin metal (zinc F0 from"
        + " physicallybased.info), its spangle a slightly rough sheen",
        ("hot-dip-galvanised", "hot-dipped"),
        base_metalness=("set", 1.0),
        specular_roughness=("toward", 0.35, 0.8),
        transmission_weight=("set", 0.0),
        subsurface_weight=("set", 0.0),
        base_color=("toward_rgb", (0.808, 0.844, 0.865), 0.9),
    ),
    _f(
        "metallised",
        "a vacuum-deposited aluminium layer tens of nanometres thick (metallised film and paper, EN 13432 /"
        + " ISO 18603 packaging; vacuum metallising of plastics): aluminium's neutral mirror hides what is under it",
        ("metallized", "metalised", "metalized", "vacuum-metallised", "vacuum-metallized"),
        base_metalness=("set", 1.0),
        specular_roughness=("mul", 0.3),
        transmission_weight=("set", 0.0),
        subsurface_weight=("set", 0.0),
        base_color=("toward_rgb", (0.912, 0.914, 0.920), 0.8),
    ),
    _f(
        "mirror-like",
        "a perfect specular reflector",
        ("mirror",),
        specular_roughness=("set", 0.0),
        specular_weight=("set", 1.0),
    ),
    _f(
        "wet",
        "a water film adds a smooth coat and darkens the base",
        ("damp", "soaked"),
        coat_weight=("toward", 1.0, 0.8),
        coat_roughness=("set", 0.02),
        base_color=("scale", 0.6),
    ),
    _f(
        "dusty",
        "a layer of fine particles gives a rough, light sheen",
        ("dirty",),
        fuzz_weight=("toward", 0.6, 0.5),
        specular_roughness=("toward", 1.0, 0.5),
        base_color=(("desaturate", 0.3), ("toward_rgb", (0.5, 0.47, 0.42), 0.25)),
    ),
    _f(
        "greasy",
        "an oil film smooths the surface and adds a soft coat",
        ("oily",),
        coat_weight=("toward", 0.6, 0.6),
        coat_roughness=("set", 0.15),
    ),
    _f(
        "soft",
        "fibrous or diffused surface, wide highlight",
        ("fluffy", "fuzzy"),
        fuzz_weight=("toward", 0.7, 0.6),
        specular_roughness=("toward", 0.9, 0.5),
    ),
    _f(
        "silky",
        "aligned smooth fibres: anisotropic sheen",
        ("silken",),
        specular_roughness_anisotropy=("toward", 0.6, 0.6),
        specular_roughness=("toward", 0.3, 0.6),
        fuzz_weight=("toward", 0.3, 0.5),
    ),
    _f(
        "bleached",
        "sunlight removes pigment: lighter and greyer",
        ("sun-bleached", "washed-out"),
        base_color=(("desaturate", 0.6), ("toward_rgb", (0.8, 0.78, 0.74), 0.45)),
    ),
    _f(
        "fumed",
        "ammonia fumes react with the wood's tannins and darken it to a deep brown (fumed oak; Hoadley,"
        + " *Understanding Wood*, 2000)",
        (),
        base_color=("scale", 0.3),
    ),
    _f(
        "limed",
        "liming wax or paste left in the open grain: a paler, greyer surface (limed or cerused oak)",
        ("cerused",),
        base_color=(("desaturate", 0.5), ("toward_rgb", (0.85, 0.83, 0.78), 0.5)),
    ),
    _f(
        "charred",
        "a carbonised surface layer (yakisugi, charred cladding): near black, rough and matte",
        ("scorched", "carbonised", "carbonized"),
        base_color=("scale", 0.12),
        specular_roughness=("toward", 0.9, 0.6),
    ),
    _f(
        "raw",
        "unfinished surface without coating",
        ("unfinished", "untreated", "bare"),
        coat_weight=("set", 0.0),
        specular_roughness=("toward", 0.8, 0.4),
    ),
    _f("tinted", "coloured transparency keeps transmission, darkens slightly", ("smoked",), base_color=("scale", 0.6)),
    _f(
        "cloudy",
        "scattering inclusions: part transmission, part subsurface",
        ("hazy", "murky"),
        subsurface_weight=("toward", 0.7, 0.6),
        specular_roughness=("toward", 0.3, 0.5),
        transmission_weight=("mul", 0.6),
    ),
    _f("vivid", "a saturated, bright body colour", ("vibrant", "saturated"), base_color=("scale", 1.15)),
    _f("muted", "a greyer body colour", ("dusky", "greyish", "grayish"), base_color=("desaturate", 0.5)),
    _f(
        "pearlescent",
        "a layered, slightly translucent glossy sheen with interference colours (nacre: physicallybased.info"
        + " Pearl, a 0.4 um film of IOR 2)",
        ("pearly", "iridescent"),
        coat_weight=("toward", 1.0, 0.7),
        coat_roughness=("set", 0.1),
        subsurface_weight=("toward", 0.4, 0.5),
        fuzz_weight=("toward", 0.2, 0.5),
        thin_film_weight=("toward", 1.0, 0.8),
        thin_film_thickness=("set", 0.4),
        thin_film_ior=("set", 2.0),
    ),
    _f(
        "glowing",
        "emits light of the body's hue; 100 nits is SDR reference white (ITU-R BT.2035 / BT.709 grading)",
        ("luminous", "incandescent", "emissive"),
        emission_luminance=("at_least", 100.0),
        emission_color=("from_base",),
    ),
    _f(
        "coated",
        "a generic clear coat",
        ("clear-coated", "clearcoat"),
        coat_weight=("toward", 1.0, 0.8),
        coat_roughness=("set", 0.05),
    ),
    _f(
        "textured",
        "surface relief reads as extra roughness at preview scale",
        ("grainy", "bumpy"),
        specular_roughness=("toward", 0.8, 0.4),
    ),
    _f(
        "new",
        "an intact finish: smoother, cleaner",
        ("clean", "pristine", "fresh"),
        specular_roughness=("mul", 0.8),
        fuzz_weight=("mul", 0.5),
    ),
)
