"""The typed apply report (usd/apply_report.py): its JSON is the documented one, and a report read back is the
same report."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from usd_text2mat.app.apply_file import ApplyOptions, apply_file
from usd_text2mat.core.errors import InputError
from usd_text2mat.usd.apply_report import ApplyFileReport, UnmatchedRow

from ..conftest import ROOT

KITCHEN = ROOT / "samples" / "kitchen"


def test_a_written_report_reads_back_as_the_same_report(tmp_path: Path) -> None:
    text = (KITCHEN / "description.txt").read_text()
    opts = ApplyOptions(
        str(KITCHEN / "kitchen.usda"), str(tmp_path / "k.looks.usda"), text, report=str(tmp_path / "k.json")
    )
    res = apply_file(opts)
    written = json.loads((tmp_path / "k.json").read_text())
    back = ApplyFileReport.from_json_dict(written)
    assert back.to_json_dict() == written == json.loads(json.dumps(res.report.to_json_dict()))
    d = back.decisions
    assert d.bindings and d.materials and any(u.mention is None for u in d.unmatched)
    assert back.physics is not None and back.validation_errors == []  # written: validated and linted
    assert {b.material for b in d.bindings} <= {m.path for m in d.materials}


def test_a_dry_run_report_leaves_out_what_it_did_not_do(tmp_path: Path) -> None:
    text = (KITCHEN / "description.txt").read_text()
    res = apply_file(ApplyOptions(str(KITCHEN / "kitchen.usda"), None, text, dry_run=True))
    doc = res.report.to_json_dict()
    assert doc["output"] is None and not {"validation_errors", "mdl_modules", "physics", "preview", "html"} & set(doc)
    assert all(b["material"] is None for b in doc["bindings"])


def test_unmatched_rows_keep_their_two_shapes() -> None:
    sentence = UnmatchedRow(sentence=2, reason="no material phrase", text="A sense of warmth fills the room.")
    assert sentence.to_json_dict() == {
        "sentence": 2,
        "text": "A sense of warmth fills the room.",
        "reason": "no material phrase",
    }
    assert UnmatchedRow.from_json_dict(sentence.to_json_dict()) == sentence


def test_a_document_that_is_not_a_report_is_a_clear_error() -> None:
    with pytest.raises(InputError, match="apply report JSON: KeyError: 'stage'"):
        ApplyFileReport.from_json_dict({"bindings": []})
