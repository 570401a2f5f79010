"""Compose the stages: predictions -> looks on a stage -> bindings. Takes and returns in-memory objects."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from pxr import Usd, UsdGeom, UsdShade

from .author import Binding, MdlShader, Purpose, bind_material, define_look
from .errors import InputError
from .params import MaterialPrediction
from .predictors import predict

__all__ = ["ApplyResult", "AssignResult", "add_lookdev_variants", "apply_text", "assign", "author_looks", "candidates"]

#: Name of the variant set ``--variants`` authors on each bound object.
LOOKDEV_SET = "lookdev"


@dataclass
class AssignResult:
    predictions: dict[str, MaterialPrediction] = field(default_factory=dict)
    materials: dict[str, UsdShade.Material] = field(default_factory=dict)
    bindings: list[Binding] = field(default_factory=list)


def author_looks(
    stage: Usd.Stage,
    predictions: Sequence[MaterialPrediction],
    mdl: MdlShader | str = MdlShader.OMNI_SURFACE,
    mdl_module_dir: str | None = None,
) -> dict[str, UsdShade.Material]:
    """One Material per distinct prompt; returns prompt -> Material.

    ``mdl_module_dir`` (relative to the output layer) makes each MDL shader reference a standalone module
    there (see :func:`usd_text2mat.author.define_look`).
    """
    out: dict[str, UsdShade.Material] = {}
    for pred in predictions:
        if pred.prompt not in out:
            out[pred.prompt] = define_look(stage, pred, mdl=mdl, mdl_module_dir=mdl_module_dir)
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
    strengths: Mapping[str, str] | None = None,
) -> AssignResult:
    """Predict a look per distinct prompt, author it, and bind it to each prim path.

    ``strengths`` optionally maps a prim path to its binding strength (default weakerThanDescendants).

    Every prim path is checked before anything is authored, so a bad path leaves the stage untouched.
    """
    from .author import looks_scope
    from .errors import PrimNotFoundError

    pairs = list(assignments.items()) if isinstance(assignments, Mapping) else list(assignments)
    if not pairs:
        raise InputError("no assignments given; expected PRIM_PATH=PROMPT")
    for path, _ in pairs:
        check_prim_path(str(path))
        if not stage.GetPrimAtPath(str(path)):
            raise PrimNotFoundError(f"prim {path} is not on the stage")
    prompts = list(dict.fromkeys(p for _, p in pairs))
    preds = predict(prompts, predictor=predictor)
    result = AssignResult(predictions={p.prompt: p for p in preds})
    looks_scope(stage)
    result.materials = author_looks(stage, preds, mdl=mdl, mdl_module_dir=mdl_module_dir)
    for path, prompt in pairs:
        mat = result.materials[" ".join(prompt.split())]
        strength = (strengths or {}).get(path)
        result.bindings.extend(bind_material(stage, path, mat, purpose=purpose, strength=strength))
    return result


def candidates(prompt: str, k: int, db: Any = None) -> list[str]:
    """The prompt and up to ``k - 1`` alternatives: the same words with the next-nearest material nouns
    (``db``: an open knowledge database to reuse).

    "worn oak" -> ["worn oak", "worn <2nd nearest wood>", ...] - ranked by Chroma similarity to the noun.
    """
    from .encode import default_encoder
    from .predictors import parse_prompt
    from .vectordb import open_db

    text = " ".join(prompt.split())
    if k <= 1:
        return [text]
    noun, _mods, _fins, _color = parse_prompt(text)
    enc = default_encoder()
    hits = (db or open_db(enc)).query("materials", enc.encode([noun]), k=4 * k)[0]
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
) -> dict[str, list[str]]:
    """Move each authored binding into a ``lookdev`` variant set holding the ``k`` best candidate looks.

    A variant opinion is weaker than a local one, so the binding authored by :func:`assign` on the prim is
    removed from the edit layer and re-authored inside each variant; the first variant (the chosen look) is
    selected. Subset bindings stay as they are. Returns prim path -> variant names, in rank order.
    """
    from .names import unique_name

    if not 1 <= k <= 16:
        raise InputError(f"--variants {k}: expected a number of looks between 1 and 16")
    layer = stage.GetEditTarget().GetLayer()
    from .encode import default_encoder
    from .vectordb import open_db

    db = open_db(default_encoder())  # one connection for every prompt's candidates
    by_prompt: dict[str, list[str]] = {p: candidates(p, k, db) for p in result.predictions}
    extra = list(dict.fromkeys(c for cs in by_prompt.values() for c in cs if c not in result.predictions))
    if extra:
        preds = predict(extra, predictor=predictor)
        result.predictions.update({p.prompt: p for p in preds})
        result.materials.update(author_looks(stage, preds, mdl=mdl, mdl_module_dir=mdl_module_dir))
    mat_prompt = {str(m.GetPath()): p for p, m in result.materials.items()}
    out: dict[str, list[str]] = {}
    for b in result.bindings:
        prim = stage.GetPrimAtPath(b.bound_on)
        if not prim or prim.IsA(UsdGeom.Subset) or b.bound_on in out:
            continue
        prompt = mat_prompt.get(b.material)
        if prompt is None:
            continue
        all_purpose = b.purpose in ("", "all", "allPurpose")
        rel_name = "material:binding" if all_purpose else f"material:binding:{b.purpose}"
        spec = layer.GetPrimAtPath(b.bound_on)
        if spec is None or rel_name not in spec.relationships:
            continue
        spec.RemoveProperty(spec.relationships[rel_name])
        vset = prim.GetVariantSets().AddVariantSet(LOOKDEV_SET)
        names: list[str] = []
        for cand in by_prompt[prompt]:
            mat = result.materials[cand]
            vname = unique_name(mat.GetPath().name, set(names))
            vset.AddVariant(vname)
            vset.SetVariantSelection(vname)
            with vset.GetVariantEditContext():
                purpose = Purpose.ALL if all_purpose else Purpose(b.purpose)
                UsdShade.MaterialBindingAPI.Apply(prim).Bind(
                    mat, bindingStrength=b.strength, materialPurpose=purpose.token
                )
            names.append(vname)
        vset.SetVariantSelection(names[0])
        out[b.bound_on] = names
    return out


@dataclass
class ApplyResult:
    """Everything ``apply`` decided: mentions, matches, bindings and what was not understood."""

    mentions: list[Any] = field(default_factory=list)
    report: Any = None
    assigned: AssignResult = field(default_factory=AssignResult)
    rows: list[dict[str, Any]] = field(default_factory=list)
    unmatched: list[dict[str, Any]] = field(default_factory=list)
    variants: dict[str, list[str]] = field(default_factory=dict)

    def to_json_dict(self) -> dict[str, Any]:
        return {
            "bindings": self.rows,
            "variants": self.variants,
            "unmatched": self.unmatched,
            "conflicts": list(self.report.conflicts) if self.report else [],
            "repeated_mentions": self.report.repeated if self.report else 0,
            "materials": [
                dict(p.to_json_dict(), path=str(self.assigned.materials[k].GetPath()))
                for k, p in self.assigned.predictions.items()
            ],
        }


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
) -> ApplyResult:
    """Parse ``text``, match mentions to prims, author one look per distinct prompt and bind.

    ``extra`` holds explicit ``(prim_path, prompt)`` pairs (``--assign``) applied after the paragraph's.
    With ``dry_run`` nothing is authored; the result still lists every decision.
    """
    from .encode import default_encoder
    from .errors import NoMaterialPhraseError
    from .match import has_descendant, match_mentions
    from .parse import parse

    result = ApplyResult()
    result.mentions = parse(text) if text.strip() else []
    report = match_mentions(stage, result.mentions, encoder=default_encoder())
    result.report = report
    result.unmatched = [
        {
            "mention": m.object,
            "prompt": m.prompt,
            "span": list(m.span),
            "nearest": [{"prim": p, "score": s} for p, s in near],
        }
        for m, near in report.unmatched
    ]
    pairs = [(mt.prim, mt.mention.prompt) for mt in report.matches] + list(extra)
    if not pairs:
        why = "no object/material phrase was found" if not result.mentions else "no mention matched a prim"
        raise NoMaterialPhraseError(f"nothing to bind: {why} (mentions: {len(result.mentions)})")
    # A described object wins over bindings authored below it (the Teapot's mesh binding, say), unless this
    # run also binds something below it ("the chair is oak; its seat is leather").
    targets = [p for p, _ in pairs]
    ordered = sorted(targets)
    strengths = {
        p: "weakerThanDescendants" if has_descendant(p, ordered) else "strongerThanDescendants" for p in targets
    }
    if not dry_run:
        result.assigned = assign(
            stage,
            pairs,
            predictor=predictor,
            purpose=purpose,
            mdl=mdl,
            mdl_module_dir=mdl_module_dir,
            strengths=strengths,
        )
        if variants > 1:
            result.variants = add_lookdev_variants(
                stage, result.assigned, variants, predictor=predictor, mdl=mdl, mdl_module_dir=mdl_module_dir
            )
    by_prim = {mt.prim: mt for mt in report.matches}
    bound_on = {b.requested: b for b in result.assigned.bindings}
    for prim, prompt in pairs:
        mt = by_prim.get(prim)
        key = " ".join(prompt.split())
        mat = result.assigned.materials.get(key)
        b = bound_on.get(prim)
        result.rows.append(
            {
                "prim": prim,
                "mention": mt.mention.object if mt else None,
                "prompt": key,
                "material": str(mat.GetPath()) if mat else None,
                "score": mt.score if mt else 1.0,
                "bound_on": b.bound_on if b else None,
                "why": mt.why if mt else "--assign",
            }
        )
    return result
