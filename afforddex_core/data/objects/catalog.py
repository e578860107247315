"""The category registry: each category draws shape parameters and builds labelled pieces from them.

A category is (parts, support, sample, build): `sample(rng)` draws a parameter dict, `build(params)`
turns it into pieces, deterministically, so an object is stored as its parameters alone.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from afforddex_core.data.objects.instance import ObjectError, ObjectInstance
from afforddex_core.data.objects.pieces import Piece

Params = dict[str, float]
CORE, EXTRA = "core", "extra"  # category groups: the default release's, dataset/release_extra's


@dataclass(frozen=True)
class Category:
    name: str
    parts: tuple[str, ...]
    support: str
    ranges: dict[str, tuple[float, float]]  # parameter -> (low, high), drawn uniformly
    build: Callable[[Params], list[Piece]]
    group: str = CORE

    def sample(self, rng: np.random.Generator) -> Params:
        return {k: float(rng.uniform(lo, hi)) for k, (lo, hi) in self.ranges.items()}


CATEGORIES: dict[str, Category] = {}


def category(name: str, parts: tuple[str, ...], support: str = "table", group: str = CORE,
             **ranges: tuple[float, float]):
    """Register a build function as the category `name` with its parameter ranges (metres)."""

    def register(build: Callable[[Params], list[Piece]]):
        CATEGORIES[name] = Category(name, parts, support, ranges, build, group)
        return build

    return register


def _centred(pieces: list[Piece]) -> list[Piece]:
    """Move the pieces so the lowest point is on z = 0 and the bounding box is centred in x, y."""
    meshes = [p.trimesh() for p in pieces]
    lo = np.min([m.bounds[0] for m in meshes], axis=0)
    hi = np.max([m.bounds[1] for m in meshes], axis=0)
    shift = np.eye(4)
    shift[:3, 3] = (-(lo[0] + hi[0]) / 2, -(lo[1] + hi[1]) / 2, -lo[2])
    return [p.moved(shift) for p in pieces]


def get_category(name: str) -> Category:
    _load()
    if name not in CATEGORIES:
        raise ObjectError(f"unknown object category {name!r}; known: {', '.join(sorted(CATEGORIES))}")
    return CATEGORIES[name]


def build_object(name: str, index: int, params: Params) -> ObjectInstance:
    cat = get_category(name)
    missing = sorted(set(cat.ranges) - set(params))
    if missing:
        raise ObjectError(f"{name}_{index:03d}: parameters {missing} are missing")
    pieces = _centred(cat.build(params))
    unknown = sorted({p.part for p in pieces} - set(cat.parts))
    if unknown:
        raise ObjectError(f"{name}: pieces name parts {unknown} the category does not list")
    return ObjectInstance(name, index, dict(params), tuple(pieces), cat.parts, cat.support)


def sample_object(name: str, index: int, seed: int) -> ObjectInstance:
    """Object `index` of a category; the same (name, index, seed) always gives the same object."""
    cat = get_category(name)
    key = [seed, index] + [ord(c) for c in name]
    return build_object(name, index, cat.sample(np.random.default_rng(key)))


def category_names(group: str | None = None) -> list[str]:
    """Every category's name, or those of one group ("core": the default release's)."""
    _load()
    return sorted(n for n, c in CATEGORIES.items() if group is None or c.group == group)


def _load() -> None:
    if not CATEGORIES:
        from afforddex_core.data.objects import containers, devices, household, tools  # noqa: F401  (registers them)
