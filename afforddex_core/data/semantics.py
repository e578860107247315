"""The semantic table: meaningful (intention, contact part) pairs per object category."""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from importlib import resources

import yaml

INTENTIONS: tuple[str, ...] = ("use", "hold", "lift", "handover")


@dataclass(frozen=True)
class CategorySemantics:
    category: str
    parts: tuple[str, ...]
    meaningful: dict[str, tuple[str, ...]]  # intention -> parts

    def parts_for(self, intention: str) -> tuple[str, ...]:
        return self.meaningful.get(intention, ())

    def implied_part(self, intention: str) -> str | None:
        """The contact part when the intention leaves exactly one meaningful choice."""
        parts = self.parts_for(intention)
        return parts[0] if len(parts) == 1 else None


def category_semantics(category: str, parts: tuple[str, ...], intentions: dict, where: str) -> CategorySemantics:
    """The semantics of `category` from an intention -> parts mapping (semantics.yaml's entries, or a user mesh's
    `intentions`); a ValueError, prefixed with `where`, for an unknown intention, a part the object lacks, or no
    part meaningful for any intention."""
    if not isinstance(intentions, dict):
        raise ValueError(f"{where}: the intentions must map each of {', '.join(INTENTIONS)} to a list of parts")
    odd = sorted(set(map(str, intentions)) - set(INTENTIONS))
    if odd:
        raise ValueError(f"{where}: unknown intentions {odd}; the intentions are {', '.join(INTENTIONS)}")
    meaningful = {}
    for intention in INTENTIONS:
        listed = intentions.get(intention, [])
        if not isinstance(listed, list) or not all(isinstance(p, str) for p in listed):
            raise ValueError(f"{where}: '{intention}' must be a list of part names, got {listed!r}")
        meaningful[intention] = tuple(listed)
    unknown = {p for ps in meaningful.values() for p in ps} - set(parts)
    if unknown:
        raise ValueError(f"{where}: {category} names parts it does not have: {sorted(unknown)}")
    if not any(meaningful.values()):
        raise ValueError(f"{where}: no part of {category} is meaningful for any intention, so it has no grasps")
    return CategorySemantics(category, tuple(parts), meaningful)


@lru_cache(maxsize=1)
def semantic_table() -> dict[str, CategorySemantics]:
    text = resources.files("afforddex_core.data").joinpath("semantics.yaml").read_text()
    return {category: category_semantics(category, tuple(entry["parts"]), {i: entry[i] for i in INTENTIONS},
                                         "semantics.yaml")
            for category, entry in yaml.safe_load(text).items()}


def semantics_of(obj) -> CategorySemantics:
    """An object's semantics: its own (a user mesh of a category the table lacks), else its category's."""
    own = getattr(obj, "semantics", None)
    if own is not None:
        return own
    table = semantic_table()
    if obj.category not in table:
        raise ValueError(f"category {obj.category!r} is not in the semantic table and the object brings no "
                         "intentions of its own")
    return table[obj.category]
