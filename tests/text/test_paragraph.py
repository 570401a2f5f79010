from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from usd_text2mat.text.paragraph import parse, parse_text, singular

DATA = Path(__file__).resolve().parents[1] / "data"
Pairs = list[tuple[str, str]]


def _table(name: str) -> list[tuple[str, Pairs]]:
    rows = []
    for line in (DATA / name).read_text(encoding="utf-8").splitlines():
        if not line.strip() or line.startswith("#"):
            continue
        sentence, _, expected = line.partition("\t")
        pairs = [(p.split("=", 1)[0], p.split("=", 1)[1]) for p in expected.split(" | ") if p]
        rows.append((sentence, pairs))
    return rows


def _score(rows: list[tuple[str, Pairs]]) -> tuple[float, float, list[str]]:
    tp = fp = fn = 0
    wrong = []
    for sentence, want in rows:
        got = {(m.object, m.prompt) for m in parse(sentence)}
        tp, fp, fn = tp + len(got & set(want)), fp + len(got - set(want)), fn + len(set(want) - got)
        if got != set(want):
            wrong.append(f"{sentence!r}: expected {sorted(want)}, got {sorted(got)}")
    return tp / max(1, tp + fp), tp / max(1, tp + fn), wrong


def test_dev_table() -> None:
    """The development table: sentences written the way people describe scenes (tests/data/parse_dev.tsv)."""
    rows = _table("parse_dev.tsv")
    assert len(rows) >= 150
    precision, recall, wrong = _score(rows)
    assert precision >= 0.9 and recall >= 0.9, "\n".join(wrong)
    assert len(wrong) <= 5, "\n".join(wrong)  # regressions show here long before the ratios move


def test_holdout_once() -> None:
    """Held-out sentences (tests/data/parse_holdout.tsv), written before the parser and scored once at the end.

    Scored once, after development (commit a4657b7 added the file before the new parser): P 0.952, R 0.952. The
    four misses are left as they are (tuning on them would make this a development set): coordinated materials
    ("blue and white porcelain", "crystal and brass" keep only the first), "honed limestone", and "the room is
    quiet tonight" read as a material."""
    rows = _table("parse_holdout.tsv")
    assert len(rows) >= 60
    precision, recall, wrong = _score(rows)
    assert precision >= 0.9 and recall >= 0.9, f"P={precision:.3f} R={recall:.3f}\n" + "\n".join(wrong)


def test_every_sentence_is_reported_with_a_reason() -> None:
    text = "The fridge is brushed steel. It feels warm and welcoming. The chairs are comfortable."
    res = parse_text(text)
    assert [len(s.mentions) for s in res.sentences] == [1, 0, 0]
    assert res.sentences[0].reason == "" and res.sentences[2].reason == "no material phrase"
    assert res.sentences[1].reason in ("no object named", "no material phrase")
    assert res.sentences[2].text == "The chairs are comfortable."
    assert [s.index for s in res.without_mentions] == [1, 2]


def test_qualifiers() -> None:
    (m,) = parse("The upstairs guest-room lamps are brass.")
    assert (
        m.head == "lamp" and m.plural and m.qualifiers == ("upstair", "guest", "room")
    )  # singular, like prim name words
    (m,) = parse("The red team's helmets are matte carbon fibre.")
    assert m.head == "helmet" and m.qualifiers == ("red", "team")
    (m,) = parse("The lamp on the desk is brass.")
    assert m.head == "lamp" and m.qualifiers == ("desk",)


def test_spans_and_sentences() -> None:
    text = "The fridge is brushed steel. Copper pots hang above the counter."
    ms = parse(text)
    assert [m.sentence for m in ms] == [0, 1]
    assert text[ms[1].span[0] : ms[1].span[1]] == "Copper pots"
    assert ms[1].plural and ms[1].head == "pot"


def test_semicolon_clauses_stay_one_sentence() -> None:
    res = parse_text("The cups are porcelain; the bowl is matte green ceramic.")
    assert len(res.sentences) == 1 and [m.object for m in res.mentions] == ["cups", "bowl"]


def test_singular() -> None:
    assert [singular(w) for w in ["pots", "shelves", "glasses", "dishes", "cherries", "glass", "knives"]] == [
        "pot",
        "shelf",
        "glass",
        "dish",
        "cherry",
        "glass",
        "knife",
    ]


@pytest.mark.parametrize("text", ["asdf qwer zxcv " * 2000, "!!! ??? ... 🙂🙂 שלום مرحبا", ""])
def test_garbage_text_yields_nothing(text: str) -> None:
    assert parse(text) == []


def test_large_text_complete() -> None:
    big = "A worn oak table. " * 5000  # ~90 kB
    assert len(parse(big)) == 5000


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("The buns are dark roasted seeds.", [("buns", "dark roasted seeds")]),
        (
            "The wafers are golden toasted grains, and the mugs are white enamel.",
            [("wafers", "golden toasted grains"), ("mugs", "white enamel")],
        ),
        ("The crackers are golden baked dough.", [("crackers", "golden baked dough")]),  # "golden" is no metal
        ("The table is oak, and the lamp's surface is brushed brass.", [("table", "oak"), ("lamp", "brushed brass")]),
        (
            "Paint the box walls off-white, and make the back wall bright red.",
            [("box walls", "painted off-white"), ("back wall", "bright red")],
        ),
        ("The cups, and the plates are white porcelain.", [("cups", "white porcelain"), ("plates", "white porcelain")]),
        ("The walls are covered in posters.", []),
    ],
)
def test_no_lost_clause(text: str, expected: list[tuple[str, str]]) -> None:
    """Issue 22: every clause joined by ", and" keeps its subject and predicate; imperatives with compound
    colours; "X's surface is Y"; a plural described by colour or finish words is a material."""
    assert [(m.object, m.prompt) for m in parse(text)] == expected


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("Spout: brushed copper.", [("spout", "brushed copper")]),
        (
            "Front lights: clear glass. Rear lights: red glass.",
            [("front lights", "clear glass"), ("rear lights", "red glass")],
        ),
        (
            "Sedan: candy apple red paint, smoked glass windows, chrome rims.",
            [("sedan", "candy apple red paint"), ("sedan windows", "smoked glass"), ("sedan rims", "chrome")],
        ),
        (
            "Van: rims brushed aluminium, tires black rubber.",
            [("van rims", "brushed aluminium"), ("van tires", "black rubber")],
        ),
        (
            "Rims - polished chrome; tyres - matte black rubber.",
            [("rims", "polished chrome"), ("tyres", "matte black rubber")],
        ),
        (
            "Van body in pearlescent white paint, back lights in red glass, windows in bottle glass.",
            [("van body", "pearlescent white paint"), ("back lights", "red glass"), ("windows", "bottle glass")],
        ),
        (
            "Lamp notes: the shade is linen.",
            [("lamp shade", "linen")],
        ),  # after a label: a sentence, the label its owner
    ],
)
def test_catalogue_and_note_lines(text: str, expected: list[tuple[str, str]]) -> None:
    """Catalogue lines without a verb: "Label: material", comma lists of parts and looks, "X in Y"."""
    assert [(m.object, m.prompt) for m in parse(text)] == expected


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("Make the tires worn black rubber.", [("tires", "worn black rubber")]),
        (
            "Make the body cobalt blue glaze and the lid white enamel.",
            [("body", "cobalt blue glaze"), ("lid", "white enamel")],
        ),
        ("Make the bookshelf walnut and the lamp brass.", [("bookshelf", "walnut"), ("lamp", "brass")]),
        ("Make the kitchen table walnut.", [("kitchen table", "walnut")]),
    ],
)
def test_imperatives_read_the_object_then_its_whole_look(text: str, expected: list[tuple[str, str]]) -> None:
    """ "make the tires worn black rubber" is the tires' look, not the object "tires worn black"."""
    assert [(m.object, m.prompt) for m in parse(text)] == expected


def test_a_sentence_with_a_verb_is_not_read_as_a_catalogue() -> None:
    """The normal reading wins when it finds as much: a colon inside a sentence is not a label."""
    assert [(m.object, m.prompt) for m in parse("The chairs are oak: the seats are red velvet.")] == [
        ("chairs", "oak"),
        ("seats", "red velvet"),
    ]


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("Teapot handles: wrapped rattan.", [("teapot handles", "wrapped rattan")]),  # "wrapped" is the look's
        (
            "Paint the ambulance yellow and make its windows frosted glass.",
            [("ambulance", "painted yellow"), ("windows", "frosted glass")],
        ),
        ("Make the lamp brass and paint the door red.", [("lamp", "brass"), ("door", "painted red")]),
        (
            "Make the ball brushed copper and the floor grid dark grey concrete.",
            [("ball", "brushed copper"), ("floor grid", "dark grey concrete")],
        ),
        (
            "The green panels of the 4wd are sand beige matte paint.",
            [("green panels of the 4wd", "sand beige matte paint")],
        ),
        ("The wheels are caked in dry mud.", [("wheels", "dry mud")]),
    ],
)
def test_session8_dev_wordings(text: str, expected: list[tuple[str, str]]) -> None:
    """Wordings from the spent held-out scene tables (now development data)."""
    assert [(m.object, m.prompt) for m in parse(text)] == expected


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("Bolts: galvanised steel.", [("bolts", "galvanised steel")]),
        (
            "Headlights on the tractor should be glowing warm glass.",
            [("headlights on the tractor", "glowing warm glass")],
        ),
        (
            "Look dev note for the sedan: make it a deep British racing green with chrome rims.",
            [("sedan", "deep british racing green"), ("sedan rims", "chrome")],
        ),
    ],
)
def test_session8_third_table_wordings(text: str, expected: list[tuple[str, str]]) -> None:
    """Wordings the third held-out scene table missed (scored once; now development data)."""
    assert [(m.object, m.prompt) for m in parse(text)] == expected


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("Frame: polished steel with a satin sheen.", [("frame", "satin polished steel")]),
        ("Vase: glowing orange molten glass.", [("vase", "glowing orange molten glass")]),
        ("The vase should look like clear faceted crystal.", [("vase", "clear faceted crystal")]),
        ("The pillar is honed marble.", [("pillar", "honed marble")]),
        ("The chair is oak with a matte lacquer coat.", [("chair", "matte lacquer oak")]),
        ("The rug - thick wool.", [("rug", "thick wool")]),
        ("The lamp (the one by the window) is brushed brass.", [("lamp", "brushed brass")]),
        ("The vase is glass (frosted).", [("vase", "frosted glass")]),
        ("The handles (brushed brass) are on the doors.", [("handles", "brushed brass")]),
        (
            "The boxes are matte grey plastic, except the first one, which is red enamel.",
            [("boxes", "matte grey plastic"), ("first one", "red enamel")],
        ),
        (
            "The teapots are red enamel, but the lids are brushed steel.",
            [("teapots", "red enamel"), ("lids", "brushed steel")],
        ),
        ("The cat is sleeping.", []),
    ],
)
def test_one_reading_of_every_clause(text: str, expected: list[tuple[str, str]]) -> None:
    """Issue 30: "X with a Y sheen/coat" (unknown finish words kept), stacked adjectives in a catalogue item,
    "should look like", a participle before a material, parentheses, dashes, "except ..., which is ..."."""
    assert [(m.object, m.prompt) for m in parse(text)] == expected


def test_an_exception_without_a_look_excludes_and_one_that_names_nothing_is_reported() -> None:
    (s,) = parse_text("All the bolts are steel except the middle one.").sentences
    assert [(m.object, m.prompt, m.exclude) for m in s.mentions] == [
        ("bolts", "steel", False),
        ("middle one", "", True),
    ]
    (s,) = parse_text("The vase is glass (quite old, really, and chipped marble).").sentences
    assert [m.object for m in s.mentions] == ["vase"] and [d.reason for d in s.dropped] == [
        "an aside in parentheses names no object"
    ]


_OBJECTS = ["table", "lamp", "vase", "chairs", "boxes", "shelf", "rug", "bench", "bowl", "crates"]
_LOOKS = ["oak", "brushed steel", "red velvet", "frosted glass", "matte black plastic", "honed marble", "copper"]
_FORMS = [
    "The {o} is {m}.",
    "The {o} are {m}.",
    "The {o} should look like {m}.",
    "The {o} is made of {m}.",
    "{O}: {m}.",
    "Make the {o} {m}.",
    "The {o} is {m} with a satin finish.",
    "The {o} (the old one) is {m}.",
    "The {o} - {m}.",
]


@given(
    st.lists(
        st.tuples(st.sampled_from(_OBJECTS), st.sampled_from(_LOOKS), st.sampled_from(_FORMS)), min_size=1, max_size=5
    )
)
@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
def test_every_generated_clause_with_a_material_is_read_or_reported(clauses: list[tuple[str, str, str]]) -> None:
    """Issue 30: over generated paragraphs of the phrasings people write, every clause with a material word gives a
    mention of its object whose prompt holds that material (not even a reported miss)."""
    text = " ".join(form.format(o=o, O=o.capitalize(), m=m) for o, m, form in clauses)
    parsed = parse_text(text)
    assert len(parsed.sentences) == len(clauses), text
    for (o, m, _), sentence in zip(clauses, parsed.sentences, strict=True):
        material = m.split()[-1]
        read = [x for x in sentence.mentions if material in x.prompt.split()]
        assert read, f"{sentence.text!r}: no mention of {material!r} ({sentence.reason or 'and no reason'})"
        assert all(x.head == singular(o) or x.object.endswith(o) for x in read), (sentence.text, read)


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("Give the figure a red rubber look.", [("figure", "red rubber")]),
        ("Give the van black rubber tyres and chrome rims.", [("van tyres", "black rubber"), ("rims", "chrome")]),
        ("The table is oak and the chairs pine.", [("table", "oak"), ("chairs", "pine")]),
        (
            "The top-left strip should be gold and the bottom-right strip natural rubber.",
            [("top-left strip", "gold"), ("bottom-right strip", "natural rubber")],
        ),
        ("The proxies should be see-through light blue glass.", []),
        (
            "The small inner block should look like frosted glass (slightly blue).",
            [("small inner block", "slightly blue frosted glass")],
        ),
    ],
)
def test_blind_table_wordings(text: str, expected: list[tuple[str, str]]) -> None:
    """Wordings of the blind scene table (development data since it was scored): "give X a Y look", a verb left out
    after "and", a compound adjective, an aside of adverb and colour."""
    assert [(m.object, m.prompt) for m in parse(text)] == expected


def test_a_clause_without_a_mention_beside_one_with_is_reported() -> None:
    (s,) = parse_text("The proxies should be see-through light blue glass, and the teapots are copper.").sentences
    assert [m.object for m in s.mentions] == ["teapots"]
    assert [(d.text, d.reason) for d in s.dropped] == [
        ("The proxies should be see-through light blue glass", "no material phrase")
    ]


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        (
            "The green panels on the 4wd are olive drab, the back lights amber, and the roof rack matte black.",
            [("green panels on the 4wd", "olive drab"), ("back lights", "amber"), ("roof rack", "matte black")],
        ),
        ("The floor is an oily concrete slab.", [("floor", "oily concrete")]),
        ("The gift is a brass lamp.", [("lamp", "brass")]),
        (
            "The whole box is cast iron — the inside piece too.",
            [("whole box", "cast iron"), ("inside piece", "cast iron")],
        ),
        ("The teapot is red enamel; the lid too.", [("teapot", "red enamel"), ("lid", "red enamel")]),
        ("The table is oak - the chairs are pine.", [("table", "oak"), ("chairs", "pine")]),
    ],
)
def test_second_blind_table_wordings(text: str, expected: list[tuple[str, str]]) -> None:
    """Wordings of the second blind table (development data since it was scored): a verb left out after a comma,
    a form of a material after 'is a', 'the X too' after a dash or a semicolon."""
    assert [(m.object, m.prompt) for m in parse(text)] == expected
