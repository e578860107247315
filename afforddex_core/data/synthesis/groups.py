"""Semantic groups: object x intention x contact part x direction.

Grasps depend on the part and the direction; the intention is what the grasp means. So grasps are
synthesised per (part, direction) and each carries every intention for which its part is meaningful
(semantics.yaml). A hand cannot come from below an object standing on a support, so `down` is left out.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from afforddex_core.data.semantics import INTENTIONS, CategorySemantics
from afforddex_core.intention.directions import WORLD_AXES

SYNTH_DIRECTIONS: tuple[str, ...] = ("up", "front", "back", "left", "right")


@dataclass(frozen=True)
class GraspGroup:
    part: str
    direction: str  # where the hand comes from, in the object's frame (= the world frame at yaw 0)
    intentions: tuple[str, ...]

    @property
    def vector(self) -> np.ndarray:
        """Unit vector from the object towards the hand's side."""
        return np.asarray(WORLD_AXES[self.direction], dtype=float)


def groups_for(sem: CategorySemantics) -> list[GraspGroup]:
    """Every (part, direction) group of a category whose part is meaningful for some intention."""
    parts = [p for p in sem.parts if any(p in sem.parts_for(i) for i in INTENTIONS)]
    return [GraspGroup(p, d, tuple(i for i in INTENTIONS if p in sem.parts_for(i)))
            for p in parts for d in SYNTH_DIRECTIONS]
