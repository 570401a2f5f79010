"""What one ``apply`` decided and wrote, as typed records: the pipeline, the CLI printer, the HTML report, batch and
the service read these; JSON exists only at the edges (:meth:`ApplyFileReport.to_json_dict` for ``--report``,
``--json`` and ``/v1/apply``, :meth:`ApplyFileReport.from_json_dict` for reading a report back).

The JSON form is the documented one (``docs/matching.md``): each record's keys are its field names.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import asdict, dataclass, field
from typing import Any

from ..core.errors import InputError
from ..core.params import MaterialPrediction
from .author import KeptPart, MainSurface
from .plausibility import PhysicsFinding

__all__ = ["ApplyFileReport", "ApplyReport", "BindingRow", "LookRow", "NearestPrim", "UnmatchedRow"]


@dataclass(frozen=True, slots=True)
class BindingRow:
    """One requested binding: the prim, the mention (``None`` for ``--assign``) and sentence it came from, its
    prompt and look (``None`` in a dry run), the match score, where the binding went and why this prim."""

    prim: str
    mention: str | None
    sentence: int | None
    prompt: str
    material: str | None
    score: float
    bound_on: str | None
    strength: str | None
    why: str
    instances: int | None  # instances sharing the prototype, for a part inside instances

    def to_json_dict(self) -> dict[str, Any]:
        return asdict(self)


@dataclass(frozen=True, slots=True)
class NearestPrim:
    """A prim a mention came close to matching, and its score."""

    prim: str
    score: float


@dataclass(frozen=True, slots=True)
class UnmatchedRow:
    """A sentence without a material phrase (``mention is None``; ``text`` is the sentence), or a mention that
    bound nothing (its object, prompt, character span and the nearest prims). ``reason`` says why, either way."""

    sentence: int | None
    reason: str
    text: str = ""
    mention: str | None = None
    prompt: str = ""
    span: tuple[int, int] = (0, 0)
    nearest: tuple[NearestPrim, ...] = ()

    def to_json_dict(self) -> dict[str, Any]:
        if self.mention is None:
            return {"sentence": self.sentence, "text": self.text, "reason": self.reason}
        return {
            "sentence": self.sentence,
            "mention": self.mention,
            "prompt": self.prompt,
            "span": list(self.span),
            "reason": self.reason,
            "nearest": [asdict(n) for n in self.nearest],
        }

    @classmethod
    def from_json_dict(cls, d: Mapping[str, Any]) -> UnmatchedRow:
        if "mention" not in d:
            return cls(sentence=d["sentence"], reason=d["reason"], text=d.get("text", ""))
        span = tuple(d["span"])
        return cls(
            sentence=d["sentence"],
            reason=d["reason"],
            mention=d["mention"],
            prompt=d["prompt"],
            span=(int(span[0]), int(span[1])),
            nearest=tuple(NearestPrim(n["prim"], n["score"]) for n in d["nearest"]),
        )


@dataclass(frozen=True, slots=True)
class LookRow:
    """A look this run authored: its Material's path and the prediction it was made from."""

    path: str
    prediction: MaterialPrediction

    def to_json_dict(self) -> dict[str, Any]:
        return dict(self.prediction.to_json_dict(), path=self.path)


@dataclass
class ApplyReport:
    """The pipeline's decisions on one stage (:meth:`usd_text2mat.usd.pipeline.ApplyResult.report`)."""

    bindings: list[BindingRow] = field(default_factory=list)
    unmatched: list[UnmatchedRow] = field(default_factory=list)
    variants: dict[str, list[str]] = field(default_factory=dict)
    kept_parts: list[KeptPart] = field(default_factory=list)
    main_surfaces: list[MainSurface] = field(default_factory=list)
    conflicts: list[str] = field(default_factory=list)
    repeated_mentions: int = 0
    notes: list[str] = field(default_factory=list)
    prototypes: tuple[int, int] = (0, 0)  # instance prototypes on the stage before and after
    materials: list[LookRow] = field(default_factory=list)

    def to_json_dict(self) -> dict[str, Any]:
        return {
            "bindings": [b.to_json_dict() for b in self.bindings],
            "variants": self.variants,
            "unmatched": [u.to_json_dict() for u in self.unmatched],
            "kept_parts": [asdict(k) for k in self.kept_parts],
            "main_surfaces": [asdict(m) for m in self.main_surfaces],
            "conflicts": list(self.conflicts),
            "repeated_mentions": self.repeated_mentions,
            "notes": self.notes,
            "prototypes": {"before": self.prototypes[0], "after": self.prototypes[1]},
            "materials": [m.to_json_dict() for m in self.materials],
        }

    @classmethod
    def from_json_dict(cls, d: Mapping[str, Any]) -> ApplyReport:
        return cls(
            bindings=[BindingRow(**b) for b in d.get("bindings", [])],
            unmatched=[UnmatchedRow.from_json_dict(u) for u in d.get("unmatched", [])],
            variants={k: list(v) for k, v in d.get("variants", {}).items()},
            kept_parts=[KeptPart(**k) for k in d.get("kept_parts", [])],
            main_surfaces=[MainSurface(**m) for m in d.get("main_surfaces", [])],
            conflicts=list(d.get("conflicts", [])),
            repeated_mentions=int(d.get("repeated_mentions", 0)),
            notes=list(d.get("notes", [])),
            prototypes=(int(d.get("prototypes", {}).get("before", 0)), int(d.get("prototypes", {}).get("after", 0))),
            materials=[LookRow(str(m["path"]), MaterialPrediction.from_json_dict(m)) for m in d.get("materials", [])],
        )


#: Keys of :class:`ApplyFileReport` written only when the step ran (a dry run validates and writes nothing).
_WHEN_RUN = ("validation_errors", "input_errors", "mdl_modules", "physics")


@dataclass
class ApplyFileReport:
    """``apply`` on files: the decisions, the stage and output, and what writing found (validation errors of the
    new layer, MDL modules written, physics findings of the new looks, the preview, the HTML page). Fields that
    are ``None`` were not produced and are left out of the JSON."""

    decisions: ApplyReport
    stage: str
    output: str | None  # None: a dry run or the service's apply without an output
    warnings: list[str] = field(default_factory=list)
    composition_errors: list[str] = field(default_factory=list)
    validation_errors: list[str] | None = None  # the written layer's errors that the input does not have
    input_errors: list[str] | None = None  # the input's own errors (read only when the output has errors)
    mdl_modules: list[str] | None = None
    physics: list[PhysicsFinding] | None = None
    preview: str | None = None
    preview_camera: str | None = None  # with a preview: the camera it was rendered from, None when framed
    html: str | None = None

    def to_json_dict(self) -> dict[str, Any]:
        d = self.decisions.to_json_dict()
        d.update(
            stage=self.stage, output=self.output, warnings=self.warnings, composition_errors=self.composition_errors
        )
        for key in _WHEN_RUN:
            value = getattr(self, key)
            if value is not None:
                d[key] = [f.to_json_dict() for f in value] if key == "physics" else value
        if self.preview is not None:
            d.update(preview=self.preview, preview_camera=self.preview_camera)
        if self.html is not None:
            d["html"] = self.html
        return d

    @classmethod
    def from_json_dict(cls, d: Mapping[str, Any]) -> ApplyFileReport:
        """A report read back (``--report`` JSON); raises :class:`InputError` when it is not one."""
        try:
            physics = d.get("physics")
            return cls(
                decisions=ApplyReport.from_json_dict(d),
                stage=str(d["stage"]),
                output=d["output"],
                warnings=list(d.get("warnings", [])),
                composition_errors=list(d.get("composition_errors", [])),
                validation_errors=d.get("validation_errors"),
                input_errors=d.get("input_errors"),
                mdl_modules=d.get("mdl_modules"),
                physics=None if physics is None else [PhysicsFinding(**f) for f in physics],
                preview=d.get("preview"),
                preview_camera=d.get("preview_camera"),
                html=d.get("html"),
            )
        except (KeyError, TypeError, ValueError) as e:
            raise InputError(f"apply report JSON: {type(e).__name__}: {e}; expected an apply --report document") from e

    def implausible(self) -> list[PhysicsFinding]:
        """Physics findings of severity ``implausible`` (none when physics was not checked)."""
        return [f for f in self.physics or [] if f.severity == "implausible"]
