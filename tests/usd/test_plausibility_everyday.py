"""Issue 14's done-when table: >= 95 % of 60 everyday prompts show what a shading reference says they must
(skin and wax scatter, car paints are coated, syrups and bottle glass are tinted media, bright metals are neutral,
patinas are rough green minerals, no metal is black, plastics are plausible), and the linter finds nothing
implausible in any of them - for the learned model and for retrieval."""

from __future__ import annotations

import pytest

from usd_text2mat.predictors.registry import predict
from usd_text2mat.usd.plausibility import check_surface, surface_values

from .everyday import ROWS


def test_table_has_sixty_distinct_prompts_over_seven_expectations() -> None:
    assert len(ROWS) >= 60 and len({r[0] for r in ROWS}) == len(ROWS)
    assert len({r[1] for r in ROWS}) == 7


@pytest.mark.parametrize("predictor", ["learned", "retrieval"])
def test_everyday_table_holds_and_is_linter_clean(predictor: str) -> None:
    preds = {p.prompt: p.params for p in predict([r[0] for r in ROWS], predictor=predictor)}
    implausible = {
        prompt: [f.rule for f in check_surface(surface_values(preds[prompt])) if f.severity == "implausible"]
        for prompt, _, _ in ROWS
    }
    assert not any(implausible.values()), {k: v for k, v in implausible.items() if v}
    misses = [f"{prompt} ({kind})" for prompt, kind, check in ROWS if not check(preds[prompt])]
    assert len(ROWS) - len(misses) >= 0.95 * len(ROWS), misses
