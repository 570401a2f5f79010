"""Match parsed mentions to prims: name words + embedding similarity + hierarchy. No scene-specific tables.

A prim answers to every name the stage gives it - its own, a ``displayName``, ``assetInfo``, the object of an
``object_part`` name, or (when its own name is generic) its bound material's - each a
:class:`~usd_text2mat.usd.naming.NameSignal` with a weight (:mod:`usd_text2mat.usd.naming`). A
mention's head noun scores against a prim's head:

* the same word -> 1.0; the last part of a compound (``kettle`` in ``teakettle``) -> 0.95;
* a misspelling -> 0.9: one edit away, when the prim's word is no English word (``refridgerator``, not
  ``plane`` for ``plate``) - "English word" means a word of the Lancaster norms' 39,707;
* otherwise the MiniLM cosine of the two words (``fridge`` ~ ``refrigerator``, ``sofa`` ~ ``couch``).

A prim binds at :data:`BIND_THRESHOLD` or above; between :data:`NEAR_THRESHOLD` and it, the prim is a
near miss, reported and not bound. Both were chosen on ``tests/data/name_pairs.tsv`` (92 labelled pairs
in usd-wg, Kitchen-Set and DCC naming): the highest non-match there scores 0.62 (lamp ~ Light), the lowest
match 0.71 (mug ~ Cup); 0.66 sits between. tap ~ Faucet (0.46) is the one match missed.
Qualifiers of the mention ("upstairs lamps", "red team's helmets", "kitchen table") found in the prim's
name or an ancestor's name add :data:`QUALIFIER_BONUS` each, and only the best tier binds, so "the
upstairs lamps" binds the lamps under ``Upstairs_grp``.
Collective nouns ("the chess pieces", "the props") bind the components under the group they name.

Candidates are renderable geometry only: gprims, GeomSubsets, and the groups and models above them;
lights, cameras, materials and guide/proxy purposes never are. When a component and a prim inside it
both match, the component wins (the whole object); otherwise the most specific match wins.

The rooms: :mod:`.scores`, :mod:`.records`, :mod:`.candidates`, :mod:`.positions`, :mod:`.rules`,
:mod:`.matcher`.
"""

from __future__ import annotations

from .candidates import candidate_prims, geometryless_names, named_without_geometry
from .matcher import match_mentions
from .records import Match, MatchReport, Unmatched
from .scores import BIND_THRESHOLD, NEAR_THRESHOLD, head_score

__all__ = [
    "BIND_THRESHOLD",
    "Match",
    "MatchReport",
    "NEAR_THRESHOLD",
    "Unmatched",
    "candidate_prims",
    "geometryless_names",
    "head_score",
    "match_mentions",
    "named_without_geometry",
]
