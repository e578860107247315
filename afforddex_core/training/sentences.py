"""Sentence features for training: every sentence of a dataset encoded once, cached beside the run."""

from __future__ import annotations

import hashlib
from pathlib import Path

import torch

from afforddex_core.text import get_text_encoder


class SentenceTable:
    def __init__(self, sentences: list[str], cache: Path | None = None, encoder: str = "minilm") -> None:
        self.sentences = sorted(set(sentences))
        self.index = {s: i for i, s in enumerate(self.sentences)}
        key = hashlib.sha1("\n".join([encoder, *self.sentences]).encode()).hexdigest()[:16]
        path = None if cache is None else Path(cache) / f"sentences_{key}.pt"
        if path is not None and path.is_file():
            self.features = torch.load(path)
        else:
            enc = get_text_encoder(encoder)
            feats = [enc.encode(self.sentences[i:i + 256]) for i in range(0, len(self.sentences), 256)]
            self.features = torch.cat(feats) if feats else torch.zeros(0, enc.dim)
            if path is not None:
                path.parent.mkdir(parents=True, exist_ok=True)
                torch.save(self.features, path)

    def __call__(self, sentences: list[str]) -> torch.Tensor:
        missing = [s for s in sentences if s not in self.index]
        if missing:
            raise KeyError(f"sentences not in the table: {missing[:3]}")
        return self.features[[self.index[s] for s in sentences]]
