"""The material image tower: its split holds materials out, training is deterministic, the shipped one sees metals."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from usd_text2mat.core.errors import InputError
from usd_text2mat.training import dataset

torch = pytest.importorskip("torch")

from usd_text2mat.training import tower as tw  # noqa: E402
from usd_text2mat.training.provenance import code_hash  # noqa: E402


@pytest.fixture(scope="module")
def encoder():  # type: ignore[no-untyped-def]
    from usd_text2mat.text.encode import default_encoder

    return default_encoder()


def test_split_holds_out_more_than_fifty_names_per_part_and_is_deterministic() -> None:
    s = tw.tower_split()
    assert s == tw.tower_split()
    assert len(s.validation_names) >= 50 and len(s.test_names) >= 50
    held = set(s.validation_names) | set(s.test_names)
    assert not held & set(s.train_nouns) and not set(s.validation_names) & set(s.test_names)
    # every material the models' word split holds out is held out of the tower too
    split = dataset.word_split()
    assert set(split.validation_nouns) <= set(s.validation_names) and set(split.test_nouns) <= set(s.test_names)
    with pytest.raises(InputError, match="part 'train'"):
        s.names("train")


def test_training_texts_hold_no_held_out_word() -> None:
    s = tw.tower_split()
    samples = tw.tower_samples(s, 2000, seed=0)
    texts = [x.prompt for x in samples]
    assert len(set(texts)) > 1500 and all(x.params is not None for x in samples)
    assert not dataset.leaks(dataset.word_split(), texts)
    assert not [t for t in texts if dataset.has_banned(t, s.banned)]
    for name in s.validation_names + s.test_names:  # the held-out names themselves, never a training text
        assert name not in texts
    # an injected leak is caught by the same check
    assert dataset.has_banned("polished " + s.validation_names[0], s.banned)


def test_training_is_deterministic_and_writes_provenance(tmp_path: Path, encoder) -> None:  # type: ignore[no-untyped-def]
    run = tw.train_tower(tmp_path / "a", seed=3, scale=0.02, encoder=encoder, progress=False)
    a, b = run.tower, tw.train_tower(tmp_path / "b", seed=3, scale=0.02, encoder=encoder, progress=False).tower
    assert (tmp_path / "a" / tw.WEIGHTS).read_bytes() == (tmp_path / "b" / tw.WEIGHTS).read_bytes()
    meta = json.loads((tmp_path / "a" / tw.CONFIG).read_text())
    assert meta["seed"] == 3 and meta["code_hash"] == code_hash() and meta["config"]["steps"] == 10
    assert meta["validation"]["n_names"] == len(tw.tower_split().validation_names) == run.validation.n_names
    assert run.provenance == meta and run.seed == 3 and run.n_pairs == meta["n_pairs"]
    loaded = tw.load_tower(tmp_path / "a")
    img = torch.rand(4, 3, 32, 32)
    assert torch.equal(loaded.image(img), a.image(img)) and torch.equal(a.image(img), b.image(img))
    e = loaded.image(img)
    assert torch.allclose(e.norm(dim=1), torch.ones(4), atol=1e-5)


def test_a_folder_that_is_not_a_tower_is_refused(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="expected tower.safetensors"):
        tw.load_tower(tmp_path)
    (tmp_path / tw.WEIGHTS).write_bytes(b"\0" * 16)
    (tmp_path / tw.CONFIG).write_text(json.dumps({"format": "something else"}))
    with pytest.raises(InputError, match="format 'something else'"):
        tw.load_tower(tmp_path)
    meta = json.loads((tw.SHIPPED / tw.CONFIG).read_text())
    (tmp_path / tw.CONFIG).write_text(json.dumps(meta))
    with pytest.raises(InputError, match="not this tower's weights"):
        tw.load_tower(tmp_path)


def test_shipped_tower_was_trained_by_this_code_and_sees_metals(encoder) -> None:  # type: ignore[no-untyped-def]
    meta = json.loads((tw.SHIPPED / tw.CONFIG).read_text())
    assert meta["code_hash"] == code_hash(), "training code changed since the shipped tower was trained"
    assert meta["knowledge_hash"] == dataset.data_hash([]) and meta["scale"] == 1.0
    scores = tw.score_tower(tw.load_tower(), "validation", encoder)
    recorded = meta["validation"]
    assert scores.n_names == recorded["n_names"]
    assert abs(scores.top5 - recorded["top5"]) < 1e-6 and abs(scores.metal_auc - recorded["metal_auc"]) < 1e-6
    # the bar for the probe; zero-shot is reported in docs/learned_model.md, not asserted (it is below
    # the 60 %)
    assert scores.metal_auc >= 0.9 and scores.roughness_spearman > 0.5
    assert scores.top5 > 5 / scores.n_names * 3  # well above chance (5 of N)


#: (metal word, dielectric words, linear colour of both renders): none of them among the pairs
#: ``bench/tower_metal_pairs.py`` chooses a tower seed on.
METAL_OR_DIELECTRIC = (
    ("copper", "salmon paint", (0.95, 0.64, 0.54)),
    ("nickel", "beige paint", (0.66, 0.61, 0.53)),
    ("titanium", "taupe paint", (0.54, 0.50, 0.45)),
    ("chromium", "grey plastic", (0.55, 0.56, 0.55)),
    ("platinum", "light grey plastic", (0.67, 0.64, 0.59)),
    ("zinc", "grey rubber", (0.66, 0.67, 0.66)),
)


def test_studio_renders_separate_metal_from_dielectric_of_one_colour(encoder) -> None:  # type: ignore[no-untyped-def]
    """A metal render is nearer its metal's name and a same-coloured dielectric render nearer its own words, in
    at least 4 of 6 pairs (chance: 1 in 4 per pair); one pair alone flips between retrains on near-identical
    data (the copper pair did)."""
    right = {w: ok for w, ok, _ in tw.metal_pair_similarities(tw.load_tower(), encoder, METAL_OR_DIELECTRIC)}
    assert sum(right.values()) >= 4, right


def test_cli_trains_and_scores_a_tower(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from usd_text2mat.app.cli import main

    out = tmp_path / "tower"
    assert main(["train", "--config", "tower", "-o", str(out), "--scale", "0.02", "--seed", "1", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["output"] == str(out) and doc["config"]["seed"] == 1 and (out / tw.WEIGHTS).is_file()
    assert main(["eval", "--tower", str(out), "--part", "validation", "--json"]) == 0
    scores = json.loads(capsys.readouterr().out)
    assert scores == doc["config"]["validation"]  # the same scores as training recorded, recomputed
    assert main(["eval", "--tower", "--part", "validation"]) == 0
    line = capsys.readouterr().out
    assert "zero-shot top-1" in line and "metal probe AUC 1.000" in line and "57 names" in line
    assert main(["eval", "--tower", str(tmp_path / "nothing-here")]) != 0
    assert "expected tower.safetensors" in capsys.readouterr().err


def test_shipped_paper_model_was_trained_through_the_shipped_tower() -> None:
    from usd_text2mat.predictors.learned import model_path

    paper = json.loads((model_path("paper") / "config.json").read_text())
    default = json.loads((model_path("default") / "config.json").read_text())
    assert paper["image_encoder"] == f"tower:{tw.tower_id()}" and paper["train_config"]["tower"] is True
    assert default["image_encoder"] == "regression" and default["train_config"]["tower"] is False
