"""usd/prescan.py: every layer a stage composes read as bytes before USD parses it - the CLI and the service's
workers share it (issue 32: the CLI still crashed on the deep file the service refused)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from usd_text2mat.core.errors import InputError, InputTooLargeError, OutsideRootsError
from usd_text2mat.usd import prescan as ps


def _deep(path: Path, n: int) -> Path:
    path.write_text("#usda 1.0\n" + "".join(f'def Xform "p{i}" {{\n' for i in range(n)) + "}\n" * n)
    return path


def _array(path: Path, points: int) -> Path:
    path.write_text('#usda 1.0\ndef Mesh "m" {\n point3f[] points = [' + ", ".join(["(0, 0, 0)"] * points) + "]\n}\n")
    return path


def test_depth_prim_specs_and_arrays_are_bounded(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    with pytest.raises(InputTooLargeError, match="nests more than 1,000 levels") as e:
        ps.prescan(_deep(tmp_path / "deep.usda", 1_200))
    assert e.value.code == "layer_too_deep"
    ps.prescan(_deep(tmp_path / "ok.usda", 900))
    monkeypatch.setattr(ps, "MAX_ARRAY_BYTES", 10_000)
    with pytest.raises(InputTooLargeError, match="an array of") as e:
        ps.prescan(_array(tmp_path / "arr.usda", 2_000))
    assert e.value.code == "array_too_large"
    ps.prescan(_array(tmp_path / "small.usda", 100))


def test_every_composed_layer_is_scanned_before_it_is_opened(tmp_path: Path) -> None:
    """A reference, and a value clip, to a deep layer: refused before either is parsed; a FIFO is no layer."""
    _deep(tmp_path / "deep.usda", 1_200)
    (tmp_path / "root.usda").write_text('#usda 1.0\ndef "A" (references = @./deep.usda@) {}\n')
    with pytest.raises(InputTooLargeError, match="deep.usda nests"):
        ps.prescan(tmp_path / "root.usda")
    (tmp_path / "clips.usda").write_text(
        '#usda 1.0\ndef "A" (clips = {dictionary default = {asset[] assetPaths = [@./deep.usda@]}}) {}\n'
    )
    with pytest.raises(InputTooLargeError, match="deep.usda nests"):
        ps.prescan(tmp_path / "clips.usda")
    os.mkfifo(tmp_path / "pipe.usda")
    (tmp_path / "fifo.usda").write_text('#usda 1.0\ndef "A" (references = @./pipe.usda@) {}\n')
    with pytest.raises(InputError, match="not a regular file"):
        ps.prescan(tmp_path / "fifo.usda")


def test_allowed_is_asked_about_every_file_before_it_is_read(tmp_path: Path) -> None:
    outside = tmp_path / "outside"
    outside.mkdir()
    (outside / "secret.usda").write_text("#usda 1.0\n")
    inside = tmp_path / "root"
    inside.mkdir()
    (inside / "scene.usda").write_text(
        '#usda 1.0\ndef "A" (clips = {dictionary default = {asset[] assetPaths = [@../outside/secret.usda@]}}) {}\n'
    )
    asked: list[tuple[str, str]] = []

    def allowed(target: Path, by: str, dep: str) -> None:
        asked.append((target.name, dep))
        if not target.is_relative_to(inside):
            raise PermissionError(dep)

    with pytest.raises(PermissionError, match="secret"):
        ps.prescan(inside / "scene.usda", allowed)
    assert asked == [("scene.usda", ""), ("secret.usda", "../outside/secret.usda")]


@pytest.mark.parametrize("case", ["deep", "memory"])
def test_the_cli_cannot_be_crashed_by_a_deep_or_huge_stage(tmp_path: Path, case: str) -> None:
    """Issue 32: 100,000 nested prims ended the CLI with SIGSEGV and no message; an array USD's text parser needs
    gigabytes for ran the machine out of memory. Both are one line and exit 4 from the console script."""
    stage = _deep(tmp_path / "deep.usda", 100_000) if case == "deep" else _array(tmp_path / "arr.usda", 600_000)
    env = {**os.environ, "USD_TEXT2MAT_MEMORY_MB": "200"}
    script = "from usd_text2mat.app.cli import run; run()"
    argv = [
        sys.executable,
        "-c",
        script,
        "apply",
        str(stage),
        "--text",
        "The box is oak.",
        "-o",
        str(tmp_path / "o.usda"),
    ]
    proc = subprocess.run(argv, capture_output=True, text=True, env=env, timeout=300)
    assert proc.returncode == 4, (proc.returncode, proc.stderr[-500:])
    lines = [ln for ln in proc.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("Error: "), lines
    want = "nests more than 1,000 levels" if case == "deep" else "ran out of the memory this process may use"
    assert want in lines[0]
    assert not (tmp_path / "o.usda").exists()


def test_asset_paths_cannot_hide_braces_or_brackets_from_the_scan(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Review finding: '}' inside @...@ lowered the counted depth; ']' inside one ended an array early."""
    text = (
        "#usda 1.0\n"
        + "".join(f"asset a{i} = @}}@\n" for i in range(1_500))
        + "".join(f'def Xform "p{i}" {{\n' for i in range(1_200))
        + "}\n" * 1_200
    )
    (tmp_path / "hidden.usda").write_text(text)
    with pytest.raises(InputTooLargeError, match="nests more than"):
        ps.prescan(tmp_path / "hidden.usda")
    monkeypatch.setattr(ps, "MAX_ARRAY_BYTES", 1_000)
    arr = '#usda 1.0\ndef X "A" {\n asset[] a = [@]@, ' + ", ".join(["@x@"] * 2_000) + "]\n}\n"
    (tmp_path / "arr.usda").write_text(arr)
    with pytest.raises(InputTooLargeError, match="an array of"):
        ps.prescan(tmp_path / "arr.usda")


def test_layers_inside_a_package_and_clip_templates_are_scanned_and_confined(tmp_path: Path) -> None:
    """Review findings: a .usdz's text layers were never scanned; files a clip template names were never
    checked - a template could read a file outside the roots through a symlink."""
    from pxr import UsdUtils

    _deep(tmp_path / "deep.usda", 1_200)
    assert UsdUtils.CreateNewUsdzPackage(str(tmp_path / "deep.usda"), str(tmp_path / "deep.usdz"))
    with pytest.raises(InputTooLargeError, match="nests more than"):
        ps.prescan(tmp_path / "deep.usdz")
    root, outside = tmp_path / "root", tmp_path / "outside"
    (root / "clips").mkdir(parents=True)
    outside.mkdir()
    (outside / "secret.usda").write_text("#usda 1.0\n")
    (root / "clips" / "clip.1.usda").symlink_to(outside / "secret.usda")
    clip = '{dictionary default = {string templateAssetPath = "./clips/clip.#.usda"}}'
    (root / "scene.usda").write_text(f'#usda 1.0\ndef "A" (clips = {clip}) {{}}\n')
    with pytest.raises(OutsideRootsError, match="clip.1.usda"):
        ps.prescan(root / "scene.usda", ps.inside([root]))


def test_an_existing_output_is_scanned_before_it_is_read(tmp_path: Path) -> None:
    """Review finding: whatever sat at the output path was parsed whole to read its provenance (a 100,000-deep
    file there crashed the CLI); now it is scanned first, refused as not ours."""
    from usd_text2mat.core.errors import OutputError
    from usd_text2mat.usd.layers import check_output_path

    out = _deep(tmp_path / "out.usda", 100_000)
    with pytest.raises(OutputError, match="did not write"):
        check_output_path(out)
