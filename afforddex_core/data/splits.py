"""Dataset splits: Open Set A and B (unseen categories held out), a close set, one-shot sets, and a
development split of Open Set A.

Seen categories: 80 % of their objects train, 20 % test. Unseen categories: every object tests; the
one-shot variant moves object 0 of each unseen category into training. Close set: every category
seen. The development split `open_set_a_dev` sets Open Set A's unseen categories aside altogether (in
neither train nor test) and holds out a few of its seen categories as its own unseen ones, so that AFMs
can be chosen by their IoU on categories they never saw without looking at Open Set A's test categories;
`open_set_a_dev2` and `open_set_a_dev3` are two more such folds, with other held-out categories (DEV_FOLDS).
The unseen lists are data (splits.yaml)."""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from importlib import resources

import yaml

SPLITS = ("open_set_a", "open_set_b", "close_set", "one_shot_a", "one_shot_b", "open_set_a_dev", "open_set_a_dev2",
          "open_set_a_dev3")
DEV_FOLDS = ("open_set_a_dev", "open_set_a_dev2", "open_set_a_dev3")  # disjoint held-out seen categories of A


@dataclass(frozen=True)
class Split:
    name: str
    train: tuple[str, ...]  # object names
    test: tuple[str, ...]
    unseen: tuple[str, ...]  # categories never trained on (empty for the close set)
    set_aside: tuple[str, ...] = ()  # of those, the categories in neither train nor test (a development split)


@lru_cache(maxsize=1)
def _table() -> dict:
    return yaml.safe_load(resources.files("afforddex_core.data").joinpath("splits.yaml").read_text())


def set_aside_categories(name: str) -> tuple[str, ...]:
    """Categories a development split leaves out of both train and test: its base split's unseen ones."""
    if name not in SPLITS:
        raise ValueError(f"unknown split {name!r}; known: {', '.join(SPLITS)}")
    base = _table().get(name, {}).get("of")
    return tuple(_table()[base]["unseen"]) if base else ()


def unseen_categories(name: str) -> tuple[str, ...]:
    """The categories a model trained on this split never saw (a development split: its own and its base's)."""
    if name in ("close_set",):
        return ()
    key = {"one_shot_a": "open_set_a", "one_shot_b": "open_set_b"}.get(name, name)
    if key not in SPLITS:
        raise ValueError(f"unknown split {name!r}; known: {', '.join(SPLITS)}")
    return (*_table()[key]["unseen"], *set_aside_categories(key))


def make_split(name: str, objects: list[tuple[str, int]] | list[tuple[str, int, str]]) -> Split:
    """Split objects given as (category, index), named f'{category}_{index:03d}', or as (category, index, name)
    for objects named otherwise (users' meshes, `user_<file>`, indexed among their category's)."""
    unseen, aside = set(unseen_categories(name)), set(set_aside_categories(name))
    every = int(_table()["test_every"])
    train, test = [], []
    for entry in sorted(objects):
        category, index = entry[0], entry[1]
        obj = entry[2] if len(entry) > 2 else f"{category}_{index:03d}"
        if category in aside:
            continue
        if category in unseen:
            one_shot = name.startswith("one_shot") and index == min(e[1] for e in objects if e[0] == category)
            (train if one_shot else test).append(obj)
        else:
            (test if index % every == every - 1 else train).append(obj)
    return Split(name, tuple(train), tuple(test), tuple(sorted(unseen)), tuple(sorted(aside)))
