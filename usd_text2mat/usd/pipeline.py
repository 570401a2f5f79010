"""Compose the stages: predictions -> looks on a stage -> bindings. Takes and returns in-memory objects."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

from pxr import Sdf, Usd

from ..core.errors import InputError, NoMaterialPhraseError, PrimNotFoundError
from ..core.options import LookOptions, MdlShader, Override, Purpose
from ..predictors.registry import predict
from ..text.encode import default_encoder
from ..text.paragraph import ObjectMention, ParsedSentence, ParsedText, parse_text
from .apply_report import ApplyReport, BindingRow, LookRow, NearestPrim, UnmatchedRow
from .author import AssignResult, Binding, author_looks, bind_object, looks_scope, looks_scope_note
from .instancing import ClassRoute, InstancePlan, create_class, plan_instances, prototype_count
from .layers import unresolved_assets
from .lookdev import add_lookdev_variants
from .match import MatchReport, Unmatched, geometryless_names, match_mentions, named_without_geometry

__all__ = ["ApplyResult", "apply_looks", "apply_text", "assign", "assign_looks"]


def check_prim_path(path: str) -> None:
    """An absolute prim path made only of prim names: no ``..``, ``.``, properties or variant selections."""
    ok, _why = Sdf.Path.IsValidPathString(path) if path else (False, "")
    if not ok or not path.startswith("/") or not Sdf.Path(path).IsPrimPath() or "/." in path:
        raise InputError(
            f"prim path {path!r}: expected an absolute prim path such as /World/Chair (no '..', '.', ':' or '{{}}')"
        )


def assign(
    stage: Usd.Stage,
    assignments: Mapping[str, str] | Sequence[tuple[str, str]],
    predictor: str | None = None,
    purpose: Purpose | str = Purpose.ALL,
    mdl: MdlShader | str = MdlShader.OMNI_SURFACE,
    mdl_module_dir: str | None = None,
    override: Override | str = Override.MAIN,
    looks: str | None = None,
    routes: Mapping[str, ClassRoute] | None = None,
) -> AssignResult:
    """Predict a look per distinct prompt, author it, and bind it to each prim path.

    Binding follows :func:`usd_text2mat.usd.author.bind_object`: a part is bound directly; a whole object takes
    the look on its main surface and keeps parts with looks of their own (``override="all"`` restyles
    every part). ``looks`` is the scope for the materials (default ``/<defaultPrim>/Looks``). ``routes`` maps
    prim paths inside instances to the class their bindings are authored on
    (:func:`usd_text2mat.usd.instancing.plan_instances`).

    Every prim path is checked before anything is authored, so a bad path leaves the stage untouched.
    """
    look = LookOptions.of(predictor, purpose, mdl, mdl_module_dir, override, looks)
    pairs = list(assignments.items()) if isinstance(assignments, Mapping) else list(assignments)
    return assign_looks(stage, pairs, look, routes)


def assign_looks(
    stage: Usd.Stage,
    pairs: Sequence[tuple[str, str]],
    look: LookOptions,
    routes: Mapping[str, ClassRoute] | None = None,
) -> AssignResult:
    """:func:`assign` with its options as one :class:`LookOptions` (what ``apply`` and the CLI pass along)."""
    if not pairs:
        raise InputError("no assignments given; expected PRIM_PATH=PROMPT")
    for path, _ in pairs:
        check_prim_path(str(path))
        if not stage.GetPrimAtPath(str(path)):
            raise PrimNotFoundError(f"prim {path} is not on the stage")
    prompts = list(dict.fromkeys(" ".join(p.split()) for _, p in pairs))
    preds = predict(prompts, predictor=look.predictor)
    result = AssignResult(predictions={p.prompt: p for p in preds})
    scope = looks_scope(stage, look.looks)
    result.materials = author_looks(stage, preds, mdl=look.mdl, mdl_module_dir=look.mdl_module_dir, scope=scope)
    targets = sorted({str(p) for p, _ in pairs})  # sorted: bind_object finds targets below a prim by bisection
    for path, prompt in pairs:
        mat = result.materials[" ".join(prompt.split())]
        route = routes.get(str(path)) if routes else None
        done = bind_object(
            stage, str(path), mat, purpose=look.purpose, override=look.override, keep_below=targets, route=route
        )
        result.bindings.extend(done.bindings)
        result.kept.extend(done.kept)
        if done.main is not None:
            result.main_surfaces.append(done.main)
    return result


@dataclass
class ApplyResult:
    """Everything ``apply`` decided: sentences, mentions, matches, bindings, and what bound nothing and why."""

    sentences: list[ParsedSentence] = field(default_factory=list)
    mentions: list[ObjectMention] = field(default_factory=list)
    report: MatchReport = field(default_factory=MatchReport)
    assigned: AssignResult = field(default_factory=AssignResult)
    rows: list[BindingRow] = field(default_factory=list)
    variants: dict[str, list[str]] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)
    prototypes: tuple[int, int] = (0, 0)  # instance prototypes on the stage before and after

    @property
    def unmatched(self) -> list[UnmatchedRow]:
        """Every sentence with no mention and every mention that bound nothing, with the reason."""
        return [_unmatched_row(u) for u in self.report.unmatched]

    def decisions(self) -> ApplyReport:
        """The decisions as typed records (what the CLI, the HTML report, batch and the service read)."""
        return ApplyReport(
            bindings=list(self.rows),
            unmatched=self.unmatched,
            variants=self.variants,
            kept_parts=list(self.assigned.kept),
            main_surfaces=list(self.assigned.main_surfaces),
            conflicts=list(self.report.conflicts),
            repeated_mentions=self.report.repeated,
            notes=self.notes,
            prototypes=self.prototypes,
            materials=[
                LookRow(str(self.assigned.materials[k].GetPath()), p) for k, p in self.assigned.predictions.items()
            ],
        )

    def to_json_dict(self) -> dict[str, Any]:
        return self.decisions().to_json_dict()


def _unmatched_row(u: Unmatched) -> UnmatchedRow:
    if u.mention is None:
        s = u.sentence
        return UnmatchedRow(sentence=s.index if s else None, text=s.text if s else "", reason=u.reason)
    m = u.mention
    return UnmatchedRow(
        sentence=m.sentence,
        mention=m.object,
        prompt=m.prompt,
        span=(m.span[0], m.span[1]),
        reason=u.reason,
        nearest=tuple(NearestPrim(p, sc) for p, sc in u.nearest),
    )


def apply_text(
    stage: Usd.Stage,
    text: str,
    extra: Sequence[tuple[str, str]] = (),
    predictor: str | None = None,
    purpose: Purpose | str = Purpose.ALL,
    mdl: MdlShader | str = MdlShader.OMNI_SURFACE,
    mdl_module_dir: str | None = None,
    dry_run: bool = False,
    variants: int = 0,
    override: Override | str = Override.MAIN,
    looks: str | None = None,
) -> ApplyResult:
    """Parse ``text``, match mentions to prims, author one look per distinct prompt and bind.

    ``extra`` holds explicit ``(prim_path, prompt)`` pairs (``--assign``) applied after the paragraph's.
    With ``dry_run`` nothing is authored; the result still lists every decision. Binding rules as in
    :func:`assign`. Raises :class:`~usd_text2mat.core.errors.NoMaterialPhraseError` when nothing would bind.
    """
    look = LookOptions.of(predictor, purpose, mdl, mdl_module_dir, override, looks)
    return apply_looks(stage, text, extra, look, dry_run=dry_run, variants=variants)


def apply_looks(
    stage: Usd.Stage,
    text: str,
    extra: Sequence[tuple[str, str]],
    look: LookOptions,
    dry_run: bool = False,
    variants: int = 0,
) -> ApplyResult:
    """:func:`apply_text` with its options as one :class:`LookOptions` (what ``apply_file`` passes along)."""
    result = ApplyResult()
    parsed = parse_text(text) if text.strip() else None
    result.sentences = list(parsed.sentences) if parsed else []
    result.mentions = parsed.mentions if parsed else []
    result.report = _matched(stage, parsed, result)
    plan = plan_instances(stage, result.report)
    result.prototypes = (prototype_count(stage),) * 2
    pairs = [(mt.prim, mt.mention.prompt) for mt in plan.matches] + list(extra)
    if not pairs:
        why = "no object/material phrase was found" if not result.mentions else "no mention matched a prim"
        rows = [_unmatched_row(u) for u in result.report.unmatched]
        first = f"; first: {rows[0].mention or rows[0].text!r}: {rows[0].reason}" if rows else ""
        raise NoMaterialPhraseError(
            f"nothing to bind: {why} (mentions: {len(result.mentions)}){first}", [r.to_json_dict() for r in rows]
        )
    if not dry_run:
        scope = looks_scope(stage, look.looks)
        if note := looks_scope_note(scope):
            result.notes.append(note)
        for route in plan.created:
            create_class(stage, route)
        result.assigned = assign_looks(stage, pairs, replace(look, looks=str(scope)), routes=plan.routes)
        result.prototypes = (result.prototypes[0], prototype_count(stage))
        if variants > 1:
            result.variants = add_lookdev_variants(stage, result.assigned, variants, look, scope=scope)
    result.rows = _binding_rows(result, pairs, plan)
    return result


def _matched(stage: Usd.Stage, parsed: ParsedText | None, result: ApplyResult) -> MatchReport:
    """The mentions matched to prims, with every sentence without a mention among the unmatched (in sentence
    order), and a note when payloads are not loaded."""
    report = match_mentions(stage, result.mentions, encoder=default_encoder())
    unloaded = _unloaded_payloads(stage)
    if unloaded:
        note = f"{unloaded} payload(s) not loaded: prims inside them cannot match (open with --load all)"
        result.notes.append(note)
        report.unmatched = [
            Unmatched(f"{u.reason}; {note}", u.mention, u.sentence, u.nearest) for u in report.unmatched
        ]
    missing = unresolved_assets(stage)
    if missing.count:
        note = missing.short()
        empty = geometryless_names(stage)  # one walk for every mention that found no prim
        report.unmatched = [_without_geometry(u, empty, note) for u in report.unmatched]
    no_mention = [Unmatched(s.reason, sentence=s) for s in (parsed.without_mentions if parsed else [])]
    no_mention += [
        Unmatched(f"clause {d.text!r}: {d.reason}", sentence=s)
        for s in (parsed.sentences if parsed else ())
        for d in s.dropped
    ]
    report.unmatched = sorted(
        no_mention + list(report.unmatched),
        key=lambda u: u.mention.sentence if u.mention else (u.sentence.index if u.sentence else 0),
    )
    return report


def _without_geometry(u: Unmatched, empty: Sequence[tuple[str, str]], note: str) -> Unmatched:
    """A mention that found no prim, on a stage whose references do not resolve: say that the prim it names
    exists but has no geometry (or that it may be inside what did not load)."""
    if u.mention is None or not u.reason.startswith("no prim named like"):
        return u
    named = named_without_geometry(u.mention, empty, default_encoder())
    if named:
        why = f"{named!r} is named like {u.mention.head!r} but has no geometry: {note}"
    else:
        why = f"{u.reason}; {note}"
    return Unmatched(why, u.mention, u.sentence, u.nearest)


def _binding_rows(result: ApplyResult, pairs: Sequence[tuple[str, str]], plan: InstancePlan) -> list[BindingRow]:
    by_prim = {mt.prim: mt for mt in plan.matches}
    bound_on: dict[str, Binding] = {}
    for b in result.assigned.bindings:
        bound_on.setdefault(b.requested, b)
    rows = []
    for prim, prompt in pairs:
        mt = by_prim.get(prim)
        key = " ".join(prompt.split())
        mat = result.assigned.materials.get(key)
        got = bound_on.get(prim)
        rows.append(
            BindingRow(
                prim=prim,
                mention=mt.mention.object if mt else None,
                sentence=mt.mention.sentence if mt else None,
                prompt=key,
                material=str(mat.GetPath()) if mat else None,
                score=mt.score if mt else 1.0,
                bound_on=got.bound_on if got else None,
                strength=got.strength if got else None,
                why=mt.why if mt else "--assign",
                instances=len(plan.routes[prim].members) if prim in plan.routes else None,
            )
        )
    return rows


def _unloaded_payloads(stage: Usd.Stage) -> int:
    loadable = stage.FindLoadable()
    loaded = set(stage.GetLoadSet())
    return sum(1 for p in loadable if p not in loaded)
