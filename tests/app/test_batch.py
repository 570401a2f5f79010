"""batch: manifests are checked up front; jobs run in parallel (process pool, Dask); failures are isolated."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from usd_text2mat.app.batch import load_manifest, run_jobs
from usd_text2mat.app.cli import main

ROOT = Path(__file__).resolve().parents[2]
KITCHEN = ROOT / "samples" / "kitchen"


@pytest.fixture()
def kitchen(tmp_path: Path) -> Path:
    dst = tmp_path / "kitchen"
    shutil.copytree(KITCHEN, dst)
    return dst


def _manifest(tmp_path: Path, kitchen: Path) -> Path:
    jobs = [
        {"stage": str(kitchen / "kitchen.usda"), "text": "the fridge is brushed steel", "output": "out/a.usda"},
        {"stage": str(kitchen / "kitchen.usda"), "text_file": str(kitchen / "description.txt"), "output": "out/b.usda",
         "report": "out/b.json"},
        {"stage": str(tmp_path / "missing.usda"), "text": "copper pots", "output": "out/c.usda"},
    ]  # fmt: skip
    (tmp_path / "out").mkdir()
    m = tmp_path / "jobs.json"
    m.write_text(json.dumps(jobs))
    return m


@pytest.mark.parametrize(
    ("content", "suffix", "message"),
    [
        ("{not json", ".json", "invalid JSON"),
        ("[]", ".json", "no jobs"),
        ('[{"stage": "a.usda", "output": "b.usda"}]', ".json", "exactly one of 'text' or 'text_file'"),
        ('[{"stage": "a.usda", "text": "x", "output": "o.usda"}, {"stage": "b.usda", "text": "y", "output": "o.usda"}]',
         ".json", "also job 1"),
        ('[{"stage": "a.usda", "text": "x", "output": "o.usda", "colour": "red"}]', ".json", "unknown field"),
        ("stage,text\na.usda,copper\n", ".csv", "'output' is missing"),
    ],
)  # fmt: skip
def test_bad_manifests(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], content: str, suffix: str, message: str
) -> None:
    m = tmp_path / f"jobs{suffix}"
    m.write_text(content)
    assert main(["batch", str(m)]) == 4
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1 and "Traceback" not in err
    assert main(["batch", str(tmp_path / "absent.json")]) == 3


def test_csv_manifest_paths_are_relative_to_it(tmp_path: Path) -> None:
    m = tmp_path / "jobs.csv"
    m.write_text("stage,text,output,assign\nscenes/a.usda,copper pots,out/a.usda,/World/A=brass;/World/B=oak\n")
    (job,) = load_manifest(m)
    assert job.stage == str(tmp_path / "scenes/a.usda") and job.output == str(tmp_path / "out/a.usda")
    assert job.assign == ("/World/A=brass", "/World/B=oak")


def test_process_pool_isolates_a_failing_job(tmp_path: Path, kitchen: Path, capsys: pytest.CaptureFixture[str]) -> None:
    m = _manifest(tmp_path, kitchen)
    code = main(["batch", str(m), "--jobs", "2", "--json"])
    doc = json.loads(capsys.readouterr().out)
    assert code == 12
    assert [j["ok"] for j in doc["jobs"]] == [True, True, False]
    assert doc["jobs"][2]["exit_code"] == 3 and "does not exist" in doc["jobs"][2]["error"]
    assert (tmp_path / "out/a.usda").is_file() and (tmp_path / "out/b.json").is_file()
    assert not (tmp_path / "out/c.usda").exists()
    assert doc["jobs"][1]["bindings"] >= 15


@pytest.mark.slow
def test_dask_local_cluster_runs_the_same_jobs(tmp_path: Path, kitchen: Path) -> None:
    distributed = pytest.importorskip("distributed")
    jobs = load_manifest(_manifest(tmp_path, kitchen))
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        results = run_jobs(jobs, dask=cluster.scheduler_address, progress=False)
    assert [r.ok for r in results] == [True, True, False]
    assert results[1].bindings >= 15 and (tmp_path / "out/b.usda").is_file()
