"""A look for a whole object: its main surface (the body words, else the largest share of area) restyled,
parts with looks of their own kept unless asked."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from pxr import Usd, UsdGeom, UsdShade

from ...core.errors import PrimNotFoundError
from ...core.options import Override, Purpose
from ..geometry import triangle_area, world_triangles
from ..instancing import ClassRoute
from ..naming import name_words
from ..visibility import visible_shares
from .binding import Binding, bind_material, bind_one, purpose_token


@dataclass(frozen=True, slots=True)
class KeptPart:
    """A part of a restyled object that keeps its own look (``override=main``)."""

    object: str
    part: str
    material: str
    area: float


@dataclass(frozen=True, slots=True)
class MainSurface:
    """Which look of a restyled object's parts was taken for its main surface, and the runner-up: shares of the
    object's visible surface (:func:`usd_text2mat.usd.visibility.visible_shares`)."""

    object: str
    look: str
    share: float
    runner_up: str
    runner_up_share: float


@dataclass
class ObjectBinding:
    bindings: list[Binding]
    kept: list[KeptPart]
    main: MainSurface | None = None


#: Words of a child's name that make it the object's own body rather than a sub-part ("geo", "body", "shell").
BODY_WORDS = frozenset({"body", "shell", "hull", "chassis", "main"})


def _body_parts(root: Usd.Prim, parts: Sequence[Usd.Prim]) -> list[Usd.Prim]:
    """The parts of ``root``'s own body: those under children named like the object itself or only by tags
    (``/tractor/tractor``, ``/sedanAsset/Sedan``, ``geo``), not under sub-assets with names of their own
    (``wheel1``). All parts when no child is such a body, or when the object is one gprim."""
    own = set(name_words(root.GetName()))
    bodies = []
    for child in root.GetChildren():
        words = set(name_words(child.GetName()))
        if not words or words & own or words & BODY_WORDS:
            bodies.append(str(child.GetPath()) + "/")
    inside = [p for p in parts if any(str(p.GetPath()).startswith(b) for b in bodies)]
    return inside or list(parts)


def _area(prim: Usd.Prim, cache: UsdGeom.XformCache) -> float:
    """World-space surface area of a gprim or GeomSubset: meshes exactly (their world triangles), other gprims
    by their extent box scaled along the axes (the rotation is not applied: the figure kept parts report)."""
    import numpy as np

    gprim = prim.GetParent() if prim.IsA(UsdGeom.Subset) else prim
    if gprim.IsA(UsdGeom.Mesh) or not gprim.IsA(UsdGeom.Boundable):
        return triangle_area(world_triangles(prim, cache))
    ext = UsdGeom.Boundable(gprim).ComputeExtent(Usd.TimeCode.Default())
    if not ext or len(ext) != 2:
        return 0.0
    xf = np.array(cache.GetLocalToWorldTransform(gprim), dtype=np.float64)
    d = np.abs(np.array(ext[1]) - np.array(ext[0])) * np.abs(np.diag(xf)[:3])
    return float(2 * (d[0] * d[1] + d[1] * d[2] + d[0] * d[2]))


def _parts(root: Usd.Prim) -> list[Usd.Prim]:
    """Renderable leaves under ``root``: gprims (not guide/proxy), or their bound GeomSubsets."""
    out = []
    for prim in Usd.PrimRange(root, Usd.TraverseInstanceProxies(Usd.PrimDefaultPredicate)):
        if prim.IsA(UsdGeom.Imageable) and UsdGeom.Imageable(prim).GetPurposeAttr().Get() in (
            UsdGeom.Tokens.guide,
            UsdGeom.Tokens.proxy,
        ):
            continue
        if not prim.IsA(UsdGeom.Gprim):
            continue
        subsets = [
            s.GetPrim()
            for s in UsdShade.MaterialBindingAPI(prim).GetMaterialBindSubsets()
            if any(r.GetName().startswith("material:binding") for r in s.GetPrim().GetRelationships())
        ]
        out.extend(subsets or [prim])
    return out


def _below(path: str, targets: frozenset[str] | Sequence[str]) -> list[str]:
    """The paths of ``targets`` strictly below ``path`` (``targets`` sorted: binary search)."""
    import bisect

    ordered = targets if isinstance(targets, list) else sorted(targets)
    prefix = path + "/"
    i = bisect.bisect_left(ordered, prefix)
    out = []
    while i < len(ordered) and ordered[i].startswith(prefix):
        out.append(ordered[i])
        i += 1
    return out


def bind_object(
    stage: Usd.Stage,
    prim_path: str,
    material: UsdShade.Material,
    purpose: Purpose | str = Purpose.ALL,
    override: Override | str = Override.MAIN,
    keep_below: frozenset[str] | Sequence[str] = frozenset(),
    route: ClassRoute | None = None,
) -> ObjectBinding:
    """Give a whole object (a group or model) or a part (a gprim or subset) a look.

    A part is bound directly. For a whole object with ``override=main``, its renderable parts are grouped by
    the look they resolve to now: when they share one look (or none), the object is bound
    ``strongerThanDescendants`` and every part takes the new look; otherwise the object is bound
    ``weakerThanDescendants`` (parts without a look take it), the parts of the look covering the most surface
    area are bound directly, and the other parts keep their looks (returned in ``kept``). ``override=all``
    binds the object ``strongerThanDescendants``. Paths in ``keep_below`` (other targets of the same run) are
    never overridden. Instances cannot be split: without ``route`` a prim in or at an instance binds the
    instance root; with one, every edit goes on the prim's path under the route's class (same rules inside).
    """
    override = Override(override)
    purpose = Purpose(purpose)
    prim = stage.GetPrimAtPath(prim_path)
    if not prim:
        raise PrimNotFoundError(f"prim {prim_path} is not on the stage")
    below = _below(prim_path, keep_below)
    leaf = prim.IsA(UsdGeom.Subset) or (prim.IsA(UsdGeom.Gprim) and _parts(prim) == [prim])
    if leaf or (route is None and (prim.IsInstanceProxy() or prim.IsInstance())):
        strength = None if below or prim.IsA(UsdGeom.Subset) else UsdShade.Tokens.strongerThanDescendants
        return ObjectBinding(bind_material(stage, prim_path, material, purpose, strength, route), [])
    strong, weak = UsdShade.Tokens.strongerThanDescendants, UsdShade.Tokens.weakerThanDescendants
    if override is Override.ALL and not below:
        return ObjectBinding(bind_material(stage, prim_path, material, purpose, strong, route), [])
    by_look: dict[str, list[Usd.Prim]] = {}
    for part in _parts(prim):
        path = str(part.GetPath())
        if any(path == b or path.startswith(b + "/") for b in below):
            continue
        bound, _ = UsdShade.MaterialBindingAPI(part).ComputeBoundMaterial(purpose_token(purpose))
        by_look.setdefault(str(bound.GetPath()) if bound else "", []).append(part)
    if len(by_look) <= 1 and not below:
        return ObjectBinding(bind_material(stage, prim_path, material, purpose, strong, route), [])
    cache = UsdGeom.XformCache()  # areas only when the parts differ
    looks = {k: [(p, _area(p, cache)) for p in parts] for k, parts in by_look.items()}
    on = bind_one(prim, material, purpose, weak, route)  # the object itself, without bind_material's subset rule
    note = "object: main surface" + (f"; {route.note}" if route else "")
    records = [Binding(prim_path, str(on.GetPath()), str(material.GetPath()), purpose.value, weak, note)]
    main, chosen = _main_look(prim, by_look) if len(by_look) > 1 else (next(iter(by_look), ""), None)
    kept: list[KeptPart] = []
    for look, parts in sorted(looks.items()):
        for part, area in parts:
            if look and (look == main or override is Override.ALL):
                if part.IsInstanceProxy() and route is None:
                    continue  # cannot be edited; the object binding above reaches it only if it has no look
                records += bind_material(stage, part.GetPath(), material, purpose, weak, route)
            elif look:
                kept.append(KeptPart(prim_path, str(part.GetPath()), look, round(area, 6)))
    return ObjectBinding(records, kept, chosen)


def _main_look(prim: Usd.Prim, by_look: dict[str, list[Usd.Prim]]) -> tuple[str, MainSurface]:
    """The look covering most of the object's visible surface, among the looks of its own body's parts."""
    shares = visible_shares(prim.GetStage(), by_look)
    body = {p.GetPath() for p in _body_parts(prim, [p for ps in by_look.values() for p in ps])}
    allowed = [k for k, ps in by_look.items() if any(p.GetPath() in body for p in ps)]
    ranked = sorted(allowed, key=lambda k: (-shares[k], k != "", k))
    main = ranked[0]
    runner = ranked[1] if len(ranked) > 1 else ""
    return main, MainSurface(
        str(prim.GetPath()), main, round(shares[main], 4), runner, round(shares.get(runner, 0.0), 4) if runner else 0.0
    )
