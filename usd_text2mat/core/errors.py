"""One exception hierarchy; each class carries the CLI exit code it maps to.

The library raises these and never calls ``sys.exit``; ``app.cli`` prints ``Error: <message>`` and returns
``exit_code``. Messages say what went wrong, where, what was expected and what was got.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

__all__ = [
    "EXIT_CODES",
    "AuthoringError",
    "BatchFailedError",
    "EncoderError",
    "InputError",
    "InputNotFoundError",
    "InputTooLargeError",
    "NoMaterialPhraseError",
    "OutputError",
    "OutsideRootsError",
    "ParameterRangeError",
    "PreviewError",
    "PrimNotFoundError",
    "Text2MatError",
    "ValidationFailedError",
]


class Text2MatError(Exception):
    """Base class for every error the tool reports to a user. Exit code 1."""

    exit_code = 1


class InputNotFoundError(Text2MatError):
    """An input file or folder does not exist or is not the expected kind. Exit code 3."""

    exit_code = 3


class InputError(Text2MatError):
    """An input exists but is invalid: corrupt stage, empty prompt, undecodable text. Exit code 4."""

    exit_code = 4


class InputTooLargeError(InputError):
    """An input exceeds a documented limit (nesting, prim specs, array or file size, layer count) checked before
    USD parses it. Exit code 4; ``code`` names the limit (``layer_too_deep``, ``array_too_large``...)."""

    def __init__(self, code: str, message: str) -> None:
        super().__init__(message)
        self.code = code


class OutsideRootsError(InputError):
    """A file the stage composes, or an output, lies outside the folders the run is confined to (``--root``, the
    service's roots). Exit code 4; the service answers 403 ``path_outside_roots``."""


class ParameterRangeError(InputError, ValueError):
    """A material parameter is outside its documented range. Exit code 4."""

    def __init__(self, field: str, value: object, lo: float, hi: float) -> None:
        super().__init__(f"material parameter {field!r} = {value!r} is outside its range [{lo}, {hi}]")
        self.field, self.value, self.lo, self.hi = field, value, lo, hi


class PrimNotFoundError(Text2MatError):
    """A prim path named by the user is not on the stage. Exit code 5."""

    exit_code = 5


class OutputError(Text2MatError):
    """An output cannot be written: unwritable, parent is a file, same as an input, disk full. Exit code 6."""

    exit_code = 6


class NoMaterialPhraseError(Text2MatError):
    """A paragraph held no material phrase that could be bound. Exit code 7. ``unmatched`` holds the report's
    rows for every sentence and mention that bound nothing, each with its reason (the JSON the report writes)."""

    exit_code = 7

    def __init__(self, message: str, unmatched: Sequence[Mapping[str, Any]] = ()) -> None:
        super().__init__(message)
        self.unmatched = [dict(u) for u in unmatched]


class ValidationFailedError(Text2MatError):
    """UsdValidation reported errors beyond the documented usd-core noise. Exit code 8."""

    exit_code = 8


class PreviewError(Text2MatError):
    """No GL context could be made, or rendering failed. Exit code 9."""

    exit_code = 9


class EncoderError(Text2MatError):
    """A text encoder (model files, optional backend) is missing or broken. Exit code 10."""

    exit_code = 10


class AuthoringError(Text2MatError):
    """USD authoring failed for a reason that is not the user's input. Exit code 11."""

    exit_code = 11


class BatchFailedError(Text2MatError):
    """``batch``: at least one job failed (each failure is reported; the others still ran). Exit code 12."""

    exit_code = 12


EXIT_CODES: dict[str, int] = {
    "ok": 0,
    "error (unexpected)": 1,
    "usage (bad command-line arguments)": 2,
    "input not found": InputNotFoundError.exit_code,
    "input invalid": InputError.exit_code,
    "prim not found": PrimNotFoundError.exit_code,
    "output not writable": OutputError.exit_code,
    "no material phrase": NoMaterialPhraseError.exit_code,
    "validation failed": ValidationFailedError.exit_code,
    "preview unavailable": PreviewError.exit_code,
    "encoder unavailable": EncoderError.exit_code,
    "authoring failed": AuthoringError.exit_code,
    "batch: some jobs failed": BatchFailedError.exit_code,
    "interrupted": 130,
}
