"""CLIP text and image towers from a local checkpoint folder (Hugging Face ``transformers`` format).

For users who have CLIP weights: ``--encoder clip:/path/to/clip`` (or ``USD_TEXT2MAT_ENCODER``) embeds
prompts with CLIP's text tower, and in training CLIP's image tower replaces our image encoder, as in the
paper. Nothing is downloaded: the folder must hold ``config.json``, the weights and the tokenizer files
(what ``CLIPModel.save_pretrained`` + ``CLIPTokenizer.save_pretrained`` write).
Needs ``pip install 'usd_text2mat[clip]'`` (transformers + torch).
"""

from __future__ import annotations

import hashlib
import threading
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from ..core.errors import EncoderError

Array = npt.NDArray[np.float32]

__all__ = ["ClipEncoder"]

_MEAN = (0.48145466, 0.4578275, 0.40821073)
_STD = (0.26862954, 0.26130258, 0.27577711)


def _features(out: Any) -> Any:
    """``get_*_features`` returns a tensor (transformers 4) or an output object (5)."""
    if hasattr(out, "pooler_output"):
        return out.pooler_output
    return out


class ClipEncoder:
    """CLIP text embeddings (and image embeddings for training), L2-normalised."""

    def __init__(self, path: Path | str) -> None:
        path = Path(path)
        if not (path / "config.json").is_file():
            raise EncoderError(
                f"CLIP checkpoint folder {path} has no config.json; expected a folder written by "
                + "CLIPModel.save_pretrained (weights, config, tokenizer files)"
            )
        try:
            import torch
            from transformers import CLIPModel, CLIPTokenizer
            from transformers.utils import logging as hf_logging
        except ImportError as e:
            raise EncoderError(
                f"the clip encoder needs transformers and torch: pip install 'usd_text2mat[clip]' ({e})"
            ) from e
        hf_logging.set_verbosity_error()
        try:
            self._model = CLIPModel.from_pretrained(str(path), local_files_only=True).eval()
            self._tok = CLIPTokenizer.from_pretrained(str(path), local_files_only=True)
        except (OSError, ValueError) as e:
            raise EncoderError(f"could not load CLIP from {path}: {e}") from e
        for prm in self._model.parameters():
            prm.requires_grad_(False)
        self._torch = torch
        self.dim = int(self._model.config.projection_dim)
        self.image_size = int(self._model.config.vision_config.image_size)
        h = hashlib.sha256((path / "config.json").read_bytes())
        for f in sorted(path.glob("*.safetensors")) + sorted(path.glob("*.bin")):
            h.update(f.name.encode() + str(f.stat().st_size).encode())
        self.name = f"clip:{h.hexdigest()[:12]}"
        self._lock = threading.Lock()

    def encode(self, texts: Sequence[str]) -> Array:
        """Text embeddings, shape ``(len(texts), projection_dim)``, unit rows."""
        if not len(texts):
            return np.zeros((0, self.dim), np.float32)
        torch = self._torch
        with self._lock, torch.no_grad():
            batch = self._tok([str(t) for t in texts], padding=True, truncation=True, return_tensors="pt")
            feats = _features(self._model.get_text_features(**batch))
        out = torch.nn.functional.normalize(feats.float(), dim=-1).numpy()
        return out.astype(np.float32)

    def encode_images(self, images: Any) -> Any:
        """Image embeddings of ``(B, 3, H, W)`` tensors in [0, 1] (differentiable), unit rows."""
        torch = self._torch
        x = torch.nn.functional.interpolate(images, size=(self.image_size, self.image_size), mode="bilinear")
        mean = torch.tensor(_MEAN).view(1, 3, 1, 1)
        std = torch.tensor(_STD).view(1, 3, 1, 1)
        feats = _features(self._model.get_image_features(pixel_values=(x - mean) / std))
        return torch.nn.functional.normalize(feats, dim=-1)
