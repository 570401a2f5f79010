"""Where the lexicon build reads and writes, WordNet's material roots and lexicographer files, and the
``Entry`` each source yields."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ...materials import knowledge
from ...materials.lexicon import COMPOUND
from ...predictors.prompt import STOPWORDS

KNOWLEDGE = Path(knowledge.__file__).resolve().parent  # the data is written into the installed package


OUT = KNOWLEDGE / "data" / "lexicon.tsv"


CURATED = KNOWLEDGE / "curated_lexicon.tsv"


LICENSE_OUT = KNOWLEDGE / "data" / "licenses" / "wordnet_LICENSE.txt"


COLOUR_NOUNS_OUT = KNOWLEDGE / "data" / "colour_nouns.tsv"


OBJECTS_OUT = KNOWLEDGE / "data" / "objects.tsv"


SUBSTANCES_OUT = KNOWLEDGE / "data" / "substances.tsv"


#: (WordNet synset offset, its lemma, the knowledge-base noun a name under it takes when no nearer one is found).
ROOTS = (
    ("15122728", "wood", "wood"),
    ("14649636", "metallic_element", "metal"),
    ("14610949", "alloy", "metal"),
    ("14720954", "rock", "stone"),
    ("14723913", "gem", "quartz"),
    ("14616790", "plastic", "plastic"),
    ("03314753", "fabric", "cotton"),
    ("14783901", "leather", "leather"),
    ("03000998", "ceramic", "ceramic"),
    ("14905454", "glass", "glass"),
    ("03880896", "paint", "paint"),
    ("14998823", "paper", "paper"),
    ("15030825", "rubber", "rubber"),
    ("15031356", "synthetic_rubber", "rubber"),
    ("14918291", "resin", "resin"),
    ("14891040", "fiber", "cotton"),
    ("14686753", "mineral", "stone"),
    ("14810638", "building_material", "concrete"),
    ("07866305", "cheese", "cheese"),
    ("07695101", "bread", "bread"),
    ("07907701", "wine", "white wine"),
    ("07902824", "beer", "pale lager beer"),
)


PLANT_LEXNAME = 20


SUBSTANCE_LEXNAME = 27


WOOD_ROOT = ROOTS[0][0]


#: WordNet lexicographer files a material name may come from: noun.artifact, noun.food, noun.substance.
MATERIAL_LEXNAMES = frozenset({6, 13, 27})


#: Lemmas under the roots that name no material a prompt means (categories, or other senses people mean).
SKIP = frozenset(
    "material stuff matter substance element mineral rock stone gem fabric cloth textile fiber fibre".split()
    + "paper bread cheese wine beer plastic resin paint glass wood leather ceramic rubber alloy".split()
)


#: Words that make a WordNet lemma a phrase or a category rather than a material's name.
PHRASE_WORDS = STOPWORDS | frozenset("material materials coat surface".split())


#: Word-level spelling variants (British <-> American and common alternates).
SPELLINGS = (
    ("aluminium", "aluminum"), ("colour", "color"), ("grey", "gray"), ("fibre", "fiber"), ("sulphur", "sulfur"),
    ("sulphate", "sulfate"), ("mould", "mold"), ("moulded", "molded"), ("tyre", "tire"), ("jewellery", "jewelry"),
    ("centre", "center"), ("galvanised", "galvanized"), ("anodised", "anodized"), ("vulcanised", "vulcanized"),
    ("enamelled", "enameled"), ("caesium", "cesium"), ("woollen", "woolen"), ("towelling", "toweling"),
)  # fmt: skip


#: Second words that also write closed ("zebra wood" / "zebrawood").
CLOSED = ("wood", "board", "stone", "ware", "glass", "paper", "cloth", "skin")


@dataclass
class Entry:
    name: str
    aliases: list[str]
    material: str
    color: str
    role: str
    ior: str
    source: str
    gloss: str = ""  # the WordNet gloss (its look's third source)
    plant: bool = False  # a tree's synset (its gloss's colours are its flowers' unless they qualify its wood)
    optics: str = ""  # the refractiveindex.info book name it takes its optics from ("": its own names)
    finishes: tuple[str, ...] = ()  # curated finishes that are part of the name's look
    own_colour: str = ""  # a name of it that is a colour-table name and means this material first
    colour_gloss: str = ""  # the WordNet colour adjective's gloss of such a name ("of a vivid red ... color")
    kind_note: str = ""  # why its parent is not its nearest knowledge-base material (the kind's source)

    @property
    def curated(self) -> bool:
        """A curated row: its material is stated from a source (a metallic carbide is a metal)."""
        return self.source.startswith("curated (")


#: The parent a name takes when its measured optics give it the other kind (boron nitride: no metal).
KIND_PARENT = {"metal": "metal", "dielectric": "ceramic"}


def is_compound(name: str) -> bool:
    """Whether a name's last word names a chemical compound (:data:`~usd_text2mat.materials.lexicon.COMPOUND`):
    never a metal by WordNet's nearest material (an oxide, a nitride, a salt is a dielectric); only measured
    optics make one look like a metal."""
    return bool(COMPOUND.fullmatch(name.split()[-1])) if name.split() else False
