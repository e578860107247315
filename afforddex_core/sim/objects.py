"""Primitive objects for the twin: boxes, cylinders and a mug (body + handle), on the table."""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np


@dataclass(frozen=True)
class SimObject:
    """kind: box (size = half extents x, y, z) | cylinder (radius, half height) | mug (radius, half height).
    `xy` places it on the table (its bottom at z = 0), `yaw` turns it about z."""

    kind: str
    size: tuple[float, ...]
    xy: tuple[float, float] = (0.0, 0.0)
    yaw: float = 0.0
    mass: float = 0.15  # kg
    friction: float = 1.0
    name: str = "object"

    def __post_init__(self) -> None:
        expected = {"box": 3, "cylinder": 2, "mug": 2}
        if self.kind not in expected:
            raise ValueError(f"unknown object kind {self.kind!r}; known: {', '.join(expected)}")
        if len(self.size) != expected[self.kind] or not all(math.isfinite(v) and v > 0 for v in self.size):
            raise ValueError(f"object {self.kind!r} needs {expected[self.kind]} positive sizes, got {self.size}")
        if len(self.xy) != 2 or not all(math.isfinite(v) for v in (*self.xy, self.yaw)):
            raise ValueError(f"object position x,y and yaw must be finite numbers, got xy {self.xy}, yaw {self.yaw}")

    @property
    def half_height(self) -> float:
        return self.size[2] if self.kind == "box" else self.size[1]

    @property
    def top_z(self) -> float:
        return 2.0 * self.half_height

    @property
    def start_position(self) -> np.ndarray:
        return np.array([self.xy[0], self.xy[1], self.half_height])

    def add_to(self, spec: mujoco.MjSpec) -> None:
        body = spec.worldbody.add_body(name=self.name, pos=self.start_position,
                                       quat=[math.cos(self.yaw / 2), 0.0, 0.0, math.sin(self.yaw / 2)])
        body.add_freejoint(name=f"{self.name}_free")
        style = {"condim": 4, "friction": [self.friction, 0.02, 0.001], "rgba": [0.85, 0.35, 0.25, 1.0]}
        if self.kind == "box":
            geoms = [body.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=list(self.size), **style)]
        else:
            r, h = self.size
            geoms = [body.add_geom(type=mujoco.mjtGeom.mjGEOM_CYLINDER, size=[r, h, 0], **style)]
            if self.kind == "mug":  # a handle of three capsules on the +y side
                y0, y1, dz = r - 0.002, r + 0.022, 0.6 * h
                for a, b in (((0, y0, dz), (0, y1, dz)), ((0, y1, dz), (0, y1, -dz)), ((0, y1, -dz), (0, y0, -dz))):
                    geoms.append(body.add_geom(type=mujoco.mjtGeom.mjGEOM_CAPSULE, fromto=[*a, *b],
                                               size=[0.006, 0, 0], **style))
        volume = sum(_volume(g) for g in geoms)
        for g in geoms:
            g.mass = self.mass * _volume(g) / volume


def _volume(g) -> float:
    s = g.size
    if g.type == mujoco.mjtGeom.mjGEOM_BOX:
        return 8.0 * s[0] * s[1] * s[2]
    if g.type == mujoco.mjtGeom.mjGEOM_CYLINDER:
        return math.pi * s[0] ** 2 * 2.0 * s[1]
    a, b = np.asarray(g.fromto[:3]), np.asarray(g.fromto[3:])
    return math.pi * s[0] ** 2 * float(np.linalg.norm(b - a)) + 4.0 / 3.0 * math.pi * s[0] ** 3
