"""``author_looks``: predictions authored as looks and bound to prims, in one call."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

from pxr import Usd, UsdShade

from ...core.options import MdlShader
from ...core.params import MaterialPrediction
from .binding import Binding
from .looks import define_look
from .main_surface import KeptPart, MainSurface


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
