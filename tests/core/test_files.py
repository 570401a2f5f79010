"""core/files.py: outputs written whole or not at all, relative to the folder as opened (issue 32: a folder
swapped for a symlink while applies ran landed outputs outside the root and left .tmp files behind)."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from usd_text2mat.core.errors import OutputError
from usd_text2mat.core.files import atomic_write_bytes


def _leftovers(*folders: Path) -> list[str]:
    return [p.name for f in folders for p in f.iterdir() if p.name.endswith(".tmp")]


def test_a_folder_that_resolves_outside_the_allowed_ones_is_refused(tmp_path: Path) -> None:
    root, outside = tmp_path / "root", tmp_path / "outside"
    root.mkdir()
    outside.mkdir()
    (root / "sub").symlink_to(outside, target_is_directory=True)  # the swap, already done
    with pytest.raises(OutputError, match="resolves outside the allowed folders"):
        atomic_write_bytes(root / "sub" / "looks.usda", b"#usda 1.0\n", within=[root])
    assert list(outside.iterdir()) == [] and _leftovers(root) == []
    atomic_write_bytes(root / "looks.usda", b"#usda 1.0\n", within=[root])
    assert (root / "looks.usda").read_bytes() == b"#usda 1.0\n"


def test_the_write_happens_in_the_folder_as_opened_even_if_it_is_swapped_after(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The folder is swapped for a symlink to another folder after it was opened: the file still lands in the
    folder that was opened (the write never goes through the path again)."""
    root, other = tmp_path / "root", tmp_path / "other"
    (root / "out").mkdir(parents=True)
    other.mkdir()
    real_open = os.open

    def open_then_swap(path: object, flags: int, mode: int = 0o777, *, dir_fd: int | None = None) -> int:
        fd = real_open(path, flags, mode, dir_fd=dir_fd)  # type: ignore[arg-type]
        if dir_fd is None and str(path).endswith("out"):
            (root / "out").rename(root / "out.moved")
            (root / "out").symlink_to(other, target_is_directory=True)
        return fd

    monkeypatch.setattr(os, "open", open_then_swap)
    atomic_write_bytes(root / "out" / "looks.usda", b"ours", within=[root])
    monkeypatch.undo()
    assert (root / "out.moved" / "looks.usda").read_bytes() == b"ours"
    assert list(other.iterdir()) == []


def test_a_failed_write_leaves_no_temporary_file(tmp_path: Path) -> None:
    (tmp_path / "looks.usda").mkdir()  # the rename onto a folder fails
    with pytest.raises(OutputError, match="could not write"):
        atomic_write_bytes(tmp_path / "looks.usda", b"x")
    assert _leftovers(tmp_path) == []


def test_a_symlink_planted_at_the_output_name_is_replaced_not_followed(tmp_path: Path) -> None:
    target = tmp_path / "elsewhere.txt"
    target.write_text("keep")
    (tmp_path / "looks.usda").symlink_to(target)
    atomic_write_bytes(tmp_path / "looks.usda", b"new")
    assert target.read_text() == "keep" and not (tmp_path / "looks.usda").is_symlink()
