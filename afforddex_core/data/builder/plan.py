"""What a dataset build makes: categories x objects per category, the hand, the seed, the synthesis
settings; and which objects one shard of it takes."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path

from afforddex_core.data.objects import category_names, get_category
from afforddex_core.data.objects.catalog import CORE, EXTRA
from afforddex_core.data.synthesis.optimise import OptimiserConfig
from afforddex_core.data.synthesis.synthesize import SynthesisConfig

FORMAT_VERSION = 1
MESH_PREFIX = "mesh:"


class BuildError(ValueError):
    """A build that cannot start: the message says why."""


@dataclass(frozen=True)
class BuildPlan:
    categories: tuple[str, ...]
    objects_per_category: int = 20
    hand: str = "leap"
    seed: int = 0
    synthesis: SynthesisConfig = SynthesisConfig()
    user_meshes: tuple[str, ...] = ()  # labelled user meshes (objects/user_mesh.py), one object each
    # index of each category's first object: a build of more instances (first_index 20 after the default 20)
    # makes new objects, each the one a larger build would make at that index
    first_index: int = 0

    def __post_init__(self) -> None:
        if not self.categories and not self.user_meshes:
            raise BuildError("no categories or meshes to build")
        for c in self.categories:
            get_category(c)  # raises with the known names
        if self.objects_per_category < 1:
            raise BuildError("objects per category must be at least 1")
        if self.first_index < 0:
            raise BuildError(f"the first object index must be >= 0, got {self.first_index}")

    def objects(self) -> list[tuple[str, int]]:
        """(category, index) per object; a user mesh is ('mesh:' + its path, its position in user_meshes)."""
        indices = range(self.first_index, self.first_index + self.objects_per_category)
        return ([(c, i) for c in self.categories for i in indices]
                + [(f"{MESH_PREFIX}{m}", k) for k, m in enumerate(self.user_meshes)])

    def to_dict(self) -> dict:
        return {"format": FORMAT_VERSION, "categories": list(self.categories),
                "objects_per_category": self.objects_per_category, "hand": self.hand, "seed": self.seed,
                "synthesis": dataclasses.asdict(self.synthesis),
                **({"user_meshes": list(self.user_meshes)} if self.user_meshes else {}),
                **({"first_index": self.first_index} if self.first_index else {})}


def preset(name: str) -> BuildPlan:
    """default: the core categories x 20 objects (LEAP). extra: the extra categories x 20 (dataset/release_extra).
    tiny: 4 categories x 1 object, light synthesis, for tests. large: the core categories x 80 objects, for
    machines with many cores, run as shards."""
    if name == "default":
        return BuildPlan(tuple(category_names(CORE)), 20)
    if name == "extra":
        return BuildPlan(tuple(category_names(EXTRA)), 20)
    if name == "large":
        return BuildPlan(tuple(category_names(CORE)), 80)
    if name == "tiny":
        light = SynthesisConfig(groups_per_object=2, candidates_per_group=12, optimiser=OptimiserConfig(steps=60))
        return BuildPlan(("cylinder", "mug", "bottle", "knife"), 1, synthesis=light)
    raise BuildError(f"unknown preset {name!r}; known: default, extra, tiny, large")


def parse_shard(text: str) -> tuple[int, int]:
    """'i/n' -> (i, n), 0 <= i < n."""
    try:
        i, n = (int(x) for x in text.split("/"))
    except ValueError as exc:
        raise BuildError(f"--shard must look like i/n (e.g. 0/4), got {text!r}") from exc
    if not (n >= 1 and 0 <= i < n):
        raise BuildError(f"--shard {text}: need 0 <= i < n")
    return i, n


def shard_objects(plan: BuildPlan, shard: tuple[int, int]) -> list[tuple[str, int]]:
    i, n = shard
    return [o for k, o in enumerate(plan.objects()) if k % n == i]


def object_name(item: tuple[str, int]) -> str:
    category, index = item
    if category.startswith(MESH_PREFIX):
        return f"user_{Path(category[len(MESH_PREFIX):]).stem}"
    return f"{category}_{index:03d}"
