"""The coverage of each value's source over the built rows (``--coverage``)."""

from __future__ import annotations

import csv

from .rows import COLUMNS
from .sources import OUT

#: The sources a look value can come from, most specific first (``docs/lexicon.md``'s coverage table).
SOURCE_KINDS = ("refractiveindex.info", "curated", "colour table", "WordNet colour adjective", "WordNet gloss",
                "WordNet definition", "its finishes",
                "the name", "knowledge base", "parent")  # fmt: skip


def source_kind(source: str) -> str:
    """Which of :data:`SOURCE_KINDS` a look value's source is."""
    return next((k for k in SOURCE_KINDS if source.startswith(k)), source)


def coverage(rows: list[list[str]]) -> dict[str, dict[str, int]]:
    """Per look value (kind, colour, IOR, finishes): how many material entries take it from each source."""
    col = {c: i for i, c in enumerate(COLUMNS)}
    out: dict[str, dict[str, int]] = {}
    for value in ("kind", "color", "ior", "finish"):
        counts = dict.fromkeys(SOURCE_KINDS, 0)
        for r in rows:
            if r[col["role"]] == "material":
                counts[source_kind(r[col[f"{value}_source"]])] += 1
        out[value] = {k: v for k, v in counts.items() if v}
    return out


def coverage_table(rows: list[list[str]]) -> str:
    """docs/lexicon.md's coverage table: material entries per look value and source, and the names with a value
    of their own from a WordNet gloss (colour or surface)."""
    cov = coverage(rows)
    lines = ["| source | " + " | ".join(cov) + " |", "|---" * (len(cov) + 1) + "|"]
    for kind in SOURCE_KINDS:
        lines.append(f"| {kind} | " + " | ".join(str(cov[v].get(kind, 0)) for v in cov) + " |")
    col = {c: i for i, c in enumerate(COLUMNS)}
    mats = [r for r in rows if r[col["role"]] == "material"]
    gloss = [r for r in mats if "WordNet" in r[col["color_source"]] or "WordNet" in r[col["finish_source"]]]
    own = [r for r in mats if any(source_kind(r[col[f"{v}_source"]]) not in ("parent", "knowledge base")
                                  for v in ("kind", "color", "ior", "finish"))]  # fmt: skip
    lines.append("")
    lines.append(f"{len(mats)} material entries; {len(own)} with a value of their own (not the parent's or their own")
    lines.append(f"knowledge-base row's); {len(gloss)} ({100 * len(gloss) / len(mats):.0f} %) with a colour or surface")
    lines.append("from a WordNet gloss.")
    return "\n".join(lines)


def read_rows() -> list[list[str]]:
    """The packaged lexicon's rows (after its comment and header lines)."""
    lines = [ln for ln in OUT.read_text(encoding="utf-8").splitlines() if not ln.startswith("#")]
    return [r for r in csv.reader(lines[1:], delimiter="\t")]
