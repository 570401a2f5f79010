"""Bad input, faults and untrusted files: every case gives its documented exit code, one ``Error:`` line,
no traceback, no partial output and unchanged inputs (``docs/hardening.md`` lists the same cases)."""

from __future__ import annotations

import errno
import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from usd_text2mat.app.cli import main
from usd_text2mat.core.params import PARAM_FIELDS, MaterialParams, MaterialPrediction

from ..conftest import ROOT, tree_digest
from ..helpers import instanced_stage

KITCHEN = ROOT / "samples" / "kitchen"
BIN = Path(sys.executable).parent / "usd-text2mat"


@pytest.fixture()
def inputs(tmp_path: Path) -> dict[str, str]:
    """A folder of good and bad inputs; the test checks none of them changes."""
    d = tmp_path / "in"
    d.mkdir()
    good = instanced_stage(d / "good.usda")
    (d / "afile").write_text("x")
    (d / "empty.usda").write_bytes(b"")
    (d / "corrupt.usda").write_text('#usda 1.0\ndef Xform "A" {{{ nope')
    from pxr import Sdf

    crate = d / "good.usdc"
    layer = Sdf.Layer.FindOrOpen(str(good))  # keep a strong reference while exporting
    assert layer.Export(str(crate))
    (d / "truncated.usdc").write_bytes(crate.read_bytes()[: crate.stat().st_size // 2])
    (d / "stage.txt").write_text(good.read_text())
    (d / "broken_refs.usda").write_text(
        "\n".join(
            [
                "#usda 1.0",
                '(defaultPrim = "World")',
                'def Xform "World" {',
                '  def Xform "Chair_0" (references = @./missing_asset.usda@) {}',
                '  def Cube "Box" {}',
                "}",
                "",
            ]
        )
    )
    (d / "latin1.txt").write_bytes("chaise en chêne".encode("latin-1"))
    (d / "big.txt").write_text("The chair is oak. " * (2 * 1024 * 1024 // 18))  # just under 2 MiB
    (d / "huge.txt").write_bytes(b"a" * (3 * 1024 * 1024))
    (d / "text.txt").write_text("The box is polished brass.")
    return {
        "{in}": str(d),
        "{good}": str(good),
        "{out}": str(tmp_path / "out"),
    }


SUCCESS = 0
#: (case, argv, exit code, text in the Error line). "{out}" is an empty folder for outputs.
MATRIX = [
    # missing file
    ("predict: n/a", ["predict", "oak"], SUCCESS, None),
    ("assign: missing stage", ["assign", "{in}/none.usda", "--assign", "/World=oak", "-o", "{out}/o.usda"], 3, "does not exist"),
    ("apply: missing stage", ["apply", "{in}/none.usda", "--text", "oak chairs", "-o", "{out}/o.usda"], 3, "does not exist"),
    ("apply: missing text file", ["apply", "{good}", "--text-file", "{in}/none.txt", "-o", "{out}/o.usda"], 3, "does not exist"),
    ("validate: missing stage", ["validate", "{in}/none.usda"], 3, "does not exist"),
    ("preview: missing stage", ["preview", "{in}/none.usda", "-o", "{out}/o.png"], 3, "does not exist"),
    ("batch: missing manifest", ["batch", "{in}/none.json"], 3, "does not exist"),
    # a directory instead of a file
    ("assign: directory", ["assign", "{in}", "--assign", "/World=oak", "-o", "{out}/o.usda"], 3, "is a directory"),
    ("apply: directory text file", ["apply", "{good}", "--text-file", "{in}", "-o", "{out}/o.usda"], 3, "is a directory"),
    ("validate: directory", ["validate", "{in}"], 3, "is a directory"),
    ("preview: directory", ["preview", "{in}", "-o", "{out}/o.png"], 3, "is a directory"),
    ("batch: directory", ["batch", "{in}"], 4, "not a file"),
    # empty file
    ("assign: empty stage", ["assign", "{in}/empty.usda", "--assign", "/World=oak", "-o", "{out}/o.usda"], 4, "is empty"),
    ("validate: empty stage", ["validate", "{in}/empty.usda"], 4, "is empty"),
    ("preview: empty stage", ["preview", "{in}/empty.usda", "-o", "{out}/o.png"], 4, "is empty"),
    # corrupt .usda, truncated .usdc
    ("apply: corrupt usda", ["apply", "{in}/corrupt.usda", "--text", "oak chairs", "-o", "{out}/o.usda"], 4, "could not be parsed"),
    ("validate: corrupt usda", ["validate", "{in}/corrupt.usda"], 4, "could not be parsed"),
    ("assign: truncated usdc", ["assign", "{in}/truncated.usdc", "--assign", "/World=oak", "-o", "{out}/o.usda"], 4, "could not be parsed"),
    ("preview: truncated usdc", ["preview", "{in}/truncated.usdc", "-o", "{out}/o.png"], 4, "could not be parsed"),
    # wrong extension
    ("assign: wrong extension", ["assign", "{in}/stage.txt", "--assign", "/World=oak", "-o", "{out}/o.usda"], 4, "expected a file ending in"),
    ("material: wrong output extension", ["material", "oak", "-o", "{out}/o.txt"], 6, "expected a file ending in"),
    ("preview: wrong output extension", ["preview", "{good}", "-o", "{out}/o.jpg"], 6, "expected a file ending in"),
    ("swatch: wrong output extension", ["swatch", "oak", "-o", "{out}/o.usda"], 6, "expected a file ending in"),
    # composition errors: a warning, and the run goes on
    ("assign: composition errors", ["assign", "{in}/broken_refs.usda", "--assign", "/World/Box=oak", "-o", "{out}/o.usda"], SUCCESS, None),
    ("validate: composition errors", ["validate", "{in}/broken_refs.usda"], 8, None),  # reports the broken reference
    # an output whose parent is a file; an output equal to an input
    ("material: parent is a file", ["material", "oak", "-o", "{in}/afile/o.usda"], 6, "is a file"),
    ("apply: parent is a file", ["apply", "{good}", "--text", "oak chairs", "-o", "{in}/afile/o.usda"], 6, "is a file"),
    ("train: output is a file", ["train", "-o", "{in}/afile", "--scale", "0.01"], 6, "is a file"),
    ("assign: output is the input", ["assign", "{good}", "--assign", "/World=oak", "-o", "{good}"], 6, "same file as an input"),
    ("apply: report is the input", ["apply", "{good}", "--text", "oak chairs", "-o", "{out}/o.usda", "--report", "{good}"], 6, "expected a file ending in"),
    ("material: --mdl-dir outside the output folder", ["material", "oak", "-o", "{out}/o.usda", "--mdl-dir", "{in}/../mdl"], 6, "outside the output layer"),
    # text files
    ("apply: non-UTF-8 text", ["apply", "{good}", "--text-file", "{in}/latin1.txt", "-o", "{out}/o.usda"], 4, "not UTF-8"),
    ("apply: 3 MiB text", ["apply", "{good}", "--text-file", "{in}/huge.txt", "-o", "{out}/o.usda"], 4, "at most 2 MiB"),
    # prompts
    ("predict: only punctuation", ["predict", "?!...;"], 4, "has no words"),
    ("material: only punctuation", ["material", "?!?", "-o", "{out}/o.usda"], 4, "has no words"),
    ("predict: emoji and right-to-left", ["predict", "🙂 زجاج مصقول"], SUCCESS, None),
    ("material: emoji and right-to-left", ["material", "🙂 زجاج", "שיש", "-o", "{out}/o.usda"], SUCCESS, None),
    ("predict: 1,001 characters", ["predict", "oak " * 251], 4, "at most 1000"),
    # prim-path injection and USD keywords
    ("assign: parent traversal", ["assign", "{good}", "--assign", "/World/../World=oak", "-o", "{out}/o.usda"], 4, "absolute prim path"),
    ("assign: property path", ["assign", "{good}", "--assign", "/World.visibility=oak", "-o", "{out}/o.usda"], 4, "absolute prim path"),
    ("assign: relative path", ["assign", "{good}", "--assign", "World=oak", "-o", "{out}/o.usda"], 4, "absolute prim path"),
    ("material: USD keywords as prompts", ["material", "def", "over", "class", "None", "rel", "-o", "{out}/o.usda"], SUCCESS, None),
]  # fmt: skip


@pytest.mark.parametrize(("case", "argv", "code", "needle"), MATRIX, ids=[m[0] for m in MATRIX])
def test_bad_input_matrix(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, inputs: dict[str, str], case: str, argv: list[str],
    code: int, needle: str | None,
) -> None:  # fmt: skip
    out = Path(inputs["{out}"])
    out.mkdir()
    before = tree_digest(Path(inputs["{in}"]))
    args = []
    for a in argv:
        for k, v in inputs.items():
            a = a.replace(k, v)
        args.append(a)
    got = main(args)
    stdout, err = capsys.readouterr()
    assert "Traceback" not in err and "Traceback" not in stdout
    errors = [ln for ln in err.splitlines() if ln.startswith("Error:")]
    assert got == code, f"{case}: exit {got}, stderr: {err}"
    if code == SUCCESS:
        assert not errors, err
    elif needle is None:  # a report, not an error (validate's exit 8 lists findings on stdout)
        assert not errors and stdout.strip(), (stdout, err)
    else:
        assert len(errors) == 1 and needle in errors[0], err
        assert not any(out.iterdir()), f"{case}: partial output {list(out.iterdir())}"  # nothing written
        assert not list(Path(inputs["{in}"]).glob(".*.tmp")), "a temporary file was left behind"
    assert tree_digest(Path(inputs["{in}"])) == before, f"{case}: an input changed"


def test_composition_errors_are_warnings(capsys: pytest.CaptureFixture[str], inputs: dict[str, str]) -> None:
    Path(inputs["{out}"]).mkdir()
    code = main(
        [
            "assign",
            f"{inputs['{in}']}/broken_refs.usda",
            "--assign",
            "/World/Box=oak",
            "-o",
            f"{inputs['{out}']}/o.usda",
        ]
    )
    err = capsys.readouterr().err
    assert code == 0 and "Warning:" in err and "missing_asset" in err


@pytest.mark.parametrize("command", ["assign", "apply", "preview", "validate"])
def test_usd_warnings_are_ours_and_said_once(
    capfd: pytest.CaptureFixture[str], inputs: dict[str, str], command: str
) -> None:
    """USD's own warnings reach stderr once each in our format: no raw 'Warning: in _ReportErrors at line ...
    of stage.cpp' lines (one per composed stage), no noise about the Omniverse MDL modules we reference."""
    out, stage = inputs["{out}"], f"{inputs['{in}']}/broken_refs.usda"
    Path(out).mkdir()
    argv, expected = {
        "assign": (["assign", stage, "--assign", "/World/Box=oak", "-o", f"{out}/o.usda"], 0),
        "apply": (["apply", stage, "--text", "the box is oak", "-o", f"{out}/o.usda", "--preview", f"{out}/o.png"], 0),
        "preview": (["preview", stage, "-o", f"{out}/p.png"], 0),
        "validate": (["validate", stage], 8),  # the missing reference is a finding
    }[command]
    code = main(argv)
    err = capfd.readouterr().err  # file-descriptor level: USD's C++ diagnostics would show here
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert code == expected and lines, err
    assert not any(ln.startswith("Warning: in ") for ln in lines), err
    assert "OmniSurface.mdl" not in err and "OmniPBR.mdl" not in err, err
    assert sum("missing_asset" in ln for ln in lines) == 1, err


@pytest.mark.slow
def test_two_megabyte_paragraph_completes(capsys: pytest.CaptureFixture[str], inputs: dict[str, str]) -> None:
    """A 2 MiB paragraph (about 116,000 sentences) is parsed and applied; repeated mentions are merged."""
    Path(inputs["{out}"]).mkdir()
    code = main(
        [
            "apply",
            inputs["{good}"],
            "--text-file",
            f"{inputs['{in}']}/big.txt",
            "-o",
            f"{inputs['{out}']}/o.usda",
            "--json",
        ]
    )
    doc = json.loads(capsys.readouterr().out)
    assert code == 0 and len(doc["materials"]) == 1
    assert doc["repeated_mentions"] == 2 * 1024 * 1024 // 18 - 1 and doc["conflicts"] == []
    assert {b["prompt"] for b in doc["bindings"]} == {"oak"} and len(doc["bindings"]) == 2  # good.usda: 2 chairs


def test_ten_thousand_prompts(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    prompts = [
        f"{a} {n}" for a in ("shiny", "matte", "worn", "red", "dark") for n in ("oak", "brass", "glass", "velvet")
    ]
    argv = [prompts[i % len(prompts)] for i in range(10_000)]
    assert main(["predict", *argv, "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert len(out) == 10_000 and out[0]["prompt"] == argv[0] and out[-1]["prompt"] == argv[-1]
    assert main(["material", *argv, "-o", str(tmp_path / "o.usda")]) == 0
    capsys.readouterr()


def test_full_disk_leaves_no_file(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import usd_text2mat.usd.layers as layers

    def full(fd: int) -> None:
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(layers.os, "fsync", full)
    code = main(["material", "oak", "-o", str(tmp_path / "o.usda")])
    err = capsys.readouterr().err
    assert code == 6 and "no space left on device" in err.lower() and err.count("Error:") == 1
    assert list(tmp_path.iterdir()) == []  # neither the layer nor its temporary file


# ------------------------------------------------------------------------------------------- determinism
def test_same_inputs_give_byte_identical_layers(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    outs = []
    for i in range(2):
        out = tmp_path / f"run{i}" / "kitchen.looks.usda"
        out.parent.mkdir()
        code = main(["apply", str(KITCHEN / "kitchen.usda"), "--text-file", str(KITCHEN / "description.txt"),
                     "-o", str(out), "--report", str(out.with_suffix(".json"))])  # fmt: skip
        assert code == 0
        outs.append(out)
    capsys.readouterr()
    a, b = (o.read_bytes() for o in outs)
    assert a == b  # no timestamps or absolute paths in the layer
    assert outs[0].with_suffix(".json").read_text().replace("run0", "runX") == outs[1].with_suffix(
        ".json"
    ).read_text().replace("run1", "runX")


# --------------------------------------------------------------------------------------- interrupted writes
def test_killed_mid_write_leaves_old_file_or_none(tmp_path: Path) -> None:
    """SIGKILL a process that is rewriting an output in a loop: the file is always a complete old or new one."""
    out = tmp_path / "o.usda"
    script = "\n".join(
        [
            "import sys; from pathlib import Path; from usd_text2mat.core.files import atomic_write_bytes",
            "p = Path(sys.argv[1]); i = 0",
            "while True:",
            "    i += 1",
            "    body = f'#usda 1.0\\n# generation {i}\\n' + 'x' * 4_000_000 + '\\n# end\\n'",
            "    atomic_write_bytes(p, body.encode())",
        ]
    )
    for delay in (0.3, 0.55, 0.8):
        proc = subprocess.Popen([sys.executable, "-c", script, str(out)])
        time.sleep(delay)
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait()
        if out.exists():
            data = out.read_bytes()
            assert data.startswith(b"#usda 1.0") and data.endswith(b"# end\n"), "a truncated file was left"
    leftovers = [p.name for p in tmp_path.iterdir() if p.name != "o.usda"]
    assert all(n.startswith(".o.usda.") and n.endswith(".tmp") for n in leftovers)  # only hidden temporaries


def test_killed_cli_leaves_no_output(tmp_path: Path) -> None:
    out = tmp_path / "o.usda"
    proc = subprocess.Popen(
        [str(BIN), "apply", str(KITCHEN / "kitchen.usda"), "--text-file", str(KITCHEN / "description.txt"), "-o", str(out)],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
    )  # fmt: skip
    time.sleep(1.0)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    if out.exists():  # the run got as far as the rename: then the layer is complete
        from pxr import Sdf

        assert Sdf.Layer.FindOrOpen(str(out)) is not None
    assert not [p for p in tmp_path.iterdir() if p.name != "o.usda" and not p.name.endswith(".tmp")]


# -------------------------------------------------------------------------------------------- concurrency
def test_two_applies_from_one_input_at_once(tmp_path: Path) -> None:
    procs = []
    for i in range(2):
        procs.append(
            subprocess.Popen(
                [
                    str(BIN),
                    "apply",
                    str(KITCHEN / "kitchen.usda"),
                    "--text-file",
                    str(KITCHEN / "description.txt"),
                    "-o",
                    str(tmp_path / f"o{i}.usda"),
                ],
                stdout=subprocess.DEVNULL,
                stderr=subprocess.PIPE,
            )  # fmt: skip
        )
    for p in procs:
        _, err = p.communicate(timeout=180)
        assert p.returncode == 0, err
    assert (tmp_path / "o0.usda").read_bytes() == (tmp_path / "o1.usda").read_bytes()


def test_racing_for_a_fresh_cache_does_not_corrupt_it(tmp_path: Path) -> None:
    env = dict(os.environ, USD_TEXT2MAT_CACHE=str(tmp_path / "cache"))
    src = Path(os.environ["USD_TEXT2MAT_CACHE"])
    (tmp_path / "cache").mkdir()
    for f in src.glob("embeddings-*.sqlite"):  # reuse embeddings so the race is about Chroma, not MiniLM
        (tmp_path / "cache" / f.name).write_bytes(f.read_bytes())
    cmd = [str(BIN), "predict", "polished brass", "frosted glass", "--json", "--predictor", "retrieval"]
    procs = [subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE) for _ in range(3)]
    outs = [p.communicate(timeout=300) for p in procs]
    assert all(p.returncode == 0 for p in procs), [o[1][-500:] for o in outs]
    docs = [json.loads(o[0]) for o in outs]
    assert docs[0] == docs[1] == docs[2]
    again = subprocess.run(cmd, env=env, capture_output=True, timeout=120)
    assert again.returncode == 0 and json.loads(again.stdout) == docs[0] and b"rebuilding" not in again.stderr


def test_threads_share_one_predictor() -> None:
    from usd_text2mat.predictors.registry import predict

    results: list[list[MaterialPrediction]] = []

    def work() -> None:
        results.append(predict(["worn oak", "brushed steel", "red velvet"]))

    threads = [threading.Thread(target=work) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(results) == 4 and all([p.params for p in r] == [p.params for p in results[0]] for r in results)


# ------------------------------------------------------------------------------------ property-based tests
unit = st.floats(0, 1, allow_nan=False)


@settings(max_examples=60, deadline=None)
@given(
    st.fixed_dictionaries(
        {f: unit for f in PARAM_FIELDS if f not in ("base_color", "specular_ior")}
        | {"base_color": st.tuples(unit, unit, unit), "specular_ior": st.floats(1.0, 3.0, allow_nan=False)}
    )
)
def test_params_json_round_trip(values: dict[str, object]) -> None:
    p = MaterialParams(**values)  # type: ignore[arg-type]
    assert MaterialParams.from_dict(json.loads(json.dumps(p.to_dict()))) == p


@settings(max_examples=60, deadline=None)
@given(st.floats(allow_nan=True, allow_infinity=True) | st.integers() | st.text(max_size=3))
def test_params_validation_rejects_out_of_range(v: object) -> None:
    from usd_text2mat.core.errors import InputError

    ok = isinstance(v, int | float) and not isinstance(v, bool) and v == v and 0 <= v <= 1  # type: ignore[operator]
    if ok:
        assert MaterialParams(specular_roughness=v).specular_roughness == v  # type: ignore[arg-type]
    else:
        with pytest.raises(InputError):
            MaterialParams(specular_roughness=v)  # type: ignore[arg-type]


@settings(max_examples=200, deadline=None)
@given(st.text(max_size=80))
def test_look_names_are_valid_identifiers(text: str) -> None:
    import re

    from pxr import Sdf

    from usd_text2mat.core.names import look_name

    name = look_name(text)
    assert re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", name) and Sdf.Path.IsValidIdentifier(name)
    assert name not in {"def", "over", "class", "None", "true", "false"}


@settings(max_examples=100, deadline=None)
@given(st.text(alphabet=st.characters(codec="utf-8"), max_size=300))
def test_parser_never_crashes_and_spans_point_into_the_text(text: str) -> None:
    from usd_text2mat.text.paragraph import parse

    for m in parse(text):
        a, b = m.span
        assert 0 <= a < b <= len(text)
        assert m.prompt.strip() and m.object.strip()


@settings(max_examples=40, deadline=None)
@given(st.text(max_size=40))
def test_prompt_check_is_total(text: str) -> None:
    from usd_text2mat.core.errors import InputError
    from usd_text2mat.predictors.prompt import check_prompt, parse_prompt

    try:
        clean = check_prompt(text)
    except InputError:
        return
    parts = parse_prompt(clean)
    assert parts.noun


def test_docs_list_every_case() -> None:
    doc = (ROOT / "docs" / "hardening.md").read_text()
    missing = [case for case, *_ in MATRIX if f"| {case} |" not in doc]
    assert not missing, f"docs/hardening.md lacks {missing}"


def test_usd_warnings_repeat_for_each_run(capfd: pytest.CaptureFixture[str], inputs: dict[str, str]) -> None:
    """Batch workers call main() once per job: a second job on the same stage gets its warning too."""
    stage = f"{inputs['{in}']}/broken_refs.usda"
    for _ in range(2):
        assert main(["preview", stage, "-o", f"{inputs['{in}']}/../p.png"]) == 0
        assert "missing_asset" in capfd.readouterr().err


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["predict", "\udcff oak"], "argument 2 is not valid UTF-8 (byte 0xff"),  # os.fsdecode(b"\xff oak")
        (["apply", "X", "--text-file", "/dev/zero", "-o", "OUT"], "is not a regular file"),
        (["serve", "--host", "0.0.0.0", "--token", " ", "--port", "1"], "--token: 1 characters"),
        (["serve", "--token", "abc", "--port", "1"], "expected at least 8 non-blank characters"),
    ],
)
def test_issue23_cli_inputs_are_one_line_errors(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, argv: list[str], message: str
) -> None:
    """Issue 23: undecodable arguments, device files as --text-file (st_size 0, endless) and blank or short
    tokens give one Error: line and exit 4, and write nothing."""
    stage = instanced_stage(tmp_path / "s.usda")
    argv = [str(stage) if a == "X" else str(tmp_path / "o.usda") if a == "OUT" else a for a in argv]
    before = tree_digest(tmp_path)
    assert main(argv) == 4
    err = capsys.readouterr().err
    assert err.startswith("Error: ") and message in err and err.count("\n") == 1 and "Traceback" not in err
    assert tree_digest(tmp_path) == before


def test_usdc_outputs_have_the_same_permissions_as_usda(tmp_path: Path) -> None:
    """Issue 23: a .usdc output was mode 0600 (mkstemp) while .usda was 0644; both follow the umask now."""
    for ext in ("usda", "usdc"):
        assert main(["material", "oak", "-o", str(tmp_path / f"m.{ext}"), "--predictor", "retrieval"]) == 0
    modes = {p.suffix: p.stat().st_mode & 0o777 for p in tmp_path.glob("m.*")}
    assert modes[".usda"] == modes[".usdc"]


def test_issue23_an_output_onto_a_composed_input_is_refused(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    """Issue 23: `-o` naming an asset the stage references (the kitchen's fridge) replaced it with a layer that
    sublayers the stage, so the next run composed a cycle; refused now (exit 6) for apply and assign, nothing
    changes, and the service's /v1/apply goes through the same check (it calls apply_file)."""
    import shutil

    kit = tmp_path / "kitchen"
    shutil.copytree(KITCHEN, kit)
    before = tree_digest(kit)
    asset = kit / "assets" / "Refridgerator" / "Refridgerator.usda"
    for argv in (
        ["apply", str(kit / "kitchen.usda"), "--text", "The fridge is brushed steel.", "-o", str(asset)],
        ["assign", str(kit / "kitchen.usda"), "--assign", "/Kitchen_set=oak", "-o", str(asset)],
        [
            "apply",
            str(kit / "kitchen.usda"),
            "--text",
            "The fridge is steel.",
            "-o",
            str(asset.with_name("Refridgerator.geom.usda")),
        ],
    ):
        assert main(argv) == 6
        err = capsys.readouterr().err
        assert "is the same file as an input" in err and err.count("\n") == 1
    assert tree_digest(kit) == before


def test_issue23_an_existing_usd_layer_we_did_not_write_is_never_overwritten(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    """Issue 23: any other stage could be overwritten by naming it as the output. A USD file at the output path
    that carries no usd_text2mat provenance is refused (exit 6, unchanged); our own earlier output is replaced."""
    import shutil

    from usd_text2mat.app.cli import main

    kit = tmp_path / "kitchen"
    shutil.copytree(ROOT / "samples" / "kitchen", kit)
    other = tmp_path / "other_stage.usda"
    other.write_text('#usda 1.0\ndef Xform "Mine" {}\n')
    before = other.read_bytes()
    args = ["apply", str(kit / "kitchen.usda"), "--text", "The fridge is brushed steel."]
    assert main([*args, "-o", str(other)]) == 6
    err = capsys.readouterr().err
    assert "did not write" in err and err.count("Error:") == 1
    assert other.read_bytes() == before
    ours = tmp_path / "looks.usda"
    assert main([*args, "-o", str(ours)]) == 0
    assert main([*args, "-o", str(ours)]) == 0  # a re-run replaces its own output
    capsys.readouterr()
