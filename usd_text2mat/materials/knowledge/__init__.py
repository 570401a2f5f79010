"""The packaged material knowledge base: materials, colour names, IOR table, finish adjectives.

Everything here is plain data read from ``knowledge/data`` (see ``SOURCES.md`` there); loading is cached.
"""

from __future__ import annotations

import csv
import json
from dataclasses import dataclass
from functools import cache
from importlib import resources
from typing import Any

from ...core.params import MaterialParams

__all__ = [
    "MaterialEntry",
    "colors",
    "data_path",
    "ior_table",
    "material_entries",
    "index_entries",
    "material_nouns",
    "noun_names",
]


@dataclass(frozen=True, slots=True)
class MaterialEntry:
    """One knowledge-base row: a material noun with its parameters and provenance."""

    name: str
    aliases: tuple[str, ...]
    category: str
    params: MaterialParams
    source: str
    license: str
    priority: int  # 0 measured (physicallybased.info), 1 curated, 2 OpenPBR examples, 3 MaterialX examples


def data_path(name: str) -> Any:
    """A ``Traversable`` for a file under ``knowledge/data``."""
    return resources.files(__package__).joinpath("data", name)


@cache
def material_entries() -> tuple[MaterialEntry, ...]:
    """Every material row, all sources, in file order."""
    rows = json.loads(data_path("materials.json").read_text(encoding="utf-8"))
    return tuple(
        MaterialEntry(
            name=r["name"],
            aliases=tuple(r["aliases"]),
            category=r["category"],
            params=MaterialParams.from_dict(r["params"]),
            source=r["source"],
            license=r["license"],
            priority=int(r["priority"]),
        )
        for r in rows
    )


@cache
def index_entries() -> tuple[MaterialEntry, ...]:
    """One row per distinct noun: the highest-priority (measured first) source wins."""
    best: dict[str, MaterialEntry] = {}
    for e in material_entries():
        if e.name not in best or e.priority < best[e.name].priority:
            best[e.name] = e
    return tuple(sorted(best.values(), key=lambda e: e.name))


@cache
def noun_names() -> frozenset[str]:
    """Every indexed material noun ("brass", "cast iron")."""
    return frozenset(e.name for e in index_entries())


@cache
def material_nouns() -> frozenset[str]:
    """Every indexed material noun and alias."""
    return noun_names() | frozenset(a for e in index_entries() for a in e.aliases)


@cache
def colors() -> dict[str, tuple[float, float, float]]:
    """Colour name (lower case, single-spaced) -> the linear Rec.709 reflectance of a surface of that colour
    (albedo within real surfaces' range and Pointer's gamut; ``training/knowledge_build/colours.py: reflectance``)."""
    return {name: rgb for name, (rgb, _, _) in _color_table().items()}


@cache
def display_colors() -> dict[str, tuple[float, float, float]]:
    """Colour name -> the named colour itself as the lists give it (linear Rec.709; a screen colour)."""
    return {name: shown for name, (_, shown, _) in _color_table().items()}


@cache
def metal_tints() -> dict[str, tuple[float, float, float]]:
    """Colour name -> the F0 that colour word gives a bare metal (only names light enough to tint one)."""
    return {name: tint for name, (_, _, tint) in _color_table().items() if tint is not None}


Rgb = tuple[float, float, float]


@cache
def _color_table() -> dict[str, tuple[Rgb, Rgb, Rgb | None]]:
    out: dict[str, tuple[Rgb, Rgb, Rgb | None]] = {}
    lines = data_path("colors.tsv").read_text(encoding="utf-8").splitlines()
    col = {name: i for i, name in enumerate(lines[0].split("\t"))}  # split directly: on every cold start

    def rgb(f: list[str], prefix: str) -> Rgb:
        return (float(f[col[prefix + "r"]]), float(f[col[prefix + "g"]]), float(f[col[prefix + "b"]]))

    for line in lines[1:]:
        f = line.split("\t")
        tint = rgb(f, "metal_") if f[col["metal_r"]] else None
        out[f[col["name"]]] = (rgb(f, ""), rgb(f, "display_"), tint)
    return out


@cache
def color_sources() -> dict[str, str]:
    with data_path("colors.tsv").open(encoding="utf-8", newline="") as fh:
        return {rec["name"]: rec["source"] for rec in csv.DictReader(fh, delimiter="\t")}


@cache
def ior_table() -> dict[str, float]:
    """Medium name -> refractive index at ~589 nm (Hecht, *Optics*)."""
    with data_path("ior.tsv").open(encoding="utf-8", newline="") as fh:
        return {rec["name"].replace("_", " "): float(rec["ior_589nm"]) for rec in csv.DictReader(fh, delimiter="\t")}
