"""Looks inside instances, authored where the prototypes take their opinions from: a class the instances inherit.

A prim inside an instance (an instance proxy) cannot be edited, and a binding on the instance root reaches every
part of it at once. To give a *part* of instanced objects its own look while instancing is kept, the binding goes
on the matching prim under a class that every named instance inherits (``/_class_/teapot/geo/.../Lid``): the
class is in the stage's own layer stack, so its opinions reach every instance's prototype equally and the
prototype count is unchanged. The class is the one the instances already inherit when its inheritors are exactly
the named instances (intent-vfx layouts, Kitchen-Set-style ``class`` prims); otherwise, when the named instances
are every instance of their prototypes, a class of our own is created and each of them inherits it. A part
mention that names only some instances of a prototype would split the prototype: it is refused with the reason.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from pxr import Pcp, Sdf, Usd

from ..text.paragraph import ObjectMention
from .match import Match, MatchReport, Unmatched

__all__ = [
    "ClassRoute",
    "InstancePlan",
    "class_members",
    "create_class",
    "instance_root",
    "plan_instances",
    "prototype_count",
]

#: Where classes of our own go (the usual home of classes in production layouts).
CLASS_SCOPE = "/_class_"


@dataclass(frozen=True, slots=True)
class ClassRoute:
    """Opinions for prims under ``instance`` (a representative instance root) are authored under ``class_path``.

    ``members`` are the prims that inherit the class (all of them named by the mention); ``created`` says the
    class and the inherit arcs on ``members`` are ours to author (:func:`create_class`)."""

    instance: str
    class_path: str
    members: tuple[str, ...]
    created: bool

    def target(self, path: str) -> str:
        """The class path that ``path`` (at or below :attr:`instance`) is authored on."""
        return str(Sdf.Path(path).ReplacePrefix(Sdf.Path(self.instance), Sdf.Path(self.class_path)))

    @property
    def note(self) -> str:
        made = "a class of our own that they now inherit" if self.created else "the class they inherit"
        return (
            f"inside {len(self.members)} instance(s): authored on {self.class_path}, {made}"
            + " (instancing kept, prototypes unchanged)"
        )


@dataclass
class InstancePlan:
    """What to bind once instances are accounted for.

    ``matches``: the matches to bind, those inside routed instances moved onto the route's representative instance
    (one per distinct part); ``routes``: representative prim path -> its route; the rest were moved to the
    report's ``unmatched``/``conflicts`` with their reasons."""

    matches: list[Match] = field(default_factory=list)
    routes: dict[str, ClassRoute] = field(default_factory=dict)

    @property
    def created(self) -> list[ClassRoute]:
        return list({r.class_path: r for r in self.routes.values() if r.created}.values())


def instance_root(prim: Usd.Prim) -> Usd.Prim | None:
    """The instance a binding on ``prim`` has to go on (itself when it is one), or None outside instances."""
    while prim and not prim.IsPseudoRoot():
        if prim.IsInstance():
            return prim
        if not prim.IsInstanceProxy():
            return None
        prim = prim.GetParent()
    return None


def prototype_count(stage: Usd.Stage) -> int:
    return len(stage.GetPrototypes())


def _inherited_classes(prim: Usd.Prim) -> list[str]:
    """Classes in the stage's own layer stack that ``prim`` inherits (direct or implied), strongest first."""
    index = prim.GetPrimIndex()
    root = index.rootNode
    out: list[str] = []
    todo = list(root.children)
    while todo:
        node = todo.pop(0)
        if node.arcType == Pcp.ArcTypeInherit and node.layerStack == root.layerStack:
            out.append(str(node.path))
        todo.extend(node.children)
    return list(dict.fromkeys(out))


class _Classes:
    """Who inherits which class on a stage, computed once per plan (only stages with part mentions in instances)."""

    def __init__(self, stage: Usd.Stage) -> None:
        self.members: dict[str, set[str]] = {}
        for prim in stage.Traverse():
            if not (prim.HasAuthoredInherits() or prim.IsInstance()):
                continue
            for c in _inherited_classes(prim):
                self.members.setdefault(c, set()).add(str(prim.GetPath()))


def class_members(stage: Usd.Stage, class_path: str) -> list[str]:
    """Every prim on ``stage`` that inherits ``class_path`` (directly or implied), sorted."""
    return sorted(_Classes(stage).members.get(class_path, set()))


def _asset_name(root: Usd.Prim) -> str:
    """A class name for an instance's asset: its first reference or payload's prim name, else the root's."""
    todo = list(root.GetPrimIndex().rootNode.children)
    while todo:
        node = todo.pop(0)
        if node.arcType in (Pcp.ArcTypeReference, Pcp.ArcTypePayload) and node.path != Sdf.Path.absoluteRootPath:
            return node.path.name
        todo.extend(node.children)
    return root.GetName()


def _route(stage: Usd.Stage, roots: frozenset[str], classes: _Classes) -> ClassRoute | None:
    rep = min(roots)
    prim = stage.GetPrimAtPath(rep)
    for c in _inherited_classes(prim):
        if classes.members.get(c, set()) == roots:
            return ClassRoute(rep, c, tuple(sorted(roots)), created=False)
    protos = {str(stage.GetPrimAtPath(r).GetPrototype().GetPath()) for r in roots}
    every = {str(i.GetPath()) for p in protos for i in stage.GetPrimAtPath(p).GetInstances()}
    if every != roots:
        return None
    scope = stage.GetPrimAtPath(CLASS_SCOPE)
    taken = {c.GetName() for c in scope.GetAllChildren()} if scope else set()
    base = f"usd_text2mat_{_asset_name(prim)}"
    name, i = base, 1
    while name in taken:
        i += 1
        name = f"{base}_{i}"
    return ClassRoute(rep, f"{CLASS_SCOPE}/{name}", tuple(sorted(roots)), created=True)


def plan_instances(stage: Usd.Stage, report: MatchReport) -> InstancePlan:
    """Route the matches inside instances; refuse what cannot be met without splitting a prototype.

    * A mention with a part inside instances (a lid, a seat) is routed through a class (module docstring);
      a whole-object mention of the same instances goes the same way, so the part keeps its own look.
    * A part mention naming only some instances of a prototype binds nothing there: unmatched, with the reason.
    * Two mentions with different prompts on one routed prim, or on one instance root, are a conflict: the
      earlier mention keeps it, the other is reported (never a silent last-wins).
    * A whole-object mention not routed binds the instance roots (``strongerThanDescendants``); on instances whose
      parts are routed it would hide those parts' looks, so it is dropped there and reported as a conflict.
    """
    plan = InstancePlan()
    inside: dict[int, list[tuple[Match, str, str]]] = {}  # mention id -> (match, instance root, path below it)
    mentions: dict[int, Match] = {}
    for mt in report.matches:
        root = instance_root(stage.GetPrimAtPath(mt.prim))
        if root is None:
            plan.matches.append(mt)
            continue
        rp = str(root.GetPath())
        inside.setdefault(id(mt.mention), []).append((mt, rp, mt.prim[len(rp) :]))
        mentions.setdefault(id(mt.mention), mt)
    if not inside:
        return plan
    classes: _Classes | None = None
    routes: dict[frozenset[str], ClassRoute | None] = {}
    order = sorted(inside, key=lambda k: mentions[k].mention.span)
    named = {k: frozenset(rp for _, rp, _ in inside[k]) for k in order}
    with_parts = [k for k in order if any(rel for _, _, rel in inside[k])]
    for k in with_parts:
        if named[k] not in routes:
            classes = classes or _Classes(stage)
            routes[named[k]] = _route(stage, named[k], classes)
    owner: dict[str, Match] = {}  # routed representative path or instance root -> the match that binds it
    lost: dict[int, list[_Lost]] = {}  # mention id -> where it lost
    routed_roots = {r for rt in routes.values() if rt for r in rt.members}
    for k in order:
        mt0 = mentions[k]
        route = routes.get(named[k])
        if route is None and k in with_parts:
            report.unmatched.append(
                Unmatched(
                    f"names parts inside {len(named[k])} instance(s) that share prototypes with instances it does"
                    + " not name: a look on only some of them would split the prototype, so nothing is bound for it"
                    + " (name every instance, or make them non-instanceable first)",
                    mention=mt0.mention,
                )
            )
            continue
        for mt, rp, rel in inside[k]:
            if route is not None:
                key = route.instance + rel
                moved = Match(mt.mention, key, mt.score, f"{mt.why}; {route.note}")
            elif rp in routed_roots:  # a whole-object look on the roots would hide the class's part looks
                lost.setdefault(k, []).append(_Lost(rp, None))
                continue
            else:
                key, moved = rp, mt
            first = owner.get(key)
            if first is None:
                owner[key] = moved
                plan.matches.append(moved)
                if route is not None:
                    plan.routes[key] = route
            elif first.mention.prompt != mt.mention.prompt:
                lost.setdefault(k, []).append(_Lost(key, first))
    for k, rows in lost.items():
        _report_lost(report, mentions[k].mention, rows)
    return plan


@dataclass(frozen=True, slots=True)
class _Lost:
    """A prim a mention does not bind: another mention's match keeps it (``winner``), or None when a whole-object
    look on the instance root would hide class part looks."""

    prim: str
    winner: Match | None


def _report_lost(report: MatchReport, m: ObjectMention, rows: list[_Lost]) -> None:
    hidden = [r.prim for r in rows if r.winner is None]
    if hidden:
        more = f" and {len(hidden) - 1} more" if len(hidden) > 1 else ""
        report.conflicts.append(
            f"{hidden[0]}{more}: {m.object!r} ({m.prompt!r}) would bind the instance roots and hide the looks"
            + " other mentions give their parts through the class; not bound there"
        )
    by_winner: dict[int, list[_Lost]] = {}
    for r in rows:
        if r.winner is not None:
            by_winner.setdefault(id(r.winner.mention), []).append(r)
    for group in by_winner.values():
        w = group[0].winner
        assert w is not None
        more = f" and {len(group) - 1} more" if len(group) > 1 else ""
        report.conflicts.append(
            f"{group[0].prim}{more}: kept {w.mention.object!r} ({w.mention.prompt!r}) over {m.object!r}"
            + f" ({m.prompt!r}): both would bind it inside instances"
        )
    report.unmatched.append(
        Unmatched(
            f"inside instances another mention already gives a look ({len(rows)} prim(s), see conflicts):"
            + " nothing is bound there and instancing is kept",
            mention=m,
        )
    )


def create_class(stage: Usd.Stage, route: ClassRoute) -> None:
    """Author the class of a created route on the edit target and make every member inherit it."""
    stage.CreateClassPrim(route.class_path)
    for path in route.members:
        stage.GetPrimAtPath(path).GetInherits().AddInherit(route.class_path)
