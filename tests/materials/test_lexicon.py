"""The material lexicon (usd_text2mat.materials.lexicon) and the identity-first reading of prompts (issue 21)."""

from __future__ import annotations

import pytest

from usd_text2mat.materials import knowledge
from usd_text2mat.materials.lexicon import lexicon, neutral_words
from usd_text2mat.predictors.prompt import parse_prompt, tokens
from usd_text2mat.predictors.registry import get_predictor


def test_lexicon_has_1200_sourced_names_leading_to_knowledge_materials() -> None:
    lex = lexicon()
    kb = {e.name for e in knowledge.index_entries()}
    assert len(lex.names) >= 1200
    for name, e in lex.entries.items():
        assert e.material in kb, name
        sources = (
            "WordNet 3.1 noun",
            "WordNet 3.1 adjective",
            "curated (curated_lexicon.tsv): ",
            "refractiveindex.info catalogue: ",
        )
        assert e.source.startswith(sources), name
        assert e.kind in {"metal", "dielectric", "transparent", "pigment"}
        assert e.color is None or e.color in knowledge.colors()
    # spelling variants: British/American and hyphenated / spaced / closed
    for a, b in [("zebrawood", "zebra wood"), ("galvanized steel", "galvanised steel"), ("pink gold", "pink-gold")]:
        assert lex.entries[a] == lex.entries[b]


def test_every_lexicon_name_reads_as_itself() -> None:
    """Each name, alias and variant is read as one material name - also those holding a colour word ("pink
    gold", "silver fir", "olive wood"): the colour word is part of the name, not a colour."""
    lex = lexicon()
    colours = knowledge.colors()
    bad = []
    for name in sorted(lex.names):
        pp = parse_prompt(name)
        if pp.name not in (name, " ".join(tokens(name))) or not pp.named:  # accents folded: "wengé" is "wenge"
            bad.append(f"{name!r} read as {pp.name!r}")
        elif any(w.role == "colour" and w.words != name for w in pp.reading):
            bad.append(f"{name!r}: a colour read inside the name")
        elif pp.color not in (None, lex.entries[name].color):
            bad.append(f"{name!r}: colour {pp.color!r}")
    assert bad == []
    with_colour = [n for n in lex.names if any(w in colours for w in n.split())]
    assert len(with_colour) > 100


def test_lexicon_names_through_predict_explain() -> None:
    """Through the API as `predict --explain` shows it: the material row of the reading is the name itself, and a
    name holding a colour word keeps its material's kind."""
    lex = lexicon()
    names = sorted(lex.names)
    preds = get_predictor("retrieval").predict(names)
    for name, p in zip(names, preds, strict=True):
        assert p.explain is not None
        material = [w for w in p.explain.reading if w.role == "material"]
        assert [w.words for w in material] in ([name], [" ".join(tokens(name))]), name  # accents folded
        kind = lex.entries[name].kind
        if kind in ("metal", "transparent"):
            assert p.params.kind == kind, name


@pytest.mark.parametrize(
    ("prompt", "noun", "kind"),
    [
        ("pink gold", "gold", "metal"),
        ("green gold", "gold", "metal"),
        ("lime mortar", "cement", "dielectric"),
        ("silver fir", "pine", "dielectric"),
        ("ivory black paint", "paint", "dielectric"),
        ("14k gold", "gold", "metal"),
        ("scratched steel", "steel", "metal"),
        ("a sheet of 304 stainless steel", "stainless steel", "metal"),
        ("IKEA birch", "birch", "dielectric"),
        ("gold-plated brass", "gold", "metal"),
        ("the old copper", "copper", "metal"),
    ],
)
def test_identity_first(prompt: str, noun: str, kind: str) -> None:
    """The issue's examples: the name is read first, leftover words only modify it, neutral words never change it;
    both predictors keep the kind."""
    assert parse_prompt(prompt).noun == noun
    for name in ("retrieval", "learned"):
        p = get_predictor(name).predict([prompt])[0].params
        assert p.kind == kind, (name, prompt, p.base_metalness)
        if kind != "metal":
            assert p.specular_ior <= 2.0


def test_colours_pigments_and_finishes_are_read_from_the_leftover_words() -> None:
    assert parse_prompt("ivory black paint").color == "black"  # a pigment name is its colour
    assert parse_prompt("pink gold").color == "pink"  # implied by the name
    assert parse_prompt("dark green pink gold").color == "dark green"  # a written colour wins over the implied one
    assert parse_prompt("copper blue paint").color == "blue"  # a plain colour word before a material used as one
    assert parse_prompt("gold paint").color == "gold"  # before another material a material word is a colour
    got = parse_prompt("wet worn oak veneer")
    roles = {w.words: w.role for w in got.reading}
    assert roles == {"wet": "condition", "worn": "condition", "veneer": "form", "oak": "material"}
    assert [f.word for f in got.finishes] == ["wet", "worn"] and got.modifiers == ("wet", "worn")


@pytest.mark.parametrize(
    ("prompt", "neutral"),
    [
        ("14k gold", ["14k"]),
        ("a sheet of glass", ["a", "sheet", "of"]),
        ("10 kg of sand", ["10", "kg", "of"]),
        ("IKEA birch", ["ikea"]),
        ("Home Depot pine", ["home", "depot"]),
        ("6061-T6 aluminum", ["6061-t6"]),
        ("premium grade oak", ["premium", "grade"]),
        ("brushed steel", []),
    ],
)
def test_neutral_words(prompt: str, neutral: list[str]) -> None:
    toks = tokens(prompt)
    assert [toks[i] for i in sorted(neutral_words(toks))] == neutral


def test_a_known_name_with_a_number_is_not_neutral() -> None:
    pp = parse_prompt("light bulb 2700 k")
    assert pp.noun == "light bulb 2700 k" and not [w for w in pp.reading if w.role == "neutral"]


def test_neutral_words_do_not_reach_the_model() -> None:
    assert parse_prompt("a sheet of 14k gold").text == "gold"
    assert parse_prompt("polished brass").text == "polished brass"  # unchanged when nothing is neutral


def test_rules_first_where_the_rules_read_every_word() -> None:
    """The default model answers what the rules cannot read (an unknown adjective, an unseen noun); a prompt
    the rules read completely takes their values; the paper configuration always runs its network."""
    learned, paper, rules = (get_predictor(n) for n in ("learned", "paper", "retrieval"))
    known, unknown = "polished brass", "lustrous zorbanite"
    assert learned.predict([known])[0].explain.values_from.startswith("rules")
    assert learned.predict([known])[0].params.specular_roughness == rules.predict([known])[0].params.specular_roughness
    assert learned.predict([unknown])[0].explain.values_from == "the learned model"
    assert learned.predict(["lustrous copper"])[0].explain.values_from == "the learned model"
    assert paper.predict([known])[0].explain.values_from == "the learned model"


def test_object_words_do_not_reach_the_model() -> None:
    assert parse_prompt("a 3 mm velvet panel").text == "velvet"
    assert parse_prompt("worn leather armchair").text == "worn leather"


def test_every_lexicon_name_through_the_cli(capsys: pytest.CaptureFixture[str]) -> None:
    """The issue's wording: every lexicon name resolves to itself in `predict --explain` (the CLI, --json)."""
    import json

    from usd_text2mat.app.cli import main

    names = sorted(lexicon().names)
    assert main(["predict", *names, "--explain", "--json", "--predictor", "retrieval"]) == 0
    rows = json.loads(capsys.readouterr().out)
    read = {r["prompt"]: [w["words"] for w in r["explain"]["reading"] if w["role"] == "material"] for r in rows}
    assert [n for n in names if read[n] not in ([n], [" ".join(tokens(n))])] == []  # accents folded
