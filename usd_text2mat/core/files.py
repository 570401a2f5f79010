"""Files the tool reads and writes, with no USD in it: input checks, output-folder checks, atomic writes.

Every output is written whole or not at all (:func:`atomic_write_bytes`: a temporary file in the same folder,
then ``os.replace``); USD layers are checked and saved by :mod:`usd_text2mat.usd.layers`.
"""

from __future__ import annotations

import errno
import os
import uuid
from collections.abc import Sequence
from pathlib import Path

from .errors import InputNotFoundError, OutputError

__all__ = ["atomic_write_bytes", "check_input_file", "check_output_dir", "os_error_text", "remove_if_present"]


def check_input_file(path: str | os.PathLike[str], what: str = "input") -> Path:
    p = Path(path)
    if not p.exists():
        raise InputNotFoundError(f"{what} {str(p)!r} does not exist")
    if p.is_dir():
        raise InputNotFoundError(f"{what} {str(p)!r} is a directory; expected a file")
    if not os.access(p, os.R_OK):
        raise InputNotFoundError(f"{what} {str(p)!r} is not readable")
    return p.resolve()


def check_output_dir(out: str | os.PathLike[str]) -> Path:
    """Validate an output folder: absent (its parent must exist) or an existing writable folder."""
    p = Path(out)
    if p.exists() and not p.is_dir():
        raise OutputError(f"output folder {str(out)!r} is a file; expected a folder")
    parent = p if p.exists() else (p.parent if str(p.parent) else Path("."))
    if not parent.is_dir():
        raise OutputError(f"output folder {str(out)!r}: {str(parent)!r} does not exist or is not a folder")
    if not os.access(parent, os.W_OK):
        raise OutputError(f"output folder {str(out)!r}: {str(parent)!r} is not writable")
    return p.resolve()


def atomic_write_bytes(path: Path, data: bytes, within: Sequence[Path] = ()) -> None:
    """Write ``data`` to ``path`` via a temporary file in the same folder and ``os.replace``.

    The folder is opened once and the temporary file is created, renamed and (on any failure) removed relative
    to that open folder, never through a path again: a folder swapped for a symlink after the open changes
    nothing, a symlink in the temporary's name is not followed, and no ``.tmp`` is left on failure. With
    ``within`` (the service's roots), the folder as opened must lie inside one of them. The temporary file is
    created with mode 0o666, which the OS narrows by the process umask (nothing here reads or changes it).
    """
    try:
        dfd = os.open(path.parent, os.O_RDONLY | getattr(os, "O_DIRECTORY", 0))
    except OSError as e:
        raise OutputError(f"could not write {str(path)!r}: {os_error_text(e)}") from e
    tmp = f".{path.name}.{uuid.uuid4().hex}.tmp"
    try:
        if within:
            _check_within(dfd, path, within)
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_NOFOLLOW", 0), 0o666, dir_fd=dfd)
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path.name, src_dir_fd=dfd, dst_dir_fd=dfd)
    except OSError as e:
        _unlink_at(tmp, dfd)
        raise OutputError(f"could not write {str(path)!r}: {os_error_text(e)}") from e
    except BaseException:
        _unlink_at(tmp, dfd)
        raise
    finally:
        os.close(dfd)


def _check_within(dfd: int, path: Path, within: Sequence[Path]) -> None:
    """The folder open as ``dfd`` (its real path, read from the descriptor) lies inside one of ``within``."""
    link = f"/proc/self/fd/{dfd}"
    real = Path(os.readlink(link)) if os.path.exists(link) else path.parent.resolve()
    roots = [Path(r).resolve() for r in within]
    if not any(real == r or real.is_relative_to(r) for r in roots):
        raise OutputError(f"output {str(path)!r}: its folder resolves outside the allowed folders; nothing written")


def _unlink_at(name: str, dfd: int) -> None:
    try:
        os.unlink(name, dir_fd=dfd)
    except FileNotFoundError:
        pass


def remove_if_present(p: str) -> None:
    try:
        os.unlink(p)
    except FileNotFoundError:
        pass


def os_error_text(e: OSError) -> str:
    """An ``OSError`` as words for a message (``no space left on device``, or its strerror)."""
    if e.errno == errno.ENOSPC:
        return "no space left on device"
    return e.strerror or str(e)
