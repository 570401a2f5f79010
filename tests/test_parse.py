from __future__ import annotations

import pytest

from usd_text2mat.parse import parse, singular

# (sentence, expected [(object, prompt), ...] in reading order)
CASES: list[tuple[str, list[tuple[str, str]]]] = [
    ("A worn oak table.", [("table", "worn oak")]),
    ("a worn oak table", [("table", "worn oak")]),
    ("A table made of oak.", [("table", "oak")]),
    ("The table is made from walnut.", [("table", "walnut")]),
    ("The fridge is brushed steel.", [("fridge", "brushed steel")]),
    ("Copper pots and pans.", [("pots", "copper"), ("pans", "copper")]),
    ("copper pots and pans hang above the counter", [("pots", "copper"), ("pans", "copper")]),
    ("Chairs painted pale blue.", [("chairs", "painted pale blue")]),
    ("Marble countertops with a polished finish.", [("countertops", "polished marble")]),
    (
        "The cups and plates are glossy white porcelain.",
        [("cups", "glossy white porcelain"), ("plates", "glossy white porcelain")],
    ),
    ("Copper pots hang above the counter.", [("pots", "copper")]),
    ("A sense of warmth fills the room.", []),
    ("The idea of beauty.", []),
    (
        "worn oak cabinets, a brushed steel fridge and copper pots",
        [("cabinets", "worn oak"), ("fridge", "brushed steel"), ("pots", "copper")],
    ),
    ("The kitchen has a stainless steel sink.", [("sink", "stainless steel")]),
    ("A cast iron pan sits on the stove.", [("pan", "cast iron")]),
    ("a red enamel tea kettle", [("tea kettle", "red enamel")]),
    ("The rug is red wool.", [("rug", "red wool")]),
    ("The glass is frosted.", [("glass", "frosted")]),
    ("Wooden spoons and a golden clock.", [("spoons", "wood"), ("clock", "gold")]),
    ("The walls are painted sage green.", [("walls", "painted sage green")]),
    ("oak tables, chairs and benches", [("tables", "oak"), ("chairs", "oak"), ("benches", "oak")]),
    ("A leather sofa.", [("sofa", "leather")]),
    ("The lamp is brass.", [("lamp", "brass")]),
    ("A shiny chrome faucet.", [("faucet", "shiny chrome")]),
    ("A velvet curtain hangs by the window.", [("curtain", "velvet")]),
    ("A rough concrete floor.", [("floor", "rough concrete")]),
    ("The vase is translucent jade.", [("vase", "translucent jade")]),
    ("A dull plastic bucket.", [("bucket", "dull plastic")]),
    ("The bench is weathered teak.", [("bench", "weathered teak")]),
    ("The frame is gold.", [("frame", "gold")]),
    ("A matte black ceramic mug.", [("mug", "matte black ceramic")]),
    ("The knives are stainless steel.", [("knives", "stainless steel")]),
    ("Glossy red apples sit in a wicker basket.", [("apples", "glossy red"), ("basket", "wicker")]),
    ("The shelves are made of pine.", [("shelves", "pine")]),
    ("A lacquered mahogany desk.", [("desk", "lacquered mahogany")]),
    ("Frosted glass doors.", [("doors", "frosted glass")]),
    ("The stool is brushed aluminium.", [("stool", "brushed aluminium")]),
    (
        "A polished granite counter. The sink is white porcelain.",
        [("counter", "polished granite"), ("sink", "white porcelain")],
    ),
    ("The bottles are green glass.", [("bottles", "green glass")]),
    ("A silk cushion and a wool blanket.", [("cushion", "silk"), ("blanket", "wool")]),
    ("Nothing here is described.", []),
    ("", []),
]


@pytest.mark.parametrize(("text", "expected"), CASES, ids=[c[0][:40] or "empty" for c in CASES])
def test_parse_table(text: str, expected: list[tuple[str, str]]) -> None:
    got = [(m.object, m.prompt) for m in parse(text)]
    assert got == expected


def test_spans_and_sentences() -> None:
    text = "The fridge is brushed steel. Copper pots hang above the counter."
    ms = parse(text)
    assert [m.sentence for m in ms] == [0, 1]
    assert text[ms[1].span[0] : ms[1].span[1]] == "Copper pots"
    assert ms[1].plural and ms[1].head == "pot"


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


def test_large_and_garbage_text_complete() -> None:
    assert parse("asdf qwer zxcv " * 2000) == []
    assert parse("!!! ??? ... 🙂🙂 שלום مرحبا") == []
    big = "A worn oak table. " * 5000  # ~90 kB
    assert len(parse(big)) == 5000
