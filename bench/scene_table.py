"""Score a scene-paragraph table: mention precision and recall of `apply` on real usd-wg assets (issue 22).

    .venv/bin/python bench/scene_table.py tests/data/scene_dev.tsv          # development rows (any time)
    .venv/bin/python bench/scene_table.py tests/data/scene_holdout.tsv      # held out: once, at the end of the work

Each table row is a mention a user means: the asset (under ../shared/usd_assets), a paragraph id, the paragraph,
the object as written and the prims that must take that look (``|``-separated fnmatch patterns on prim paths;
``-``: it must bind nothing). Every paragraph is applied once to a fresh in-memory edit of its asset (nothing is
written) with the retrieval predictor; the geometry a mention's look reaches (the gprims and subsets at or below
where it was bound - in every instance when it went on a class they inherit - whose resolved look is that
mention's material) is compared with the patterns.

* a *produced* mention is every distinct mention that bound something; it is correct when it is a row of the
  table, binds at least one prim, and every prim it bound matches that row's patterns;
* an *expected* mention is every row; it is recalled when its produced mention is correct and every pattern
  matched a bound prim ("-" rows: recalled when nothing was bound for it).

Precision = correct produced / produced, recall = recalled / expected; every miss is listed with its reason.
"""

from __future__ import annotations

import argparse
import csv
import fnmatch
import sys
from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
ASSETS = ROOT.parent / "shared" / "usd_assets"


@dataclass(frozen=True)
class Row:
    asset: str
    pid: str
    paragraph: str
    obj: str
    expected: tuple[str, ...]  # () = must bind nothing


def read(path: Path) -> list[Row]:
    with path.open(encoding="utf-8", newline="") as fh:
        lines = [ln for ln in fh if not ln.startswith("#")]
    out = []
    for r in csv.DictReader(lines, delimiter="\t"):
        expected = () if r["expected"] == "-" else tuple(r["expected"].split("|"))
        # "Pyramid_EdgeCreases" as written: the parser reads it as words ("pyramid edgecreases")
        out.append(Row(r["asset"], r["id"], r["paragraph"], r["object"].lower().replace("_", " "), expected))
    return out


@dataclass
class Applied:
    """One paragraph applied: mention object -> the prims its look reached, and what ``unmatched`` reported
    (mention objects, and the texts of sentences or clauses reported whole), lower case, with their reasons."""

    bound: dict[str, set[str]]
    reported: dict[str, str]

    def reason_for(self, obj: str) -> str | None:
        """Why the row's object bound nothing, when ``unmatched`` says; None: it was dropped silently."""
        for said, why in self.reported.items():
            if _same(said, obj) or f" {obj} " in f" {said} ":
                return why
        return None


def bound_by_mention(asset: Path, paragraph: str) -> Applied:
    """What one paragraph applied in memory bound, and what it reported unmatched."""
    from pxr import Usd

    from usd_text2mat import apply_text
    from usd_text2mat.core.errors import NoMaterialPhraseError

    stage = Usd.Stage.Open(str(asset))
    stage.SetEditTarget(stage.GetSessionLayer())
    try:
        res = apply_text(stage, paragraph, predictor="retrieval")
    except NoMaterialPhraseError as e:
        said = {str(u.get("mention") or u.get("text", "")).lower(): str(u.get("reason", "")) for u in e.unmatched}
        return Applied({}, said)
    out: dict[str, set[str]] = defaultdict(set)
    for row in res.rows:
        if row.mention is not None and row.material:
            for path in reached(stage, row.prim, row.bound_on or row.prim):
                out[row.mention.lower()] |= covered(stage, path, row.material)
    said = {(u.mention or u.text).lower(): u.reason for u in res.unmatched}
    return Applied(out, said)


def reached(stage: object, prim: str, bound_on: str) -> list[str]:
    """The prims a binding stands for: itself, or - when it went on a class so that instances take it (the row's
    prim is in a representative instance) - the same path in every instance that inherits the class."""
    from usd_text2mat.usd.instancing import class_members, instance_root

    root = instance_root(stage.GetPrimAtPath(prim))  # type: ignore[attr-defined]
    if root is None or bound_on == prim or prim.startswith(bound_on + "/"):
        return [bound_on]
    rel = prim[len(str(root.GetPath())) :]
    class_root = bound_on[: len(bound_on) - len(rel)] if rel else bound_on
    return [m + rel for m in class_members(stage, class_root)]  # type: ignore[arg-type]


def covered(stage: object, path: str, material: str) -> set[str]:
    """The geometry a binding on ``path`` reaches: the gprims and subsets at or below it (a mesh with subsets by
    its subsets) whose resolved look is now ``material`` - parts a whole-object look leaves with their own looks
    are not reached."""
    from pxr import Usd, UsdGeom, UsdShade

    prim = stage.GetPrimAtPath(path)  # type: ignore[attr-defined]
    if not prim:
        return {path}
    found = set()
    for p in Usd.PrimRange(prim, Usd.TraverseInstanceProxies()):
        if p.IsA(UsdGeom.Subset) or (
            p.IsA(UsdGeom.Gprim) and not UsdGeom.Subset.GetAllGeomSubsets(UsdGeom.Imageable(p))
        ):
            mat, _ = UsdShade.MaterialBindingAPI(p).ComputeBoundMaterial()
            if mat and str(mat.GetPath()) == material:
                found.add(str(p.GetPath()))
    return found


#: Words after which the rest of a mention qualifies it ("the spouts of the teapots", "the lights on the roof").
_LINKS = ("of", "on", "in", "at", "for", "from", "with", "without", "near", "under", "above")


def _same(produced: str, written: str) -> bool:
    """Whether a produced mention is the table row's: the same object, or one with more words before it ("the
    rear tyres" for "tyres") or a qualifying phrase after it ("the spouts of the teapots" for "spouts")."""
    if produced == written or produced.endswith(" " + written) or written.endswith(" " + produced):
        return True
    return any(produced.startswith(f"{written} {link} ") for link in _LINKS)


def score(rows: list[Row]) -> tuple[float, float, list[str]]:
    """(precision, recall, misses); a miss of a row that bound nothing says the reason ``unmatched`` gave, or that
    the mention was dropped silently."""
    by_paragraph: dict[tuple[str, str], list[Row]] = defaultdict(list)
    for r in rows:
        by_paragraph[(r.asset, r.pid)].append(r)
    produced = correct = recalled = 0
    misses: list[str] = []
    for (asset, pid), group in sorted(by_paragraph.items()):
        applied = bound_by_mention(ROOT / asset if asset.startswith("tests/") else ASSETS / asset, group[0].paragraph)
        bound = applied.bound
        for mention, prims in sorted(bound.items()):
            produced += 1
            row = next((r for r in group if _same(mention, r.obj)), None)
            if row is None:
                misses.append(f"{pid} extra mention {mention!r} bound {sorted(prims)[:3]}")
                continue
            wrong = [p for p in prims if not any(fnmatch.fnmatchcase(p, pat) for pat in row.expected)]
            if wrong or not row.expected:
                misses.append(f"{pid} {mention!r} bound outside {row.expected or 'nothing'}: {sorted(wrong)[:3]}")
            else:
                correct += 1
        for r in group:
            got = next((p for m, p in bound.items() if _same(m, r.obj)), set())
            if not r.expected:
                recalled += not got
                continue
            unmet = [pat for pat in r.expected if not any(fnmatch.fnmatchcase(p, pat) for p in got)]
            wrong = [p for p in got if not any(fnmatch.fnmatchcase(p, pat) for pat in r.expected)]
            if got and not unmet and not wrong:
                recalled += 1
            elif not got:
                why = applied.reason_for(r.obj)
                within = [m for m in bound if r.obj in m.split() or r.obj in m]
                said = f"reported: {why}" if why is not None else f"read within {within[0]!r}" if within else ""
                said = said or "SILENTLY DROPPED"
                misses.append(f"{r.pid} {r.obj!r}: bound nothing (expected {r.expected}; {said})")
            elif unmet:
                misses.append(f"{r.pid} {r.obj!r}: nothing bound on {unmet}")
    precision = correct / produced if produced else 0.0
    return precision, recalled / len(rows) if rows else 0.0, misses


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("table", type=Path)
    a = ap.parse_args()
    if not ASSETS.is_dir():
        print(f"needs {ASSETS} (the usd-wg assets)")
        return 2
    rows = read(a.table)
    precision, recall, misses = score(rows)
    print(f"{a.table}: {len(rows)} mentions in {len({(r.asset, r.pid) for r in rows})} paragraphs")
    print(f"mention precision {precision:.3f}, recall {recall:.3f}")
    for m in misses:
        print("  miss:", m)
    print(f"{sum('SILENTLY DROPPED' in m for m in misses)} expected mention(s) dropped silently")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
