"""Files the tool reads and writes, with no USD in it: input checks, output-folder checks, atomic writes.

Every output is written whole or not at all (:func:`atomic_write_bytes`: a temporary file in the same folder,
then ``os.replace``); USD layers are checked and saved by :mod:`usd_text2mat.usd.layers`.
"""

from __future__ import annotations

import errno
import os
import uuid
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


def atomic_write_bytes(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` via a temporary file in the same folder and ``os.replace``.

    The temporary file is created with mode 0o666, which the OS narrows by the process umask, so the
    result has the user's normal permissions (nothing here reads or changes the umask).
    """
    tmp = str(path.parent / f".{path.name}.{uuid.uuid4().hex}.tmp")
    try:
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_BINARY", 0), 0o666)
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except OSError as e:
        remove_if_present(tmp)
        raise OutputError(f"could not write {str(path)!r}: {os_error_text(e)}") from e
    except BaseException:
        remove_if_present(tmp)
        raise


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
