"""What the command line prints: JSON on stdout, ``Warning:`` lines on stderr, and the terminal tables of
``predict`` and ``apply``."""

from __future__ import annotations

import json
import sys
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

from ...core.explain import Explain

if TYPE_CHECKING:  # the USD side loads with the command that needs it (pxr and the matcher: ~0.5 s)
    from ...usd.apply_report import ApplyFileReport, BindingRow


def emit_json(obj: Any) -> None:
    sys.stdout.write(json.dumps(obj, indent=2, sort_keys=True) + "\n")


WARNED: list[str] = []


def warn(msg: str) -> None:
    WARNED.append(msg)
    sys.stderr.write(f"Warning: {msg}\n")


def params_table(preds: Sequence[Any]) -> str:
    cols = [
        ("metal", "base_metalness"),
        ("rough", "specular_roughness"),
        ("spec", "specular_weight"),
        ("aniso", "specular_roughness_anisotropy"),
        ("coat", "coat_weight"),
        ("fuzz", "fuzz_weight"),
        ("sss", "subsurface_weight"),
        ("trans", "transmission_weight"),
        ("ior", "specular_ior"),
    ]
    w = max([len(p.prompt) for p in preds] + [6])
    lines = [f"{'prompt':<{w}}  {'base_color (linear)':<20} " + " ".join(f"{c:>5}" for c, _ in cols)]
    for p in preds:
        d = p.params.to_dict()
        rgb = "(" + ", ".join(f"{c:.2f}" for c in d["base_color"]) + ")"
        lines.append(f"{p.prompt:<{w}}  {rgb:<20} " + " ".join(f"{d[k]:5.2f}" for _, k in cols))
        lobes = p.params.lobes()
        if lobes:
            lines.append(f"{'':<{w}}  + " + ", ".join(f"{k} {short(v)}" for k, v in lobes.items()))
    return "\n".join(lines)


def explain_lines(e: Explain) -> list[str]:
    """``predict --explain`` as text: how each word was read, then where each value came from."""
    lines = [f"  {w.words!r:24} {w.role:10} {w.why}" for w in e.reading]
    lines.append(f"  values from {e.values_from} (nearest material {e.material.matched!r}, {e.material.weight:.2f})")
    ident = e.identity
    kind = f"  kind {ident.kind}" + (f" (the name's: {ident.kind_of_name})" if ident.kind_of_name else "")
    lines += [kind] + [f"    {note}" for note in (ident.kept, ident.substance) if note]
    for label, src in (
        ("base_color", e.base_color),
        ("transmission_weight", e.transmission_weight),
        ("specular_ior", e.specular_ior),
        ("lobes", e.lobes),
    ):
        lines.append(f"  {label}: {src.how}")
        lines += [
            f"    {r.matched!r} weight {r.weight:.2f}" + ("" if r.value is None else f" value {r.value:.3g}")
            for r in src.rows
        ]
    if e.finishes:
        lines.append("  finishes: " + ", ".join(e.finishes))
    return lines


def short(v: Any) -> str:
    if isinstance(v, list):
        return "(" + ", ".join(f"{c:.2f}" for c in v) + ")"
    if isinstance(v, bool):
        return "on" if v else "off"
    return f"{v:.4g}"


#: Prims listed one per line for one look; past this the look is one line with a count (the report has them all).
MAX_PRIMS_PER_LINE = 12


def print_apply(report: ApplyFileReport, dry_run: bool) -> None:
    d = report.decisions
    print_bindings(d.bindings)
    for u in d.unmatched:
        if u.mention is None:
            print(f"no binding: sentence {(u.sentence or 0) + 1} {u.text!r}: {u.reason}")
            continue
        near = ", ".join(f"{n.prim} ({n.score:.2f})" for n in u.nearest)
        print(f"unmatched: {u.mention!r} ({u.prompt!r}): {u.reason}" + (f"; nearest: {near}" if near else ""))
    if d.kept_parts:
        objs = sorted({k.object for k in d.kept_parts})
        print(
            f"kept {len(d.kept_parts)} part(s) with their own looks on {', '.join(objs)} (--override all restyles them)"
        )
    for m in d.main_surfaces:
        runner = f"; runner-up {m.runner_up or '(no look)'} {m.runner_up_share:.0%}" if m.runner_up else ""
        print(
            f"main surface of {m.object}: {m.look or '(parts without a look)'}"
            + f" ({m.share:.0%} of the visible surface{runner}; name a part to restyle another)"
        )
    for c in d.conflicts:
        print(f"conflict: {c}")
    if d.repeated_mentions:
        print(f"{d.repeated_mentions} repeated mention(s) (same object and material as an earlier one) merged")
    for prim, names in d.variants.items():
        print(f"lookdev variants on {prim}: {', '.join(names)} (selected: {names[0]})")
    before, after = d.prototypes
    if before:
        on = {
            r.bound_on
            for r in d.bindings
            if r.bound_on and r.bound_on != r.prim and not r.prim.startswith(r.bound_on + "/")
        }  # a binding away from its prim and its ancestors went on a class the instances inherit
        classes = sorted(c for c in on if not any(c.startswith(o + "/") for o in on))
        via = f"; looks inside instances authored on {', '.join(classes)}" if classes else ""
        kept = "kept" if before == after or dry_run else "CHANGED"
        print(f"instancing {kept}: {before} prototype(s) before, {after} after{via}")
    if not dry_run:
        seen = f"camera {report.preview_camera}" if report.preview_camera else "framed automatically"
        print(f"wrote {report.output}" + (f" and {report.preview} ({seen})" if report.preview else ""))


def print_bindings(rows: Sequence[BindingRow]) -> None:
    """One line per binding; a look bound on many prims (a layout's 494 teapots) is one line with a count (the
    report lists every prim)."""
    groups: dict[tuple[str, str, str], list[BindingRow]] = {}
    for r in rows:
        groups.setdefault((str(r.mention), r.prompt, str(r.material)), []).append(r)
    lines: list[tuple[str, BindingRow]] = []
    for g in groups.values():
        if len(g) <= MAX_PRIMS_PER_LINE:
            lines += [(r.prim + (f" (in {r.instances} instances)" if r.instances else ""), r) for r in g]
        else:
            lines.append((f"{g[0].prim} and {len(g) - 1} more prims", g[0]))
    if lines:
        wp = max(len(p) for p, _ in lines)
        wm = max(len(str(r.mention)) for _, r in lines)
        print(f"{'prim':<{wp}}  {'mention':<{wm}}  {'score':>5}  prompt -> material")
        for p, r in lines:
            mat = r.material or "(dry run)"
            print(f"{p:<{wp}}  {str(r.mention):<{wm}}  {r.score:5.2f}  {r.prompt!r} -> {mat}")
