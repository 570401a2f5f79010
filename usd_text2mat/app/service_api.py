"""The service's HTTP contract: the request and response bodies (pydantic, so ``/openapi.json`` documents every
field; the report's records are the pipeline's own dataclasses), the error answer
``{"error": {"code", "message", "details"}}`` and how our errors map to statuses."""

from __future__ import annotations

from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

from ..core.errors import InputNotFoundError, InputTooLargeError, OutputError, PrimNotFoundError, Text2MatError
from ..core.explain import Explain
from ..core.params import MaterialParams
from ..usd.apply_report import BindingRow, NearestPrim
from ..usd.author import KeptPart, MainSurface
from ..usd.plausibility import PhysicsFinding

API = "/v1"


class ServiceError(Exception):
    """An error answered as ``{"error": {"code", "message", "details"}}`` with an HTTP status."""

    def __init__(self, status: int, code: str, message: str, details: Any = None) -> None:
        super().__init__(message)
        self.status, self.code, self.message, self.details = status, code, message, details


def status_of(e: Text2MatError) -> tuple[int, str]:
    if isinstance(e, InputNotFoundError):
        return 404, "not_found"
    if isinstance(e, PrimNotFoundError):
        return 404, "prim_not_found"
    if isinstance(e, OutputError):
        return 409, "output_refused"
    if isinstance(e, InputTooLargeError):
        return 413, e.code
    return 422, type(e).__name__.removesuffix("Error").lower() or "invalid"


def job_error(e: ServiceError | Text2MatError) -> tuple[str, tuple[int, str, str, Any]]:
    """A worker job's failure as the plain data that crosses the pipe: ("error", (status, code, message,
    details)), the answer the service then gives."""
    if isinstance(e, ServiceError):
        return "error", (e.status, e.code, e.message, e.details)
    status, code = status_of(e)
    return "error", (status, code, str(e), None)


def error_response(status: int, code: str, message: str, details: Any = None) -> Any:
    from starlette.responses import JSONResponse

    return JSONResponse({"error": {"code": code, "message": message, "details": details}}, status_code=status)


#: The most candidate looks ``/v1/predict`` gives a prompt (the prompt's own look among them).
MAX_CANDIDATES = 8


class _Body(BaseModel):
    model_config = ConfigDict(extra="forbid")

    @model_validator(mode="after")
    def _plain_text(self) -> _Body:
        """Every string is text a file system and a tokenizer take: no NUL, no lone surrogate ("\\ud800")."""
        for name, value in self:
            for i, s in enumerate(value if isinstance(value, list) else [value]):
                if not isinstance(s, str):
                    continue
                where = f"{name}[{i}]" if isinstance(value, list) else name
                if "\x00" in s:
                    raise ValueError(f"{where} holds a NUL character; expected plain text")
                try:
                    s.encode("utf-8")
                except UnicodeEncodeError as e:
                    raise ValueError(f"{where}: a lone surrogate at character {e.start}; expected valid Unicode") from e
        return self


class PredictRequest(_Body):
    prompts: list[str] = Field(min_length=1, description="material descriptions, e.g. 'polished brass'")
    predictor: str | None = Field(None, description="learned (default), paper, retrieval or learned:DIR")
    explain: bool = False
    candidates: int = Field(
        0, ge=0, le=MAX_CANDIDATES, description="with k > 1: each prompt's k - 1 next-nearest material looks too"
    )


class LooksRequest(_Body):
    prompts: list[str] = Field(min_length=1)
    mdl: Literal["OmniSurface", "OmniPBR"] = "OmniSurface"
    predictor: str | None = None
    mtlx: bool = Field(False, description="also return each look as a MaterialX document (validated)")


class ApplyRequest(_Body):
    stage: str = Field(description="a stage file inside a --root (relative to the first root, or absolute)")
    text: str = Field(min_length=1, max_length=2 * 1024 * 1024)
    dry_run: bool = False
    override: Literal["main", "all"] = "main"
    variants: int = Field(0, ge=0, le=16)
    output: str | None = Field(None, description="write the layer here (inside a root); else only returned")
    predictor: str | None = None
    html: bool = Field(False, description="also return the HTML review report")


class Assignment(_Body):
    prim: str = Field(description="an absolute prim path on the stage, e.g. /World/Chair or /World/Pot/Lid")
    prompt: str = Field(min_length=1, max_length=1000)


class AssignRequest(_Body):
    stage: str = Field(description="a stage file inside a --root (relative to the first root, or absolute)")
    assignments: list[Assignment] = Field(min_length=1, max_length=512)
    output: str = Field(description="write the looks layer here (inside a root)")
    predictor: str | None = None
    overwrite: bool = Field(False, description="replace an output that is another stage's looks layer")


class _Answer(BaseModel):
    """A response body: exactly these fields (the tests validate real answers against them)."""

    model_config = ConfigDict(extra="forbid")


class ErrorDetail(_Answer):
    code: str = Field(description="a stable identifier: busy, timeout, not_found, path_outside_roots, ...")
    message: str
    details: Any = None


class ErrorAnswer(_Answer):
    error: ErrorDetail


class HealthAnswer(_Answer):
    status: Literal["ok"]
    version: str
    predictor: str = Field(description="the default predictor")
    model: str | None = Field(description="the learned model's name (None for retrieval)")
    text_encoder: str | None
    render_contexts: list[str]
    roots: list[str] = Field(description="the folders stages and outputs may be in")
    workers: int


class Candidate(_Answer):
    prompt: str
    name: str
    params: MaterialParams
    source: str


class Prediction(_Answer):
    prompt: str
    name: str = Field(description="the look's prim name")
    params: MaterialParams = Field(description="the 11 values and the lobes (docs/parameters.md)")
    source: str = Field(description="how the values were found, in words")
    explain: Explain | None = Field(None, description="with explain: how the prompt was read, each value's source")
    candidates: list[Candidate] | None = Field(
        None, description="with candidates k: the same words with the k - 1 next-nearest material nouns, their looks"
    )


class PredictAnswer(_Answer):
    predictions: list[Prediction]


class Look(_Answer):
    prompt: str
    name: str
    params: dict[str, Any]
    source: str
    path: str = Field(description="the Material's prim path in the layer")


class LooksAnswer(_Answer):
    layer: str = Field(description="the looks layer as .usda text")
    materials: list[Look]
    mtlx: dict[str, str] | None = Field(None, description="with mtlx: look name -> its MaterialX document")


class Unmatched(_Answer):
    """A sentence without a material phrase (``text``) or a mention that bound nothing (``mention`` ...)."""

    sentence: int | None
    reason: str
    text: str | None = None
    mention: str | None = None
    prompt: str | None = None
    span: list[int] | None = None
    nearest: list[NearestPrim] | None = None


class Prototypes(_Answer):
    before: int
    after: int


class ApplyReport(_Answer):
    """``usd-text2mat apply --report``'s document (docs/matching.md)."""

    bindings: list[BindingRow]
    variants: dict[str, list[str]]
    unmatched: list[Unmatched]
    kept_parts: list[KeptPart]
    main_surfaces: list[MainSurface]
    conflicts: list[str]
    repeated_mentions: int
    notes: list[str]
    prototypes: Prototypes
    materials: list[Look]
    stage: str
    output: str | None
    warnings: list[str]
    composition_errors: list[str]
    validation_errors: list[str] | None = None
    input_errors: list[str] | None = None
    mdl_modules: list[str] | None = None
    physics: list[PhysicsFinding] | None = None
    preview: str | None = None
    preview_camera: str | None = None
    html: str | None = None


class ApplyAnswer(_Answer):
    report: ApplyReport
    layer: str | None = Field(description="the looks layer as .usda text (None for a dry run or a binary output)")
    html: str | None = Field(description="with html: the review page")
    warnings: list[str]
