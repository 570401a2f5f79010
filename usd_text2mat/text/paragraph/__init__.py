"""Scene paragraph -> ``ParsedText``: which objects are described with which material, sentence by sentence.

Sentences are split by Punkt and words tagged by NLTK's averaged-perceptron tagger, its weights vendored under
``knowledge/data/nltk_data`` (``nltk.download`` is never called) and run by :mod:`usd_text2mat.text.tagger`, which
imports neither ``nltk`` nor ``scipy``. On the tagged tokens a small grammar
chunks noun phrases and then reads the *role* each phrase plays, so a material is recognised by the
sentence's structure, not by membership in our noun table:

* copula:        "the fridge is brushed steel", "the wall is tadelakt", "the cups and plates are ..."
  (the whole subject is the object: "the iron gate is wrought iron" -> 'iron gate' / 'wrought iron');
* made of / in:  "the pawns are made of wenge", "a table made from oak", "chairs upholstered in velvet";
* participles:   "chairs painted pale blue", "the island is topped with quartz";
* imperative:    "make the bookshelf walnut", "paint the shutters olive green";
* prenominal:    "a worn oak table", "copper pots and pans" (bare coordinated nouns share the material);
* finish:        "marble countertops with a polished finish" (adds "polished").

A predicate becomes a prompt whatever its words (open vocabulary); word knowledge - the knowledge base's
material nouns, colour names, finish adjectives - only breaks ties: a prenominal word is a material only
when it is known to be one, a predicate that is a bare plural count noun ("covered in posters") or a
plain adjective ("the room is quiet") is not. Subjects are screened for concreteness with the Lancaster
perceptual norms (visual strength >= ``MIN_VISUAL`` = 2.5 of 5), as the paper screens prompts.

Every sentence is kept in the result with its mentions, or with the reason it has none.

The rooms, in reading order: :mod:`.vocabulary`, :mod:`.records`, :mod:`.words`, :mod:`.phrases`,
:mod:`.roles`, :mod:`.catalogue`, :mod:`.reader`.
"""

from __future__ import annotations

from ..inflection import singular
from .reader import parse, parse_text
from .records import DroppedClause, ObjectMention, ParsedSentence, ParsedText
from .vocabulary import MIN_VISUAL, visual_norms

__all__ = [
    "DroppedClause",
    "MIN_VISUAL",
    "ObjectMention",
    "ParsedSentence",
    "ParsedText",
    "parse",
    "parse_text",
    "singular",
    "visual_norms",
]
