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


@lru_cache(maxsize=1)
def semantic_table() -> dict[str, CategorySemantics]:
    text = resources.files("afforddex_core.data").joinpath("semantics.yaml").read_text()
    table: dict[str, CategorySemantics] = {}
    for category, entry in yaml.safe_load(text).items():
        parts = tuple(entry["parts"])
        meaningful = {i: tuple(entry[i]) for i in INTENTIONS}
        unknown = {p for ps in meaningful.values() for p in ps} - set(parts)
        if unknown:
            raise ValueError(f"semantics.yaml: {category} names parts it does not have: {sorted(unknown)}")
        table[category] = CategorySemantics(category, parts, meaningful)
    return table
