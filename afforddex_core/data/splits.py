"""Dataset splits: Open Set A and B (unseen categories held out), a close set, and one-shot sets.

Seen categories: 80 % of their objects train, 20 % test. Unseen categories: every object tests; the
one-shot variant moves object 0 of each unseen category into training. Close set: every category
seen. The unseen lists are data (splits.yaml)."""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from importlib import resources

import yaml

SPLITS = ("open_set_a", "open_set_b", "close_set", "one_shot_a", "one_shot_b")


@dataclass(frozen=True)
class Split:
    name: str
    train: tuple[str, ...]  # object names
    test: tuple[str, ...]
    unseen: tuple[str, ...]  # categories never trained on (empty for the close set)


@lru_cache(maxsize=1)
def _table() -> dict:
    return yaml.safe_load(resources.files("afforddex_core.data").joinpath("splits.yaml").read_text())


def unseen_categories(name: str) -> tuple[str, ...]:
    if name in ("close_set",):
        return ()
    key = {"one_shot_a": "open_set_a", "one_shot_b": "open_set_b"}.get(name, name)
    if key not in ("open_set_a", "open_set_b"):
        raise ValueError(f"unknown split {name!r}; known: {', '.join(SPLITS)}")
    return tuple(_table()[key]["unseen"])


def make_split(name: str, objects: list[tuple[str, int]]) -> Split:
    """Split (category, index) objects; names are f'{category}_{index:03d}'."""
    unseen = set(unseen_categories(name))
    every = int(_table()["test_every"])
    train, test = [], []
    for category, index in sorted(objects):
        obj = f"{category}_{index:03d}"
        if category in unseen:
            one_shot = name.startswith("one_shot") and index == min(i for c, i in objects if c == category)
            (train if one_shot else test).append(obj)
        else:
            (test if index % every == every - 1 else train).append(obj)
    return Split(name, tuple(train), tuple(test), tuple(sorted(unseen)))
