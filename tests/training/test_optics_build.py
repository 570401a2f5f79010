"""training/optics_build.py: the refractiveindex.info reader (issue 31) on small pages written here - the tests never
read ../shared. Expected values: N-BK7's Sellmeier coefficients (SCHOTT datasheet) give n_d = 1.5168 at 587.6 nm;
Fresnel at normal incidence for n = 0.2, k = 3.0 gives F0 = ((n-1)^2 + k^2) / ((n+1)^2 + k^2)."""

from __future__ import annotations

from pathlib import Path

import pytest

from usd_text2mat.training.optics_build import book_names, formula_n, optics_for, page_nk

BK7 = [0.0, 1.03961212, 0.00600069867**0.5, 0.231792344, 0.0200179144**0.5, 1.01046945, 103.560653**0.5]


def test_sellmeier_gives_bk7s_datasheet_index() -> None:
    assert formula_n(1, BK7, 0.5876) == pytest.approx(1.5168, abs=2e-4)
    c2 = [BK7[0], BK7[1], BK7[2] ** 2, BK7[3], BK7[4] ** 2, BK7[5], BK7[6] ** 2]  # formula 2 takes C squared
    assert formula_n(2, c2, 0.5876) == pytest.approx(formula_n(1, BK7, 0.5876))
    assert formula_n(5, [1.5, 0.004, -2], 0.5) == pytest.approx(1.5 + 0.004 / 0.25)  # Cauchy
    with pytest.raises(ValueError, match="formula 12"):
        formula_n(12, [1.0], 0.5)


def test_book_names_are_the_names_in_brackets() -> None:
    assert book_names("Al<sub>2</sub>O<sub>3</sub> (Aluminium sesquioxide, Sapphire, Alumina)") == (
        "aluminium sesquioxide", "sapphire", "alumina")  # fmt: skip
    assert book_names("TiN (Titanium nitride)") == ("titanium nitride",)  # a formula is no name: TiN is not tin
    assert book_names("Stainless steel") == ("stainless steel",)


METAL_PAGE = """\
REFERENCES: |
    A. Author. Metal optics.
DATA:
  - type: tabulated nk
    data: |
        0.40 0.2 3.0
        0.70 0.2 3.0
"""
CATALOG = """\
- SHELF: main
  name: main
  content:
    - BOOK: Xm
      name: "Xm (Shinium)"
      content:
        - PAGE: A
          name: a
          data: main/X/metal.yml
    - BOOK: Xg
      name: "Xg (Clearite, Crown)"
      content:
        - PAGE: B
          name: b
          data: main/X/glass.yml
"""


def _db(tmp_path: Path) -> Path:
    (tmp_path / "data" / "main" / "X").mkdir(parents=True)
    (tmp_path / "data" / "main" / "X" / "metal.yml").write_text(METAL_PAGE, encoding="utf-8")
    coefficients = " ".join(map(str, BK7))
    glass = "REFERENCES: B. Author\nDATA:\n  - type: formula 1\n    wavelength_range: 0.3 2.5\n"
    glass += f"    coefficients: {coefficients}\n"
    (tmp_path / "data" / "main" / "X" / "glass.yml").write_text(glass, encoding="utf-8")
    (tmp_path / "catalog-nk.yml").write_text(CATALOG, encoding="utf-8")
    return tmp_path


def test_a_metal_gets_its_f0_and_a_dielectric_its_ior(tmp_path: Path) -> None:
    db = _db(tmp_path)
    assert page_nk(db / "data" / "main" / "X" / "metal.yml", 0.55) == (pytest.approx(0.2), pytest.approx(3.0))
    got = optics_for(db, ["shinium", "clearite", "unknownium"])
    f0 = (0.8**2 + 9) / (1.2**2 + 9)
    assert got["shinium"].kind == "metal" and got["shinium"].f0 == pytest.approx((f0, f0, f0), abs=1e-4)
    assert "main/Xm/A" in got["shinium"].page and "A. Author" in got["shinium"].page
    assert got["clearite"].kind == "dielectric" and got["clearite"].ior == pytest.approx(1.5168, abs=1e-3)
    assert "unknownium" not in got
