"""The learned text -> BRDF predictor (the paper's autoencoder), run in NumPy - no torch at inference.

The model maps a text embedding to the 8 :data:`~usd_text2mat.core.params.LEARNED_FIELDS` (its sigmoid latent);
its decoder, used only in training, reconstructs the embedding. The looked-up values come from Chroma, as
in the paper, each a similarity-weighted sum of the ``k`` nearest text -> value entries:

* ``base_color``: a colour word in the prompt (exact colour-table match), else the nearest materials'
  colours; colour finishes ("dark", "bleached") then edit it;
* ``transmission_weight``: the ``transparency`` collection; transmission finishes edit it;
* ``specular_ior``: the ``ior`` collection;
* the OpenPBR lobes beyond those (:data:`~usd_text2mat.core.params.LOBE_FIELDS`: a medium's tint, scatter colour
  and radius, coat colour, thin film, emission...): the nearest material's, edited by the finishes. A colour
  word names the body colour, so the nearest material's own tint, scatter and fuzz colours give way to it; an
  oxidising finish on a copper alloy gives its verdigris patina.

Identity first (``docs/lexicon.md``): when a prompt names a known material, the documented rules' answer for it
(:meth:`~usd_text2mat.predictors.retrieval.KnowledgePredictor.reference`) decides the kind - metal, dielectric or
transparent - and the model refines values within it (:func:`keep_identity`); an unknown word WordNet files as a
substance that is no metal (:mod:`usd_text2mat.materials.substances`: "nitrile", "kaolin") is never made a metal by
the model. When the rules read *every* word
of such a prompt (a known name with known colours and finishes: the very prompts the model is trained to
reproduce from those rules), the rules' 8 values are used as they are (``rules_first``, on for every model but
the ``paper`` configuration, which runs the paper's method unaided); the model answers what the rules cannot
read - unseen nouns, adjectives the finish table lacks. ``explain["values_from"]`` says which.

The network itself (loading, validation, the NumPy forward pass) is :mod:`.learned_model`; its input rows
:mod:`.features`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace
from typing import TYPE_CHECKING, Any

import numpy as np

from ..core.errors import InputError
from ..core.explain import Explain, Identity, Match, ValueSource
from ..core.names import look_name
from ..core.params import (
    KIND_THRESHOLD,
    LEARNED_FIELDS,
    LOBE_FIELDS,
    SEE_THROUGH_ROUGHNESS,
    MaterialParams,
    MaterialPrediction,
)
from ..materials import knowledge
from ..materials.finishes import Finish, apply_finishes, copper_alloy, finish_for, patinate
from ..materials.lexicon import Lexicon
from ..materials.limits import (
    ANODIZED_F0,
    COATED,
    HIGH_INDEX_IOR,
    colour_of,
    dielectric_ior,
    keep_tint,
    plausible,
)
from ..materials.substances import clear_liquids, non_metal_substances
from ..text.encode import TextEncoder, default_encoder
from .features import F32, blended_base, features, softmax_weights
from .learned_model import FORMAT, LearnedModel, model_path
from .prompt import GENERIC_NOUN, FinishLookup, PromptParts, check_prompt
from .retrieval import KnowledgePredictor

if TYPE_CHECKING:
    from ..text.vectordb import Hit, KnowledgeDB

__all__ = ["FORMAT", "LearnedModel", "LearnedPredictor", "model_path"]

LOOKUP_K = 4


def _prefetch_if_new(encoder: TextEncoder, db: KnowledgeDB, nouns: list[str]) -> None:
    """A noun never embedded before means Chroma queries the cache cannot answer: connect in the background
    while the model loads and runs (a known noun's lookups are cached, so nothing is connected then)."""
    missing = getattr(encoder, "missing", None)
    prefetch = getattr(db, "prefetch", None)
    if missing is not None and prefetch is not None and missing(nouns):
        prefetch()


def _only(fins: Sequence[Finish], fields: set[str]) -> list[Finish]:
    out = []
    for f in fins:
        edits = {k: v for k, v in f.edits.items() if k in fields}
        if edits:
            out.append(Finish(f.word, edits, f.why, f.synonyms, f.oxide))
    return out


def read_by_rules(part: PromptParts, finish_lookup: FinishLookup) -> bool:
    """Whether the documented rules read every word of a prompt that names a known material, or of one with only
    colour and finish words (paint: "midnight blue metallic"): no adjective the finish table lacks (colours,
    finishes, forms, neutral and object words are all rules' words)."""
    named = part.named or part.noun == GENERIC_NOUN
    return named and all(finish_lookup(m) is not None for m in part.modifiers)


def rule_values(reference: MaterialParams) -> F32:
    """The 8 learned values of the rules' answer (the values the model is trained to reproduce for such prompts)."""
    return np.array([float(getattr(reference, f)) for f in LEARNED_FIELDS], np.float32)


#: The most roughness a clear liquid's surface takes (a liquid at rest is smooth: see-through).
LIQUID_ROUGHNESS = 0.05


def keep_identity(latent: F32, reference: MaterialParams | None, substance: bool = False) -> F32:
    """The learned values with the reference's metalness where the model would flip a named material between
    metal and dielectric ("14k gold", "scratched steel"): the model refines values within a material's kind, the
    name decides the kind. No reference (no known name): the model's values as they are, but no metalness for a
    ``substance`` (a word WordNet files as a substance that is no metal). A see-through name keeps its roughness
    where the model would frost it ("victorian cranberry glass", "mat_diamond_hq"): frosting is a finish word's
    to make, and the rules read every finish word."""
    j = LEARNED_FIELDS.index("base_metalness")
    if reference is None and substance and float(latent[j]) >= KIND_THRESHOLD:
        out = latent.copy()
        out[j] = 0.0
        return out
    if reference is None:
        return latent
    out = latent.copy()
    if (float(latent[j]) >= KIND_THRESHOLD) != reference.is_metal:
        out[j] = reference.base_metalness
    r = LEARNED_FIELDS.index("specular_roughness")
    if reference.is_see_through and float(latent[r]) >= SEE_THROUGH_ROUGHNESS:
        out[r] = reference.specular_roughness  # a clear name stays see-through: only a finish word frosts it
    return out


def _keep_kind(
    p: MaterialParams, reference: MaterialParams | None, nearest: MaterialParams, part: PromptParts
) -> tuple[MaterialParams, Identity]:
    """The final look with the named material's kind (metal / dielectric / transparent) and a dielectric's IOR
    (:func:`usd_text2mat.materials.limits.dielectric_ior`); the lexicon's own IOR for a high-index name; and what was
    kept, for ``explain``."""
    why = Identity(named=part.name if part.named else None, kind=p.kind)
    if reference is not None:
        why = replace(why, kind_of_name=reference.kind)
        if p.kind != reference.kind:
            why = replace(why, kept=f"{p.kind} -> {reference.kind}: the name decides what the material is")
            p = p.with_(
                base_metalness=reference.base_metalness,
                transmission_weight=reference.transmission_weight,
                specular_ior=reference.specular_ior,
            )
        if not p.is_metal and p.specular_ior > HIGH_INDEX_IOR and reference.specular_ior <= HIGH_INDEX_IOR:
            p = p.with_(specular_ior=reference.specular_ior)
    p = dielectric_ior(p, nearest)
    if part.entry is not None and part.entry.ior is not None and not p.is_metal:
        p = p.with_(specular_ior=part.entry.ior)
    return plausible(p, sourced_metal=reference is not None and reference.is_metal), why


class LearnedPredictor(KnowledgePredictor):
    """8 values from the autoencoder's latent, 3 looked up in Chroma (module doc)."""

    def __init__(
        self,
        model: LearnedModel | str = "default",
        encoder: TextEncoder | None = None,
        chroma_url: str | None = None,
        db: KnowledgeDB | None = None,
        entries: Sequence[knowledge.MaterialEntry] | None = None,
        finish_lookup: FinishLookup = finish_for,
        lex: Lexicon | None = None,
        rules_first: bool | None = None,
    ) -> None:
        """``rules_first``: a prompt the documented rules read completely takes their values (module doc);
        default: on, except for the ``paper`` configuration, which runs the paper's method unaided."""
        self.model = model if isinstance(model, LearnedModel) else LearnedModel.load(model_path(model))
        self.name = "learned:" + str(self.model.config.get("name", "model"))
        self.rules_first = self.model.config.get("name") != "paper" if rules_first is None else rules_first
        encoder = encoder or default_encoder()
        if encoder.name != self.model.encoder_name:
            raise InputError(
                f"model {self.model.path} was trained with text encoder {self.model.encoder_name!r}, "
                + f"but the current one is {encoder.name!r}; retrain with 'usd-text2mat train'"
            )
        self._knowledge(encoder, chroma_url, db, entries, finish_lookup, lex)
        self._params = {e.name: e.params for e in self.entries}

    def model_inputs(self, prompts: Sequence[str]) -> F32:
        """What the network sees for each prompt (for interpolation studies): ``(n, encoder_dims[0])``."""
        return self._lookup([check_prompt(p) for p in prompts])[1]

    def _lookup(self, clean: list[str]) -> tuple[list[PromptParts], F32, F32, list[list[Hit]]]:
        """Parse, embed (prompt, noun, modifier words) and fetch the nearest materials: the parsed prompts,
        the model inputs, the noun embeddings and the material hits."""
        parsed = [self.parse(p) for p in clean]
        words = sorted({m for pp in parsed for m in pp.modifiers})
        nouns = [pp.noun for pp in parsed]
        texts = [pp.text for pp in parsed] + nouns + words
        _prefetch_if_new(self.encoder, self.db, nouns)
        z = self.encoder.encode(texts)
        n = len(clean)
        z_prompt, z_noun = z[:n], z[n : 2 * n]
        mats = self.db.query("materials", z_noun, k=LOOKUP_K)
        if self.model.input_kind != "features":
            return parsed, z_prompt, z_noun, mats
        z_word = dict(zip(words, z[2 * n :], strict=True))
        k = int(self.model.config.get("base_k", 1))
        base = np.zeros((n, len(LEARNED_FIELDS)), np.float32)
        sim = np.zeros(n, np.float32)
        for i, pp in enumerate(parsed):
            fins = list(pp.finishes)
            cands = [(self.entries[int(h.metadata["entry"])].name, h.similarity) for h in mats[i]]
            base[i], sim[i] = blended_base(cands, self._params, fins, k)
        z_mods = np.stack(
            [
                np.mean([z_word[m] for m in pp.modifiers], 0) if pp.modifiers else np.zeros(z.shape[1], np.float32)
                for pp in parsed
            ]
        )
        return parsed, features(z_prompt, z_mods.astype(np.float32), base, sim), z_noun, mats

    def _nearest_colour(self, hits: Sequence[Hit], weights: Sequence[float]) -> tuple[float, float, float]:
        """The similarity-weighted sum of the nearest materials' base colours."""
        rgb = np.zeros(3)
        for h, w in zip(hits, weights, strict=True):
            rgb += w * np.asarray(self.entries[int(h.metadata["entry"])].params.base_color)
        return (float(rgb[0]), float(rgb[1]), float(rgb[2]))

    def _base_colour(
        self, color_word: str | None, metal_latent: bool, hits: Sequence[Hit], weights: Sequence[float]
    ) -> tuple[tuple[float, float, float], bool, ValueSource]:
        """(base colour, whether a colour word on a metal tints a coat over it, where the colour came from): the
        colour word (a metal tint or a reflectance), else the nearest materials' colours."""
        if color_word:
            color, stays_metal = colour_of(color_word, metal_latent)
            how = "metal tint" if stays_metal else "reflectance"
            # a colour no metal has, on a metal: a tinted film over it (the metal stays a metal)
            return color, metal_latent and not stays_metal, ValueSource(f"the colour word {color_word!r} as {how}")
        nearest = tuple(Match(h.document, round(w, 4)) for h, w in zip(hits, weights, strict=True))
        return self._nearest_colour(hits, weights), False, ValueSource("the nearest materials' colours", nearest)

    def _predict(self, clean: list[str]) -> list[MaterialPrediction]:
        if not clean:
            return []
        parsed, inputs, z_noun, mats = self._lookup(clean)
        latent = self.model.latent(inputs)
        trans = self.db.query("transparency", z_noun, k=LOOKUP_K)
        iors = self.db.query("ior", z_noun, k=LOOKUP_K)
        out = []
        for i, (prompt, pp) in enumerate(zip(clean, parsed, strict=True)):
            noun, fins, color_word = pp.noun, list(pp.finishes), pp.color
            wm, wt, wi = (softmax_weights([h.similarity for h in hits[i]]) for hits in (mats, trans, iors))
            reference = self.reference(pp)
            ruled = self.rules_first and reference is not None and read_by_rules(pp, self.finish_lookup)
            substance = reference is None and noun in non_metal_substances()
            guarded = rule_values(reference) if ruled and reference else keep_identity(latent[i], reference, substance)
            metal_latent = float(guarded[LEARNED_FIELDS.index("base_metalness")]) >= KIND_THRESHOLD
            color, coated, color_src = self._base_colour(color_word, metal_latent, mats[i], wm)
            if pp.entry is not None and pp.entry.f0 is not None and not color_word and metal_latent:
                color, color_src = pp.entry.f0, ValueSource(f"the name's measured F0 ({pp.entry.look.color})")
            coat_tinted = False
            t = sum(w * float(h.metadata["transmission"]) for h, w in zip(trans[i], wt, strict=True))
            liquid = substance and noun in clear_liquids()
            if liquid:  # a clear liquid transmits, whatever its neighbours in the transparency table do
                t = max(t, 1.0)
            ior = sum(w * float(h.metadata["ior"]) for h, w in zip(iors[i], wi, strict=True))
            values: dict[str, Any] = {f: float(v) for f, v in zip(LEARNED_FIELDS, guarded, strict=True)}
            if liquid:  # and its surface is smooth: a liquid at rest is see-through, never frosted
                values["specular_roughness"] = min(values["specular_roughness"], LIQUID_ROUGHNESS)
            values.update(base_color=color, transmission_weight=t, specular_ior=ior)
            top = self.entries[int(mats[i][0].metadata["entry"])]
            lobes = top.params.lobes()
            if color_word:  # the word names the body colour: the material's own tints give way
                for body in ("transmission_color", "subsurface_color", "fuzz_color"):
                    lobes.pop(body, None)
            values.update(lobes)
            patina = any(f.oxide for f in fins) and copper_alloy(top.params.to_dict()) and not color_word
            if patina:  # an oxidised copper alloy is its verdigris (finishes.patinate)
                patinate(values)
                color_src = ValueSource("verdigris (an oxidising finish on a copper alloy)")
            if coated:  # a colour no metal has: a film, dyed anodic layer or tinted lacquer over the metal
                f0 = self._nearest_colour(mats[i], wm) if top.params.is_metal else ANODIZED_F0
                values.update(coat_color=color, base_color=f0, coat_weight=max(values["coat_weight"], COATED))
                color_src = ValueSource(color_src.how + ", a coat tint (a colour no metal has) over the metal")
                coated, coat_tinted = False, True
            params = MaterialParams.clamped(**values)
            looked_up = _only(
                [f for f in fins if not (patina and f.oxide)], {"base_color", "transmission_weight", *LOBE_FIELDS}
            )
            params = apply_finishes(params, looked_up)
            if color_word and metal_latent and not coated and not coat_tinted:
                params = keep_tint(params, color)
            params = plausible(params, sourced_metal=reference is not None and reference.is_metal)
            params, kept = _keep_kind(params, reference, top.params, pp)
            if substance:
                note = f"{noun!r}: WordNet files it as a substance that is no metal"
                kept = replace(kept, substance=note + (", a clear liquid: transparent" if liquid else ""))
            explain = Explain(
                predictor="learned",
                reading=pp.reading,
                noun_query=noun,
                values_from="rules (every word of the prompt is known)" if ruled else "the learned model",
                identity=kept,
                material=Match(mats[i][0].document, round(mats[i][0].similarity, 4)),
                alternatives=tuple(Match(h.document, round(h.similarity, 4)) for h in mats[i][1:]),
                base_color=color_src,
                transmission_weight=_weighted("the nearest transparency rows", trans[i], wt, "transmission"),
                specular_ior=_weighted("the nearest IOR rows", iors[i], wi, "ior"),
                lobes=ValueSource(f"the nearest material {mats[i][0].document!r}"),
                finishes=tuple(f.word for f in fins),
                model=str(self.model.config.get("name")),
                latent=tuple(round(float(v), 4) for v in latent[i]),
            )
            near = mats[i][0].document
            src = f"{self.name}: latent from the prompt embedding; colour/transmission/IOR/lobes near {near!r}"
            out.append(MaterialPrediction(prompt, look_name(prompt), params, src, explain))
        return out


def _weighted(how: str, hits: Sequence[Hit], weights: Sequence[float], key: str) -> ValueSource:
    """``explain``'s source of a looked-up value: each nearest row, its weight and its value."""
    rows = tuple(Match(h.document, round(w, 4), float(h.metadata[key])) for h, w in zip(hits, weights, strict=True))
    return ValueSource(how, rows)
