"""The matcher's rules on small stages, and its thresholds on labelled names from real assets."""

from __future__ import annotations

from pathlib import Path

import pytest
from pxr import Usd

from usd_text2mat.text.encode import default_encoder
from usd_text2mat.text.paragraph import parse
from usd_text2mat.usd.layers import new_stage
from usd_text2mat.usd.match import BIND_THRESHOLD, NEAR_THRESHOLD, match_mentions
from usd_text2mat.usd.match.rules import PART_OF
from usd_text2mat.usd.match.scores import head_score, mention_terms
from usd_text2mat.usd.naming import describes_look, name_head, name_words, prim_head, sibling_variants

from ..helpers import cube_mesh

PAIRS = Path(__file__).resolve().parents[1] / "data" / "name_pairs.tsv"


def _stage(*paths: str) -> Usd.Stage:
    stage, _ = new_stage()
    for p in paths:
        cube_mesh(stage, p)
    return stage


def _matched(stage: Usd.Stage, text: str) -> list[str]:
    return sorted(m.prim for m in match_mentions(stage, parse(text), default_encoder()).matches)


def _pair_score(enc: object, word: str, name: str) -> float:
    """How the matcher reads a mention head against a prim name: its head (:func:`prim_head`: a name that only
    describes a look has none), the mention's own head (:func:`mention_terms`: "headlight" is a light), and a
    part word never binding its whole (``PART_OF``: "tyre" is not the wheel)."""
    head = prim_head(name)
    mhead, _ = mention_terms(word, ())
    if not head or (mhead in PART_OF and PART_OF[mhead][0] == head):
        return 0.0
    v = enc.encode([mhead, head])  # type: ignore[attr-defined]
    return head_score(mhead, head, float(v[0] @ v[1]))[0]


def test_thresholds_separate_name_pairs() -> None:
    """No non-match reaches BIND_THRESHOLD on the labelled names; at least 95 % of the matches do (the rows
    include usd-wg Car Kit, pyramid, bolt and teapot-layout names: look names, part words, positions)."""
    rows = [ln.split("\t") for ln in PAIRS.read_text(encoding="utf-8").splitlines() if ln and not ln.startswith("#")]
    assert len(rows) >= 110
    enc = default_encoder()
    tp = fp = fn = 0
    misses = []
    for word, name, label in rows:
        hit = _pair_score(enc, word, name) >= BIND_THRESHOLD
        tp, fp, fn = tp + (hit and label == "1"), fp + (hit and label == "0"), fn + (not hit and label == "1")
        if hit != (label == "1"):
            misses.append((word, name, label))
    assert fp == 0 and tp / (tp + fn) >= 0.95, (tp, fp, fn, misses)
    assert NEAR_THRESHOLD < BIND_THRESHOLD


def test_name_words_and_heads() -> None:
    assert name_words("Refridgerator_1") == ("refridgerator",)
    assert name_words("DiningTable_grp") == ("dining", "table")
    assert name_words("pCube1") == ("cube",) and name_words("Mesh_012") == () and name_words("geo_hi") == ()
    assert name_words("Tyre_FL") == ("tyre",)  # position codes are not words
    assert name_head(name_words("wheelWideAsset")) == "wheel" and name_head(name_words("CupCBlue_1")) == "cup"
    # after a position word the next word is the noun, though "light" is also a finish and a colour word
    assert name_head(name_words("_4_frontLightMax")) == "light" and name_head(name_words("_5_backLightMax")) == "light"
    assert name_head(name_words("FrontDoor")) == "door" and name_head(name_words("CounterTop")) == "top"


def test_plate_does_not_bind_plane_and_is_reported_as_near_miss_or_absent() -> None:
    stage = _stage("/World/Plane", "/World/Table_1")
    rep = match_mentions(stage, parse("The plates are white porcelain."), default_encoder())
    assert rep.matches == []
    assert rep.unmatched[0].mention is not None and "plate" in rep.unmatched[0].reason


def test_near_miss_is_reported_not_bound() -> None:
    stage = _stage("/World/Stool_1")
    rep = match_mentions(stage, parse("The chair is oak."), default_encoder())
    assert rep.matches == [] and rep.unmatched[0].reason.startswith("near miss only: 'Stool_1'")
    assert rep.unmatched[0].nearest[0][0] == "/World/Stool_1"


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("The upstairs lamps are brass.", ["/World/Upstairs_grp/Lamp_1", "/World/Upstairs_grp/Lamp_2"]),
        ("The guest-room chairs are red velvet.", ["/World/GuestRoom_grp/Chair_1"]),
        ("The red team's helmets are matte carbon fibre.", ["/World/RedTeam/Helmet"]),
        ("The lamps are brass.", sorted(
            ["/World/Upstairs_grp/Lamp_1", "/World/Upstairs_grp/Lamp_2", "/World/Downstairs_grp/Lamp_1"]
        )),
    ],
)  # fmt: skip
def test_qualifiers_resolve_through_group_names(text: str, expected: list[str]) -> None:
    stage = _stage(
        "/World/Upstairs_grp/Lamp_1",
        "/World/Upstairs_grp/Lamp_2",
        "/World/Downstairs_grp/Lamp_1",
        "/World/GuestRoom_grp/Chair_1",
        "/World/Kitchen_grp/Chair_1",
        "/World/RedTeam/Helmet",
        "/World/BlueTeam/Helmet",
    )
    assert _matched(stage, text) == expected


def test_singular_mention_in_several_groups_is_ambiguous() -> None:
    stage = _stage("/World/Upstairs_grp/Lamp_1", "/World/Downstairs_grp/Lamp_1", "/World/Hall_grp/Lamp_1")
    rep = match_mentions(stage, parse("The lamp is brass."), default_encoder())
    assert rep.matches == [] and rep.unmatched[0].reason.startswith("ambiguous: 3 prims in 3 groups")


def test_collective_nouns_bind_the_components_of_the_group() -> None:
    from pxr import Kind

    stage = _stage("/World/ChessSet/Pawn_1/Geom", "/World/ChessSet/Rook_1/Geom", "/World/Table/Top")
    for p in ("/World/ChessSet/Pawn_1", "/World/ChessSet/Rook_1"):
        Usd.ModelAPI(stage.GetPrimAtPath(p)).SetKind(Kind.Tokens.component)
    assert _matched(stage, "The chess pieces are made of wenge.") == [
        "/World/ChessSet/Pawn_1",
        "/World/ChessSet/Rook_1",
    ]
    rep = match_mentions(stage, parse("The garden furniture is teak."), default_encoder())
    assert rep.matches == [] and "no group named like 'garden'" in rep.unmatched[0].reason


def test_component_wins_over_its_own_mesh() -> None:
    from pxr import Kind

    stage = _stage("/World/Chair_1/Geom/Chair", "/World/Chair_1/Geom/Cushion")
    Usd.ModelAPI(stage.GetPrimAtPath("/World/Chair_1")).SetKind(Kind.Tokens.component)
    assert _matched(stage, "The chair is oak.") == ["/World/Chair_1"]
    assert _matched(stage, "The chair cushion is red velvet.") == ["/World/Chair_1/Geom/Cushion"]


def test_prim_heads_as_a_td_reads_them() -> None:
    """Issue 22: in Kind_Qualifier names the kind is the head - a lone side word, a No/With segment, or a variant
    whose last word the siblings share; "Table_Top" keeps its part."""
    pyramids = ["Pyramid_NoCreases", "Pyramid_EdgeCreases", "Pyramid_CornerCreases"]
    assert [prim_head(n, sibling_variants(pyramids)) for n in pyramids] == ["pyramid"] * 3
    assert prim_head("Chair_Left") == "chair" and prim_head("Cup_WithLid") == "cup"
    assert prim_head("Table_Top", sibling_variants(["Table_Top", "Table_Leg"])) == "top"
    assert prim_head("_4_frontLightMax") == "light" and prim_head("KitchenTable_1") == "table"


def test_pyramids_bind_their_groups() -> None:
    stage = _stage("/World/Pyramid_NoCreases/geo/shape", "/World/Pyramid_EdgeCreases/geo/shape")
    both = ["/World/Pyramid_EdgeCreases", "/World/Pyramid_NoCreases"]
    assert _matched(stage, "The pyramids are matte plaster.") == both
    assert _matched(stage, "The pyramid without creases is marble.") == ["/World/Pyramid_NoCreases"]


def test_a_qualifier_every_candidate_shares_carries_no_information() -> None:
    """Issue 22: in Pixar's Kitchen Set every prim sits under Kitchen_set; "the kitchen table" is KitchenTable_1
    (its own name says kitchen), not FoldingTable_1 as well."""
    stage = _stage(
        "/Kitchen_set/Props_grp/North_grp/KitchenTable_1/Geom/Table",
        "/Kitchen_set/Props_grp/West_grp/FoldingTable_1/Geom/Table",
        "/Kitchen_set/Props_grp/North_grp/Chair_1/Geom/Chair",
    )
    got = _matched(stage, "The kitchen table is worn oak.")
    assert got and all("KitchenTable_1" in p for p in got), got


def test_look_names_are_no_parts_and_lamps_have_sides() -> None:
    """Issue 22: Car-Kit-style meshes named by their look (`_9_greyLightMax`) are no lights; "tail lights" are the
    back lights and "headlights" the front lights."""
    assert describes_look(name_words("_9_greyLightMax")) and describes_look(name_words("Material_003"))
    assert not describes_look(name_words("_4_frontLightMax")) and not describes_look(name_words("wheelNormal"))
    stage = _stage("/Car/geo/_4_frontLightMax", "/Car/geo/_5_backLightMax", "/Car/geo/_9_greyLightMax")
    assert _matched(stage, "The tail lights are red glass.") == ["/Car/geo/_5_backLightMax"]
    assert _matched(stage, "The headlights are clear glass.") == ["/Car/geo/_4_frontLightMax"]


def test_part_words_bind_the_parts_of_their_whole_never_the_whole() -> None:
    """Issue 22: "tyres" and "rims" are parts of a wheel: with the wheel's parts named by their look (Car Kit), the
    tyre is the darkest, the rim the lightest; neither binds the whole wheel."""
    wheels = [f"/Car/wheel{i}/geo/wheelNormal" for i in (1, 2)]
    stage = _stage(*(f"{w}/_{n}" for w in wheels for n in ("1_greyMediumMax", "2_greyLightMax")))
    assert _matched(stage, "The tyres are black rubber.") == [f"{w}/_1_greyMediumMax" for w in wheels]
    assert _matched(stage, "The rims are polished chrome.") == [f"{w}/_2_greyLightMax" for w in wheels]
    assert _matched(stage, "The wheels are brushed aluminium.") != []


def test_a_qualifier_names_the_prim_when_the_head_names_none() -> None:
    """ "the box walls": no prim is a wall, the group named box is; "the back wall": the prim named back."""
    stage = _stage("/World/box/front", "/World/box/back", "/World/ball")
    assert _matched(stage, "The box walls are white plaster.") == ["/World/box"]
    assert _matched(stage, "The back wall is red.") == ["/World/box/back"]
    assert _matched(_stage("/World/RedBox"), "The red walls are white plaster.") == []  # a colour is never the head


def test_drive_codes_are_name_words() -> None:
    assert name_words("_4wd") == ("4wd",) and name_words("Truck_4x4_body") == ("truck", "4x4", "body")


def test_ordinals_and_positions_pick_one_of_several_and_exceptions_exclude() -> None:
    """Issue 30: "first", "last", "middle" pick in reading order, "left"/"right"/"top" by the bounds' centres;
    "except the first one, which is red enamel" restyles the first box only; "except the middle one" keeps it out."""
    from usd_text2mat import apply_text

    stage = _stage()
    for i in range(3):
        cube_mesh(stage, f"/World/Box_{i + 1}", offset=(2.0 * i, 0, 0))
    text = "The boxes are matte grey plastic, except the first one, which is red enamel."
    got = {r.prim: r.prompt for r in apply_text(stage, text, predictor="retrieval", dry_run=True).rows}
    assert got == {
        "/World/Box_1": "red enamel",
        "/World/Box_2": "matte grey plastic",
        "/World/Box_3": "matte grey plastic",
    }
    assert _matched(stage, "The last box is oak.") == ["/World/Box_3"]
    assert _matched(stage, "The left box is oak.") == ["/World/Box_1"]
    assert _matched(stage, "The rightmost box is oak.") == ["/World/Box_3"]
    got = {r.prim for r in apply_text(stage, "All the boxes are steel except the middle one.", dry_run=True).rows}
    assert got == {"/World/Box_1", "/World/Box_3"}
    report = match_mentions(stage, parse("The top box is oak."), default_encoder())
    assert not report.matches and report.unmatched[0].reason.startswith("ambiguous: 'top' does not tell 3 prims")


def test_two_exceptions_in_a_paragraph_are_both_applied_and_an_exact_name_in_two_groups_is_ambiguous() -> None:
    """Review findings: a second "except the middle one" was taken for a repeat of the first; a two-word mention
    that is a prim's name in two groups bound both."""
    from usd_text2mat import apply_text

    stage = _stage()
    for kind in ("Chair", "Table"):
        for i in range(3):
            cube_mesh(stage, f"/World/{kind}_{i + 1}", offset=(2.0 * i, 3.0 if kind == "Table" else 0.0, 0))
    text = "The chairs are red oak except the middle one. The tables are brushed steel except the middle one."
    got = {r.prim for r in apply_text(stage, text, predictor="retrieval", dry_run=True).rows}
    assert "/World/Chair_2" not in got and "/World/Table_2" not in got and len(got) == 4, got
    stage = _stage("/World/Kitchen/DiningTable", "/World/Hall/DiningTable")
    report = match_mentions(stage, parse("The dining table is oak."), default_encoder())
    assert not report.matches and report.unmatched[0].reason.startswith("ambiguous"), report.unmatched
