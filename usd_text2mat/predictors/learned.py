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

A model is a folder with ``model.safetensors`` (weights only, never pickle) and ``config.json``
(architecture, encoder identity, training data hash, versions), validated on load.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from ..core.errors import InputError
from ..core.names import look_name
from ..core.params import KIND_THRESHOLD, LEARNED_FIELDS, LOBE_FIELDS, MaterialParams, MaterialPrediction
from ..core.resources import MODELS_DIR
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
from .prompt import FinishLookup, PromptParts, check_prompt
from .retrieval import KnowledgePredictor

if TYPE_CHECKING:
    from ..text.vectordb import Hit, KnowledgeDB

__all__ = ["FORMAT", "LearnedModel", "LearnedPredictor", "model_path"]

FORMAT = "usd_text2mat-autoencoder"
FORMAT_VERSION = 1
#: Similarity temperature of the looked-up values' weighted sums (weights = softmax(sim / T)).
LOOKUP_TEMPERATURE = 0.05
LOOKUP_K = 4
F32 = npt.NDArray[np.float32]


@dataclass(frozen=True)
class FeatureLayout:
    """Columns of a ``features`` model's input row, in order: the prompt embedding, the mean modifier
    embedding (``text_dim`` each), the retrieved base (the 8 learned values) and its best similarity.
    :func:`features` writes rows in this layout; :meth:`LearnedModel.latent` and training read them by name."""

    text_dim: int

    @property
    def prompt(self) -> slice:
        return slice(0, self.text_dim)

    @property
    def modifiers(self) -> slice:
        return slice(self.text_dim, 2 * self.text_dim)

    @property
    def embeddings(self) -> slice:
        """Both embeddings (where training adds noise)."""
        return slice(0, 2 * self.text_dim)

    @property
    def base(self) -> slice:
        return slice(2 * self.text_dim, 2 * self.text_dim + len(LEARNED_FIELDS))

    @property
    def similarity(self) -> int:
        return 2 * self.text_dim + len(LEARNED_FIELDS)

    @property
    def width(self) -> int:
        return self.similarity + 1


def softmax_weights(similarities: Sequence[float]) -> list[float]:
    """Weights softmax(similarity / :data:`LOOKUP_TEMPERATURE`), summing to 1 (every looked-up blend)."""
    m = max(similarities)
    ex = [math.exp((s - m) / LOOKUP_TEMPERATURE) for s in similarities]
    total = sum(ex)
    return [x / total for x in ex]


def model_path(name: str) -> Path:
    """Folder of a shipped model (``default``, ``paper``) or a user path."""
    p = Path(name)
    if p.is_dir():
        return p
    shipped = MODELS_DIR / name
    if shipped.is_dir():
        return shipped
    raise InputError(f"model {name!r}: no such shipped model or folder; expected 'default', 'paper' or a folder")


@dataclass(frozen=True)
class LearnedModel:
    """Weights and config of one trained autoencoder."""

    config: dict[str, Any]
    enc: tuple[tuple[F32, F32], ...]  # (W (in, out), b) per encoder layer; the last one is the latent
    dec: tuple[tuple[F32, F32], ...]
    path: Path | None = None

    @classmethod
    def load(cls, path: Path | str) -> LearnedModel:
        """Load and validate a model folder (``config.json`` + ``model.safetensors``)."""
        from safetensors import SafetensorError
        from safetensors.numpy import load_file

        path = Path(path)
        cfg_file, w_file = path / "config.json", path / "model.safetensors"
        for f in (cfg_file, w_file):
            if not f.is_file():
                raise InputError(
                    f"model folder {path}: {f.name} is missing; expected config.json and model.safetensors"
                )
        try:
            cfg = json.loads(cfg_file.read_text(encoding="utf-8"))
        except (UnicodeDecodeError, json.JSONDecodeError) as e:
            raise InputError(f"{cfg_file}: not valid JSON ({e})") from e
        _check_config(cfg, cfg_file)
        try:
            w = load_file(str(w_file))
        except (SafetensorError, OSError, ValueError) as e:
            raise InputError(f"{w_file}: not a readable safetensors file ({e})") from e
        dims = cfg["encoder_dims"]
        enc = tuple(_layer(w, f"enc.{i}", dims[i], dims[i + 1], w_file) for i in range(len(dims) - 1))
        rdims = list(reversed(dims))
        rdims[-1] = int(cfg.get("text_dim", dims[0]))
        dec = tuple(_layer(w, f"dec.{i}", rdims[i], rdims[i + 1], w_file) for i in range(len(rdims) - 1))
        return cls(cfg, enc, dec, path)

    @property
    def encoder_name(self) -> str:
        return str(self.config["text_encoder"])

    @property
    def input_kind(self) -> str:
        return str(self.config.get("input", "prompt"))

    def latent(self, x: F32) -> F32:
        """Model input ``(n, d)`` -> learned parameters ``(n, 8)`` in [0, 1].

        The input is the prompt embedding (``input: prompt``, the paper) or :func:`features`
        (``input: features``); ``residual`` models add their output to the logit of the retrieved base.
        """
        x = np.asarray(x, np.float32)
        inp = x
        last = len(self.enc) - 1
        for i, (wt, b) in enumerate(self.enc):
            x = x @ wt + b
            if i < last:
                x = np.maximum(x, 0.0)
        if self.config.get("residual"):
            base = np.clip(inp[:, FeatureLayout(int(self.config["text_dim"])).base], 0.02, 0.98)
            x = x + np.log(base / (1 - base))
        return (1.0 / (1.0 + np.exp(-x))).astype(np.float32)

    def reconstruct(self, m: F32) -> F32:
        """Learned parameters ``(n, 8)`` -> reconstructed embedding ``(n, d)`` (the decoder)."""
        x = np.asarray(m, np.float32)
        last = len(self.dec) - 1
        for i, (wt, b) in enumerate(self.dec):
            x = x @ wt + b
            if i < last:
                x = np.maximum(x, 0.0)
        return x


def blended_base(
    candidates: Sequence[tuple[str, float]], params: dict[str, MaterialParams], fins: Sequence[Finish], k: int
) -> tuple[list[float], float]:
    """The retrieved base: the ``k`` most similar distinct nouns' learned values (finishes applied), blended
    with weights softmax(similarity / LOOKUP_TEMPERATURE); and the best similarity. ``k = 1`` is the nearest."""
    best: dict[str, float] = {}
    for name, sim in candidates:
        if sim > best.get(name, -9.0):
            best[name] = sim
    top = sorted(best.items(), key=lambda x: -x[1])[: max(1, k)]
    out = [0.0] * len(LEARNED_FIELDS)
    for (name, _), wi in zip(top, softmax_weights([s for _, s in top]), strict=True):
        p0 = apply_finishes(params[name], list(fins))
        for j, f in enumerate(LEARNED_FIELDS):
            out[j] += wi * float(getattr(p0, f))
    return out, top[0][1]


def features(z_prompt: F32, z_mods: F32, base: F32, sim: F32) -> F32:
    """The default model's input rows, in :class:`FeatureLayout` order."""
    layout = FeatureLayout(z_prompt.shape[1])
    out = np.empty((len(z_prompt), layout.width), np.float32)
    out[:, layout.prompt], out[:, layout.modifiers] = z_prompt, z_mods
    out[:, layout.base], out[:, layout.similarity] = base, sim
    return out


def _check_config(cfg: Any, where: Path) -> None:
    if not isinstance(cfg, dict):
        raise InputError(f"{where}: expected a JSON object, got {type(cfg).__name__}")
    if cfg.get("format") != FORMAT or cfg.get("format_version") != FORMAT_VERSION:
        raise InputError(
            f"{where}: format {cfg.get('format')!r} v{cfg.get('format_version')!r}; "
            + f"expected {FORMAT!r} v{FORMAT_VERSION}"
        )
    dims = cfg.get("encoder_dims")
    if not (
        isinstance(dims, list)
        and 2 <= len(dims) <= 12
        and all(isinstance(d, int) and not isinstance(d, bool) and 1 <= d <= 8192 for d in dims)
        and dims[-1] == len(LEARNED_FIELDS)
    ):
        raise InputError(f"{where}: encoder_dims {dims!r}; expected a list of 2-12 layer widths ending in 8")
    if cfg.get("latent_fields") != list(LEARNED_FIELDS):
        raise InputError(f"{where}: latent_fields {cfg.get('latent_fields')!r}; expected {list(LEARNED_FIELDS)}")
    if cfg.get("input", "prompt") not in {"prompt", "features"} or not isinstance(cfg.get("residual", False), bool):
        raise InputError(
            f"{where}: input {cfg.get('input')!r} / residual {cfg.get('residual')!r}; expected prompt|features, bool"
        )
    if cfg.get("residual") and cfg.get("input") != "features":
        raise InputError(f"{where}: residual models add to the retrieved base, so they need input 'features'")
    if cfg.get("input") == "features" and dims[0] != FeatureLayout(int(cfg.get("text_dim", 0))).width:
        raise InputError(f"{where}: a features model needs encoder_dims[0] == 2 * text_dim + 9")
    if not isinstance(cfg.get("text_encoder"), str):
        raise InputError(f"{where}: text_encoder missing; expected the encoder identity string")


def _layer(w: dict[str, Any], key: str, d_in: int, d_out: int, where: Path) -> tuple[F32, F32]:
    wk, bk = f"{key}.weight", f"{key}.bias"
    if wk not in w or bk not in w:
        raise InputError(f"{where}: tensor {wk} or {bk} missing")
    W, b = np.asarray(w[wk], np.float32), np.asarray(w[bk], np.float32)
    if W.shape != (d_out, d_in) or b.shape != (d_out,):
        raise InputError(
            f"{where}: {wk} has shape {W.shape}, {bk} {b.shape}; expected ({d_out}, {d_in}) and ({d_out},)"
        )
    if not (np.isfinite(W).all() and np.isfinite(b).all()):
        raise InputError(f"{where}: {key} holds NaN or infinite values")
    return np.ascontiguousarray(W.T), b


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
    """Whether the documented rules read every word of a prompt that names a known material: no adjective the
    finish table lacks (colours, finishes, forms, neutral and object words are all rules' words)."""
    return part.named and all(finish_lookup(m) is not None for m in part.modifiers)


def rule_values(reference: MaterialParams) -> F32:
    """The 8 learned values of the rules' answer (the values the model is trained to reproduce for such prompts)."""
    return np.array([float(getattr(reference, f)) for f in LEARNED_FIELDS], np.float32)


def keep_identity(latent: F32, reference: MaterialParams | None, substance: bool = False) -> F32:
    """The learned values with the reference's metalness where the model would flip a named material between
    metal and dielectric ("14k gold", "scratched steel"): the model refines values within a material's kind, the
    name decides the kind. No reference (no known name): the model's values as they are, but no metalness for a
    ``substance`` (a word WordNet files as a substance that is no metal)."""
    j = LEARNED_FIELDS.index("base_metalness")
    if reference is None and substance and float(latent[j]) >= KIND_THRESHOLD:
        out = latent.copy()
        out[j] = 0.0
        return out
    if reference is None or (float(latent[j]) >= KIND_THRESHOLD) == reference.is_metal:
        return latent
    out = latent.copy()
    out[j] = reference.base_metalness
    return out


def _keep_kind(
    p: MaterialParams, reference: MaterialParams | None, nearest: MaterialParams, part: PromptParts
) -> tuple[MaterialParams, dict[str, Any]]:
    """The final look with the named material's kind (metal / dielectric / transparent) and a dielectric's IOR
    (:func:`usd_text2mat.materials.limits.dielectric_ior`); the lexicon's own IOR for a high-index name; and what was
    kept, for ``explain``."""
    why: dict[str, Any] = {"named": part.name if part.named else None, "kind": p.kind}
    if reference is not None:
        why["kind_of_name"] = reference.kind
        if p.kind != reference.kind:
            why["kept"] = f"{p.kind} -> {reference.kind}: the name decides what the material is"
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
    return plausible(p), why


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
    ) -> tuple[tuple[float, float, float], bool, dict[str, Any]]:
        """(base colour, whether a colour word on a metal tints a coat over it, where the colour came from): the
        colour word (a metal tint or a reflectance), else the nearest materials' colours."""
        if color_word:
            color, stays_metal = colour_of(color_word, metal_latent)
            how = "metal tint" if stays_metal else "reflectance"
            # a colour no metal has, on a metal: a tinted film over it (the metal stays a metal)
            return color, metal_latent and not stays_metal, {"color_word": color_word, "as": how}
        nearest = [{"matched": h.document, "weight": round(w, 4)} for h, w in zip(hits, weights, strict=True)]
        return self._nearest_colour(hits, weights), False, {"nearest": nearest}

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
                color, color_src = pp.entry.f0, {"f0": pp.entry.look.color}  # the name's measured F0
            coat_tinted = False
            t = sum(w * float(h.metadata["transmission"]) for h, w in zip(trans[i], wt, strict=True))
            liquid = substance and noun in clear_liquids()
            if liquid:  # a clear liquid transmits, whatever its neighbours in the transparency table do
                t = max(t, 1.0)
            ior = sum(w * float(h.metadata["ior"]) for h, w in zip(iors[i], wi, strict=True))
            values: dict[str, Any] = {f: float(v) for f, v in zip(LEARNED_FIELDS, guarded, strict=True)}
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
                color_src = {"patina": "verdigris (an oxidising finish on a copper alloy)"}
            if coated:  # a colour no metal has: a film, dyed anodic layer or tinted lacquer over the metal
                f0 = self._nearest_colour(mats[i], wm) if top.params.is_metal else ANODIZED_F0
                values.update(coat_color=color, base_color=f0, coat_weight=max(values["coat_weight"], COATED))
                color_src["as"] = "coat tint (a colour no metal has, over the metal)"
                coated, coat_tinted = False, True
            params = MaterialParams.clamped(**values)
            looked_up = _only(
                [f for f in fins if not (patina and f.oxide)], {"base_color", "transmission_weight", *LOBE_FIELDS}
            )
            params = apply_finishes(params, looked_up)
            if color_word and metal_latent and not coated and not coat_tinted:
                params = keep_tint(params, color)
            params = plausible(params)
            params, kept = _keep_kind(params, reference, top.params, pp)
            if substance:
                kept["substance"] = f"{noun!r}: WordNet files it as a substance that is no metal" + (
                    ", a clear liquid: transparent" if liquid else ""
                )
            explain: dict[str, Any] = {
                "reading": [w.to_json_dict() for w in pp.reading],
                "identity": kept,
                "values_from": "rules (every word of the prompt is known)" if ruled else "the learned model",
                "model": str(self.model.config.get("name")),
                "learned": {f: round(float(v), 4) for f, v in zip(LEARNED_FIELDS, latent[i], strict=True)},
                "noun_query": noun,
                "base_color": color_src,
                "transmission_weight": _weighted(trans[i], wt, "transmission"),
                "specular_ior": _weighted(iors[i], wi, "ior"),
                "lobes": {"from": mats[i][0].document, "values": params.lobes()},
                "finish_edits_on_looked_up_values": [f.word for f in looked_up],
            }
            near = mats[i][0].document
            src = f"{self.name}: latent from the prompt embedding; colour/transmission/IOR/lobes near {near!r}"
            out.append(MaterialPrediction(prompt, look_name(prompt), params, src, explain))
        return out


def _weighted(hits: Sequence[Hit], weights: Sequence[float], key: str) -> list[dict[str, Any]]:
    """``explain``'s rows for a looked-up value: each nearest entry, its value and its weight."""
    return [
        {"matched": h.document, "value": h.metadata[key], "weight": round(w, 4)}
        for h, w in zip(hits, weights, strict=True)
    ]
