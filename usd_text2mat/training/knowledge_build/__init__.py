"""Rebuild the packaged knowledge base from the project's source data folder.

Developer tool, not used at run time. Run from the repository root::

    python -m usd_text2mat.training.knowledge_build PATH_TO_SHARED_DATA

``PATH_TO_SHARED_DATA`` is the folder holding ``physicallybased/``, ``materialx_presets/``,
``openpbr_examples/``, ``colors/``, ``ior/``, ``nltk_data/`` and ``norms/``. The outputs are written to
``usd_text2mat/materials/knowledge/data/`` with each source's licence beside them; ``SOURCES.md`` there lists them.
Every material row records the source it came from.

The rooms: :mod:`.values`, :mod:`.physicallybased`, :mod:`.presets`, :mod:`.curated`, :mod:`.colours`,
:mod:`.prompts`, :mod:`.build` (``main``).
"""

from __future__ import annotations

from .build import main
from .curated import blackbody

__all__ = ["blackbody", "main"]
