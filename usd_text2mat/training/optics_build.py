"""Measured optics from the refractiveindex.info database (Polyanskiy, *Sci. Data* 11, 94, 2024; CC0).

Developer tool, not used at run time: :mod:`.appearance_build` calls it to write ``knowledge/data/optics.tsv``.
The database is a folder of YAML files: ``database/catalog-nk.yml`` lists shelves of books (one material each,
``"Al<sub>2</sub>O<sub>3</sub> (Aluminium sesquioxide, Sapphire, Alumina)"``) of pages (one measurement each),
and every page is a YAML file whose ``DATA`` is tabulated ``n``/``k``/``nk`` over wavelength (µm) or one of the
database's nine dispersion formulas (:func:`formula_n`, as the database's "Dispersion formulas" document
defines them). For a material name this module finds its book, picks a page (the curated ``3d`` shelf's
page where it has one, else the first page in catalogue order that covers the wavelengths) and gives

* a metal's F0 tint: normal-incidence Fresnel reflectance ``((n-1)^2+k^2)/((n+1)^2+k^2)`` at 650, 550 and
  450 nm as linear R, G, B;
* a dielectric's IOR: ``n`` at 589 nm.

A page is a metal's when ``k`` at 550 nm is at least 1 or its F0 there is at least
:data:`usd_text2mat.materials.limits.MIN_METAL_F0` (silicon's 0.36: it looks like a metal, as in
physicallybased.info).
"""

from __future__ import annotations

import html
import re
from bisect import bisect_left
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import yaml

from ..materials.limits import MIN_METAL_F0

__all__ = ["Book", "Optics", "formula_n", "page_nk", "read_catalog", "optics_for"]

#: Wavelengths (µm) of the R, G, B F0 samples and of the IOR.
RGB_UM = (0.65, 0.55, 0.45)
IOR_UM = 0.589
#: Shelves searched by material name (``specs`` holds manufacturers' glass codes; ``3d`` picks pages).
SHELVES = ("main", "organic", "glass", "other")
_TAG = re.compile(r"<[^>]+>")


@dataclass(frozen=True, slots=True)
class Page:
    shelf: str
    book: str
    page: str
    title: str
    data: str  # path under database/data


@dataclass(frozen=True, slots=True)
class Book:
    """One catalogue book: its names (lower case, formula and the names in brackets) and pages in order."""

    shelf: str
    book: str
    title: str
    names: tuple[str, ...]
    pages: tuple[Page, ...]


@dataclass(frozen=True, slots=True)
class Optics:
    """A material's measured optics: ``kind`` metal or dielectric, F0 (R, G, B) for a metal, IOR for a
    dielectric, ``k`` at 550 nm, and the page they come from (``shelf/book/page`` and its first reference)."""

    name: str
    kind: str
    f0: tuple[float, float, float] | None
    ior: float | None
    page: str
    reference: str
    k550: float = 0.0  # extinction coefficient at 550 nm (0: a clear medium)


def book_names(title: str) -> tuple[str, ...]:
    """``"Al<sub>2</sub>O<sub>3</sub> (Aluminium sesquioxide, Sapphire, Alumina)"`` -> ``("aluminium
    sesquioxide", "sapphire", "alumina")``; ``"Stainless steel"`` -> ``("stainless steel",)``. A formula before
    the brackets is no name ("TiN" is not tin)."""
    text = html.unescape(_TAG.sub("", title)).strip()
    head, _, rest = text.partition(" (")
    names = [n.strip() for n in (rest.rstrip(")") if rest else head).split(",")]
    return tuple(dict.fromkeys(n.lower() for n in names if n))


def read_catalog(db: Path) -> tuple[list[Book], list[Book]]:
    """The books of :data:`SHELVES`, and the ``3d`` shelf's pages as one-page books named by their titles
    ("Water (H2O)", "Sapphire (Al2O3)": the database's own choice of page for a material)."""
    cat = yaml.safe_load((db / "catalog-nk.yml").read_text(encoding="utf-8"))
    books: list[Book] = []
    chosen: list[Book] = []
    for shelf in cat:
        if "SHELF" not in shelf:
            continue
        for book in shelf["content"]:
            if "BOOK" not in book:
                continue
            pages = tuple(
                Page(shelf["SHELF"], str(book["BOOK"]), str(p["PAGE"]), str(p.get("name", "")), str(p["data"]))
                for p in book.get("content", ())
                if "PAGE" in p
            )
            if shelf["SHELF"] == "3d":
                chosen += [Book("3d", p.book, p.title, _page_names(p.title), (p,)) for p in pages]
            elif shelf["SHELF"] in SHELVES:
                title = str(book["name"])
                books.append(Book(shelf["SHELF"], str(book["BOOK"]), title, book_names(title), pages))
    return books, chosen


def _page_names(title: str) -> tuple[str, ...]:
    """A ``3d`` page's names: "Brass (Cu-Zn alloy)" -> ("brass",); "Soda-lime glass - Clear" -> ("soda-lime
    glass - clear",)."""
    return (html.unescape(_TAG.sub("", title)).split(" (")[0].strip().lower(),)


def formula_n(kind: int, c: list[float], um: float) -> float:
    """Refractive index at ``um`` µm from dispersion formula ``kind`` (1-9) with coefficients ``c`` (C1, C2...),
    as the refractiveindex.info "Dispersion formulas" document defines them."""
    w2 = um * um
    if kind == 1:  # Sellmeier: n^2 - 1 = C1 + sum C_i w^2 / (w^2 - C_{i+1}^2)
        return (1 + c[0] + sum(c[i] * w2 / (w2 - c[i + 1] ** 2) for i in range(1, len(c) - 1, 2))) ** 0.5
    if kind == 2:  # Sellmeier-2: n^2 - 1 = C1 + sum C_i w^2 / (w^2 - C_{i+1})
        return (1 + c[0] + sum(c[i] * w2 / (w2 - c[i + 1]) for i in range(1, len(c) - 1, 2))) ** 0.5
    if kind == 3:  # polynomial: n^2 = C1 + sum C_i w^C_{i+1}
        return (c[0] + sum(c[i] * um ** c[i + 1] for i in range(1, len(c) - 1, 2))) ** 0.5
    if kind == 4:  # RefractiveIndex.INFO: two Sellmeier-like terms and a polynomial
        c = c + [0.0] * (17 - len(c))
        n2 = c[0] + c[1] * um ** c[2] / (w2 - c[3] ** c[4]) + c[5] * um ** c[6] / (w2 - c[7] ** c[8])
        return (n2 + sum(c[i] * um ** c[i + 1] for i in range(9, len(c) - 1, 2))) ** 0.5
    if kind == 5:  # Cauchy: n = C1 + sum C_i w^C_{i+1}
        return c[0] + sum(c[i] * um ** c[i + 1] for i in range(1, len(c) - 1, 2))
    if kind == 6:  # gases: n - 1 = C1 + sum C_i / (C_{i+1} - w^-2)
        return 1 + c[0] + sum(c[i] / (c[i + 1] - 1 / w2) for i in range(1, len(c) - 1, 2))
    if kind == 7:  # Herzberger
        c = c + [0.0] * (6 - len(c))
        d = 1 / (w2 - 0.028)
        return c[0] + c[1] * d + c[2] * d * d + c[3] * w2 + c[4] * w2 * w2 + c[5] * w2**3
    if kind == 8:  # Retro: (n^2 - 1) / (n^2 + 2) = C1 + C2 w^2 / (w^2 - C3) + C4 w^2
        r = c[0] + c[1] * w2 / (w2 - c[2]) + c[3] * w2
        return ((1 + 2 * r) / (1 - r)) ** 0.5
    if kind == 9:  # Exotic
        return (c[0] + c[1] / (w2 - c[2]) + c[3] * (um - c[4]) / ((um - c[4]) ** 2 + c[5])) ** 0.5
    raise ValueError(f"dispersion formula {kind}: expected 1-9")


def _interp(table: list[tuple[float, ...]], col: int, um: float) -> float | None:
    xs = [r[0] for r in table]
    if not xs or um < xs[0] or um > xs[-1]:
        return None
    j = bisect_left(xs, um)
    if xs[j] == um or j == 0:
        return table[j][col]
    t = (um - xs[j - 1]) / (xs[j] - xs[j - 1])
    return table[j - 1][col] + t * (table[j][col] - table[j - 1][col])


@cache
def _page(path: Path) -> tuple[list[dict[str, object]], str]:
    doc = yaml.safe_load(path.read_text(encoding="utf-8"))
    ref = html.unescape(_TAG.sub("", str(doc.get("REFERENCES", "")))).strip().splitlines()
    return list(doc.get("DATA", ())), " ".join(x.strip() for x in ref[:3])[:160]


def page_nk(path: Path, um: float) -> tuple[float | None, float]:
    """(n, k) of a data page at ``um`` µm: n None when the page does not cover ``um``; k 0 when it gives none."""
    n: float | None = None
    k = 0.0
    for block in _page(path)[0]:
        kind = str(block["type"])
        if kind.startswith("formula"):
            lo, hi = (float(x) for x in str(block["wavelength_range"]).split())
            if lo <= um <= hi:
                n = formula_n(int(kind.split()[1]), [float(x) for x in str(block["coefficients"]).split()], um)
        elif kind.startswith("tabulated"):
            table = [tuple(float(x) for x in ln.split()) for ln in str(block["data"]).splitlines() if ln.strip()]
            if kind == "tabulated nk":
                n = _interp(table, 1, um) if n is None else n
                k = _interp(table, 2, um) or k
            elif kind == "tabulated n":
                n = _interp(table, 1, um) if n is None else n
            elif kind == "tabulated k":
                k = _interp(table, 1, um) or k
    return n, k


def _f0(n: float, k: float) -> float:
    return ((n - 1) ** 2 + k * k) / ((n + 1) ** 2 + k * k)


def optics_of(db: Path, name: str, page: Page) -> Optics | None:
    """The page's optics, or None when it does not cover the visible wavelengths."""
    path = db / "data" / page.data
    samples = [page_nk(path, um) for um in RGB_UM]
    if any(n is None for n, _ in samples):
        return None
    f0 = tuple(round(_f0(n, k), 4) for n, k in samples if n is not None)
    n550, k550 = samples[1]
    cite = f"refractiveindex.info {page.shelf}/{page.book}/{page.page} ({_page(path)[1]})"
    if k550 >= 1.0 or f0[1] >= MIN_METAL_F0:
        return Optics(name, "metal", (f0[0], f0[1], f0[2]), None, cite, _page(path)[1], k550)
    n589, _ = page_nk(path, IOR_UM)
    if n589 is None:
        return None
    return Optics(name, "dielectric", None, round(min(n589, 3.0), 4), cite, _page(path)[1], k550)


def optics_for(db: Path, names: list[str]) -> dict[str, Optics]:
    """Measured optics for each of ``names`` (lower case) that names a catalogue book: its ``3d`` shelf page,
    else its book's first page in catalogue order covering 450-650 nm."""
    books, chosen = read_catalog(db)
    by_name: dict[str, Book] = {}
    for b in chosen + books:  # the 3d shelf's page first
        for n in b.names:
            by_name.setdefault(n, b)
    out: dict[str, Optics] = {}
    for name in names:
        book = by_name.get(name)
        if book is None:
            continue
        for p in book.pages:
            got = optics_of(db, name, p)
            if got is not None:
                out[name] = got
                break
    return out
