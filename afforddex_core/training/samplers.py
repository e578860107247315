"""Batches drawn from a few categories at a time, as the evaluator's contrast wants (supplement B.1:
8 categories a batch), so that every batch holds same-category negatives."""

from __future__ import annotations

from collections.abc import Iterator, Sequence

import numpy as np
from torch.utils.data import Sampler


class CategoryBatchSampler(Sampler[list[int]]):
    """Each epoch every item once (the last, short batches dropped): batches of `batch` items, an equal
    share from each of `categories` categories chosen at random among those with items left."""

    def __init__(self, item_categories: Sequence[str], batch: int, categories: int = 8, seed: int = 0) -> None:
        if categories < 2:
            raise ValueError(f"contrast needs at least 2 categories a batch, got {categories}")
        if batch < categories:
            raise ValueError(f"a batch of {batch} cannot hold {categories} categories")
        self.cats = np.asarray(item_categories)
        self.batch, self.categories, self.seed, self.epoch = batch, categories, seed, 0
        if len(np.unique(self.cats)) < categories:
            raise ValueError(f"{len(np.unique(self.cats))} categories in the data, fewer than {categories}")

    def set_epoch(self, epoch: int) -> None:
        self.epoch = epoch

    def _batches(self) -> list[list[int]]:
        rng = np.random.default_rng([self.seed, self.epoch])
        pools = {c: list(rng.permutation(np.flatnonzero(self.cats == c))) for c in np.unique(self.cats)}
        per = self.batch // self.categories
        out = []
        while True:
            ready = [c for c, items in pools.items() if len(items) >= per]
            if len(ready) < self.categories:
                return out
            chosen = rng.choice(ready, self.categories, replace=False)
            batch = [int(pools[c].pop()) for c in chosen for _ in range(per)]
            out.append(batch)

    def __iter__(self) -> Iterator[list[int]]:
        yield from self._batches()

    def __len__(self) -> int:
        return len(self._batches())
