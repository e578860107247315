"""Look robots up by name."""

from __future__ import annotations

from afforddex_core.robots.description import RobotDescription
from afforddex_core.robots.gen3 import GEN3
from afforddex_core.robots.gen3_leap import GEN3_LEAP
from afforddex_core.robots.leap_hand import LEAP_RIGHT
from afforddex_core.robots.shadow_hand import SHADOW_HAND

ROBOTS: dict[str, RobotDescription] = {r.name: r for r in (LEAP_RIGHT, SHADOW_HAND, GEN3, GEN3_LEAP)}
ALIASES = {"leap": "leap_right", "gen3": "gen3_6dof"}


def get_robot(name: str) -> RobotDescription:
    key = ALIASES.get(name, name)
    if key not in ROBOTS:
        raise KeyError(f"unknown robot '{name}'; known: {sorted(ROBOTS) + sorted(ALIASES)}")
    return ROBOTS[key]
