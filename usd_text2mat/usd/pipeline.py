"""Compose the stages: predictions -> looks on a stage -> bindings. Takes and returns in-memory objects."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from pxr import Usd, UsdGeom, UsdShade

from ..core.errors import InputError
from ..core.options import MdlShader, Override, Purpose
from ..core.params import MaterialPrediction
from ..predictors.registry import predict
from ..text.paragraph import ObjectMention, ParsedSentence
from .apply_report import ApplyReport, BindingRow, LookRow, NearestPrim, UnmatchedRow
from .author import Binding, KeptPart, MainSurface, bind_object, define_look, purpose_token
from .instancing import ClassRoute, create_class, plan_instances, prototype_count
from .match import MatchReport, Unmatched

__all__ = ["ApplyResult", "AssignResult", "add_lookdev_variants", "apply_text", "assign", "author_looks", "candidates"]

#: Name of the variant set ``--variants`` authors: our own, so an asset's own ``lookdev`` set is never touched.
LOOKDEV_SET = "usd_text2mat_look"


@dataclass
class AssignResult:
    """Looks authored (prompt -> prediction, prompt -> Material), bindings made, and parts that kept theirs."""

    predictions: dict[str, MaterialPrediction] = field(default_factory=dict)
    materials: dict[str, UsdShade.Material] = field(default_factory=dict)
    bindings: list[Binding] = field(default_factory=list)
    kept: list[KeptPart] = field(default_factory=list)
    main_surfaces: list[MainSurface] = field(default_factory=list)


def author_looks(
    stage: Usd.Stage,
    predictions: Sequence[MaterialPrediction],
    mdl: MdlShader | str = MdlShader.OMNI_SURFACE,
    mdl_module_dir: str | None = None,
    scope: Any = None,
) -> dict[str, UsdShade.Material]:
    """One Material per distinct prompt; returns prompt -> Material.

    ``mdl_module_dir`` (relative to the output layer) makes each MDL shader reference a standalone module
    there (see :func:`usd_text2mat.usd.author.define_look`).
    """
    out: dict[str, UsdShade.Material] = {}
    for pred in predictions:
        if pred.prompt not in out:
            out[pred.prompt] = define_look(stage, pred, mdl=mdl, mdl_module_dir=mdl_module_dir, scope=scope)
    return out


def check_prim_path(path: str) -> None:
    """An absolute prim path made only of prim names: no ``..``, ``.``, properties or variant selections."""
    from pxr import Sdf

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
    from ..core.errors import PrimNotFoundError
    from .author import looks_scope

    pairs = list(assignments.items()) if isinstance(assignments, Mapping) else list(assignments)
    if not pairs:
        raise InputError("no assignments given; expected PRIM_PATH=PROMPT")
    for path, _ in pairs:
        check_prim_path(str(path))
        if not stage.GetPrimAtPath(str(path)):
            raise PrimNotFoundError(f"prim {path} is not on the stage")
    override = Override(override)
    prompts = list(dict.fromkeys(" ".join(p.split()) for _, p in pairs))
    preds = predict(prompts, predictor=predictor)
    result = AssignResult(predictions={p.prompt: p for p in preds})
    scope = looks_scope(stage, looks)
    result.materials = author_looks(stage, preds, mdl=mdl, mdl_module_dir=mdl_module_dir, scope=scope)
    targets = sorted({str(p) for p, _ in pairs})  # sorted: bind_object finds targets below a prim by bisection
    for path, prompt in pairs:
        mat = result.materials[" ".join(prompt.split())]
        route = routes.get(str(path)) if routes else None
        done = bind_object(stage, str(path), mat, purpose=purpose, override=override, keep_below=targets, route=route)
        result.bindings.extend(done.bindings)
        result.kept.extend(done.kept)
        if done.main is not None:
            result.main_surfaces.append(done.main)
    return result


def candidates(prompt: str, k: int, predictor: str | None = None) -> list[str]:
    """The prompt and up to ``k - 1`` alternatives: the same words with the next-nearest material nouns, looked
    up with the chosen predictor's own encoder, knowledge database and vocabulary.

    "worn oak" -> ["worn oak", "worn <2nd nearest wood>", ...] - ranked by Chroma similarity to the noun.
    """
    from ..predictors.prompt import parse_prompt
    from ..predictors.registry import get_predictor

    text = " ".join(prompt.split())
    if k <= 1:
        return [text]
    pred = get_predictor(predictor)
    enc, db = getattr(pred, "encoder", None), getattr(pred, "db", None)
    if enc is None or db is None:
        raise InputError(f"--variants: predictor {pred.name!r} has no knowledge database to draw candidates from")
    parse = getattr(pred, "parse", None)
    noun = (parse(text) if parse is not None else parse_prompt(text, nouns=getattr(pred, "nouns", None))).noun
    hits = db.query("materials", enc.encode([noun]), k=4 * k)[0]
    out = [text]
    low = text.lower()
    seen = {noun}
    for h in hits:
        name = str(h.metadata["name"])
        if name in seen or len(out) >= k:
            continue
        seen.add(name)
        i = low.rfind(noun)
        out.append((text[:i] + name + text[i + len(noun) :]) if i >= 0 else f"{text} {name}")
    return out


def add_lookdev_variants(
    stage: Usd.Stage,
    result: AssignResult,
    k: int,
    predictor: str | None = None,
    mdl: MdlShader | str = MdlShader.OMNI_SURFACE,
    mdl_module_dir: str | None = None,
    scope: Any = None,
) -> dict[str, list[str]]:
    """Offer the ``k`` best candidate looks per bound prim through a variant set of our own.

    Each bound prim's binding is re-pointed at a *switch* material ``<Looks>/Lookdev/<Prim>`` that holds the
    variant set :data:`LOOKDEV_SET`; each variant internally references one candidate look, the first (the
    chosen look) is selected. The variant set lives on the switch material, not on the bound prim, so
    instance roots keep sharing their prototypes and an asset's own variant sets are never touched.
    Returns bound prim path -> variant names, in rank order.
    """
    from pxr import Sdf

    from ..core.names import look_name, unique_name
    from .author import looks_scope

    if not 1 <= k <= 16:
        raise InputError(f"--variants {k}: expected a number of looks between 1 and 16")
    by_prompt: dict[str, list[str]] = {p: candidates(p, k, predictor) for p in result.predictions}
    extra = list(dict.fromkeys(c for cs in by_prompt.values() for c in cs if c not in result.predictions))
    base = Sdf.Path(str(scope)) if scope is not None else looks_scope(stage)
    if extra:
        preds = predict(extra, predictor=predictor)
        result.predictions.update({p.prompt: p for p in preds})
        result.materials.update(author_looks(stage, preds, mdl=mdl, mdl_module_dir=mdl_module_dir, scope=base))
    mat_prompt = {str(m.GetPath()): p for p, m in result.materials.items()}
    switches = base.AppendChild("Lookdev")
    out: dict[str, list[str]] = {}
    for b in result.bindings:
        prompt = mat_prompt.get(b.material)
        if prompt is None or b.bound_on in out:
            continue
        parent = stage.GetPrimAtPath(switches)
        taken = {c.GetName() for c in parent.GetAllChildren()} if parent else set()
        name = unique_name(look_name(b.bound_on.rsplit("/", 1)[-1]), taken)
        if not parent:
            UsdGeom.Scope.Define(stage, switches)
        switch = UsdShade.Material.Define(stage, switches.AppendChild(name))
        vset = switch.GetPrim().GetVariantSets().AddVariantSet(LOOKDEV_SET)
        names: list[str] = []
        for cand in by_prompt[prompt]:
            mat = result.materials[cand]
            vname = unique_name(mat.GetPath().name, set(names))
            vset.AddVariant(vname)
            vset.SetVariantSelection(vname)
            with vset.GetVariantEditContext():
                switch.GetPrim().GetReferences().AddInternalReference(mat.GetPath())
            names.append(vname)
        vset.SetVariantSelection(names[0])
        purpose = Purpose(b.purpose) if b.purpose in ("full", "preview") else Purpose.ALL
        UsdShade.MaterialBindingAPI.Apply(stage.GetPrimAtPath(b.bound_on)).Bind(
            switch, bindingStrength=b.strength, materialPurpose=purpose_token(purpose)
        )
        out[b.bound_on] = names
    return out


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
    from ..core.errors import NoMaterialPhraseError
    from ..text.encode import default_encoder
    from ..text.paragraph import parse_text
    from .author import looks_scope, looks_scope_note
    from .match import match_mentions

    result = ApplyResult()
    parsed = parse_text(text) if text.strip() else None
    result.sentences = list(parsed.sentences) if parsed else []
    result.mentions = parsed.mentions if parsed else []
    report = match_mentions(stage, result.mentions, encoder=default_encoder())
    unloaded = _unloaded_payloads(stage)
    if unloaded:
        note = f"{unloaded} payload(s) not loaded: prims inside them cannot match (open with --load all)"
        result.notes.append(note)
        report.unmatched = [
            Unmatched(f"{u.reason}; {note}", u.mention, u.sentence, u.nearest) for u in report.unmatched
        ]
    no_mention = [Unmatched(s.reason, sentence=s) for s in (parsed.without_mentions if parsed else [])]
    report.unmatched = sorted(
        no_mention + list(report.unmatched),
        key=lambda u: u.mention.sentence if u.mention else (u.sentence.index if u.sentence else 0),
    )
    plan = plan_instances(stage, report)
    result.report = report
    result.prototypes = (prototype_count(stage),) * 2
    pairs = [(mt.prim, mt.mention.prompt) for mt in plan.matches] + list(extra)
    if not pairs:
        why = "no object/material phrase was found" if not result.mentions else "no mention matched a prim"
        rows = [_unmatched_row(u) for u in report.unmatched]
        first = f"; first: {rows[0].mention or rows[0].text!r}: {rows[0].reason}" if rows else ""
        raise NoMaterialPhraseError(
            f"nothing to bind: {why} (mentions: {len(result.mentions)}){first}", [r.to_json_dict() for r in rows]
        )
    if not dry_run:
        scope = looks_scope(stage, looks)
        if note := looks_scope_note(scope):
            result.notes.append(note)
        for route in plan.created:
            create_class(stage, route)
        result.assigned = assign(
            stage,
            pairs,
            predictor=predictor,
            purpose=purpose,
            mdl=mdl,
            mdl_module_dir=mdl_module_dir,
            override=override,
            looks=str(scope),
            routes=plan.routes,
        )
        result.prototypes = (result.prototypes[0], prototype_count(stage))
        if variants > 1:
            result.variants = add_lookdev_variants(
                stage, result.assigned, variants, predictor=predictor, mdl=mdl, mdl_module_dir=mdl_module_dir,
                scope=scope,
            )  # fmt: skip
    by_prim = {mt.prim: mt for mt in plan.matches}
    bound_on: dict[str, Binding] = {}
    for b in result.assigned.bindings:
        bound_on.setdefault(b.requested, b)
    for prim, prompt in pairs:
        mt = by_prim.get(prim)
        key = " ".join(prompt.split())
        mat = result.assigned.materials.get(key)
        got = bound_on.get(prim)
        result.rows.append(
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
    return result


def _unloaded_payloads(stage: Usd.Stage) -> int:
    loadable = stage.FindLoadable()
    loaded = set(stage.GetLoadSet())
    return sum(1 for p in loadable if p not in loaded)
