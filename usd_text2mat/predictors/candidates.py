"""Candidate looks for a prompt: the same words with the next-nearest material nouns ("worn oak" -> "worn oak",
"worn walnut", ...), for ``apply --variants`` and the lookdev page's swatches."""

from __future__ import annotations

from ..core.errors import InputError
from .prompt import parse_prompt
from .registry import get_predictor

__all__ = ["candidate_prompts"]


def candidate_prompts(prompt: str, k: int, predictor: str | None = None) -> list[str]:
    """The prompt and up to ``k - 1`` alternatives: the same words with the next-nearest material nouns, looked
    up with the chosen predictor's own encoder, knowledge database and vocabulary.

    "worn oak" -> ["worn oak", "worn <2nd nearest wood>", ...] - ranked by Chroma similarity to the noun.
    """
    text = " ".join(prompt.split())
    if k <= 1:
        return [text]
    pred = get_predictor(predictor)
    enc, db = getattr(pred, "encoder", None), getattr(pred, "db", None)
    if enc is None or db is None:
        raise InputError(f"--variants: predictor {pred.name!r} has no knowledge database to draw candidates from")
    parse = getattr(pred, "parse", None)
    noun = (parse(text) if parse is not None else parse_prompt(text, nouns=getattr(pred, "nouns", None))).noun
    hits = db.query("materials", enc.encode([noun]), k=4 * k)[0]
    out = [text]
    low = text.lower()
    seen = {noun}
    for h in hits:
        name = str(h.metadata["name"])
        if name in seen or len(out) >= k:
            continue
        seen.add(name)
        i = low.rfind(noun)
        out.append((text[:i] + name + text[i + len(noun) :]) if i >= 0 else f"{text} {name}")
    return out
