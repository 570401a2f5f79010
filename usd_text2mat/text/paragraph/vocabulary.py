"""The parser's word lists and word knowledge: function words, material verbs, colour and finish words,
singular forms, the perceptual norms and the knowledge base's material and colour names."""

from __future__ import annotations

from functools import cache

from ...materials import knowledge

MIN_VISUAL = 2.5


MAX_CHARS = 2 * 1024 * 1024  # the same 2 MiB the CLI accepts for --text-file


COPULAS = {
    "is", "are", "was", "were", "be", "been", "being", "looks", "look", "seems", "seem", "appears", "appear",
    "becomes", "become", "remains", "remain", "feels", "feel",
}  # fmt: skip


#: Verbs whose object, after an optional preposition, is the material: "made of", "upholstered in".
MATERIAL_VERBS = {
    "made", "built", "crafted", "carved", "cast", "constructed", "fashioned", "formed", "hewn", "moulded",
    "molded", "woven", "knitted", "sewn", "blown", "turned", "forged", "covered", "clad", "coated", "upholstered",
    "finished", "done", "wrapped", "lined", "plated", "dipped", "topped", "tiled", "trimmed", "edged", "faced",
    "panelled", "paneled", "surfaced", "dressed", "encased", "cased", "framed", "painted", "lacquered",
    "varnished", "stained", "glazed", "enamelled", "enameled", "gilded", "dyed", "tinted", "caked", "crusted",
    "splattered", "spattered", "dusted", "streaked", "smeared",
}  # fmt: skip


#: Of those, the verbs that are part of the look and stay in the prompt ("painted pale blue").
KEEP_VERBS = {"painted", "lacquered", "varnished", "stained", "glazed", "enamelled", "enameled", "gilded", "dyed"}


MATERIAL_PREPS = {"of", "from", "in", "with", "out"}


IMPERATIVES = {"make", "paint", "colour", "color", "turn", "render", "finish", "do", "set", "give"}


#: The noun that ends "give the X a red rubber look": the words before it are the look.
LOOK_NOUNS = {"look", "finish", "colour", "color", "appearance", "coat", "coating", "sheen", "texture", "treatment"}


FINISH_NOUNS = {"finish", "coat", "coating", "sheen", "look", "surface", "texture", "glaze", "patina"}


#: Finish adjectives too generic to name a look on their own ("the room is quiet", "the table is old").
WEAK_FINISHES = {
    "old", "new", "clean", "bright", "dark", "light", "fresh", "soft", "flat", "deep", "used", "raw", "finished",
    "coated", "painted", "clear", "muted", "plush", "smooth", "vibrant", "vivid", "saturated", "dusky",
}  # fmt: skip


#: Colour names people use as adjectives; other colour names that are nouns ("tea", "coffee", "wine") form
#: compounds before a noun ("tea kettle", "coffee table") rather than naming a colour.
COLOUR_WORDS = {
    "red", "orange", "yellow", "green", "blue", "purple", "violet", "pink", "brown", "black", "white", "grey",
    "gray", "beige", "cream", "ivory", "navy", "teal", "turquoise", "maroon", "burgundy", "crimson", "scarlet",
    "magenta", "cyan", "lilac", "lavender", "mauve", "olive", "khaki", "tan", "taupe", "charcoal", "amber",
    "emerald", "indigo", "ochre", "rust", "sage", "mint", "coral", "salmon", "peach", "plum", "mustard", "aqua",
    "cobalt", "ruby", "sapphire", "jade", "bronze", "copper", "silver", "gold", "golden", "azure", "cerulean",
    "vermilion", "umber", "sienna", "sepia", "ebony", "pearl", "rose", "blush", "fuchsia", "lime",
}  # fmt: skip


MATERIAL_ADJ = {
    "wooden": "wood", "woolen": "wool", "woollen": "wool", "silken": "silk",
    "leathern": "leather", "earthen": "earthenware", "stony": "stone", "brazen": "brass", "glassy": "glass",
    "oaken": "oak", "marbled": "marble", "metal": "metal", "plastic": "plastic", "ceramic": "ceramic",
}  # fmt: skip


DETERMINERS = {
    "the", "a", "an", "this", "that", "these", "those", "my", "our", "your", "his", "her", "its", "their", "all",
    "both", "each", "every", "some", "any", "another", "one", "two", "three", "four", "several", "many",
}  # fmt: skip


#: Words that are never the object of a material phrase on their own.
STOP_OBJECTS = {
    "thing", "things", "kind", "sort", "lot", "color", "colour", "tone", "style", "way", "side", "pair",
    "everything", "something", "nothing", "anything", "rest", "material", "materials", "there", "it", "they",
}  # fmt: skip


ADVERBS = {"all", "both", "each", "also", "mostly", "entirely", "completely", "fully", "now", "still", "too", "then"}


#: Determiners that make a singular mention mean every one ("each spout", "every chair").
EVERY = {"each", "every"}


LINK_WORDS = {"on", "in", "of", "at", "by", "near", "under", "above", "over", "for", "from", "with", "without", "and"}


@cache
def visual_norms() -> dict[str, float]:
    # 40k rows on every cold parse: split the lines directly (csv.DictReader costs 4x as much here)
    lines = knowledge.data_path("perceptual_norms.tsv").read_text(encoding="utf-8").splitlines()
    col = lines[0].split("\t").index("visual")
    return {f[0]: float(f[col]) for f in (ln.split("\t") for ln in lines[1:]) if len(f) > col}


@cache
def vocab() -> tuple[frozenset[str], frozenset[str], int]:
    """(material nouns, colour names, longest multi-word name in words, at most 3)."""
    nouns = frozenset(knowledge.material_nouns())
    colours = frozenset(knowledge.colors())
    longest = max(len(w.split()) for w in nouns | colours)
    return nouns, colours, min(longest, 3)


#: Ordinals and positions before a pro-form ("the first one", "the lower right one").
PLACE_WORDS = frozenset(
    "first second third fourth fifth last middle left right top bottom front back upper lower leftmost".split()
    + ["rightmost"]
)


#: Weak finish words that still describe a surface's tone before a plural ("dark roasted seeds").
TONE_WORDS = frozenset({"dark", "light", "bright", "deep"})


#: What joins coordinated noun phrases: "the cups and plates", "walls, floors, or the ceiling".
JOINED = (["and"], [","], ["or"], [",", "and"], [",", "or"])


#: Verbs followed by "like" and the look: "looks like marble", "should look like crystal".
LOOK_VERBS = frozenset({"looks", "look", "seems", "seem", "appears", "appear", "feels", "feel"})


#: Words that stand for the object named before them ("the first one").
PRO_FORMS = {"one": False, "ones": True}


CLAUSE_VERBS = COPULAS | MATERIAL_VERBS | IMPERATIVES | {"'s"}
