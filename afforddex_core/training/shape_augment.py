"""Shape augmentation of AFM training clouds: a small turn about the vertical and a stretch along each axis.

A held-out category is a new shape, so the AFM is shown more shapes than the dataset holds: each training
item's cloud is turned about z by up to `max_turn_deg` (small enough that the six world directions keep
their labels) and scaled along x, y and z by factors drawn log-uniformly in [1 / max_scale, max_scale],
about the cloud's network origin (xy centre of its bounding box, its lowest z: the object stays on its
support). The per-point maps move with their points; normals are mapped by the inverse transpose.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from afforddex_core.nn.cloud_frame import cloud_origin


@dataclass(frozen=True)
class ShapeAugment:
    max_turn_deg: float = 20.0
    max_scale: float = 1.2

    def __post_init__(self) -> None:
        if not 0.0 <= self.max_turn_deg <= 45.0:
            raise ValueError(f"max_turn_deg must be in [0, 45] (a larger turn changes the direction labels), "
                             f"got {self.max_turn_deg}")
        if not self.max_scale >= 1.0:
            raise ValueError(f"max_scale must be >= 1, got {self.max_scale}")

    def matrix(self, rng: np.random.Generator) -> np.ndarray:
        """(3, 3) linear map: a stretch, then a turn about z."""
        angle = np.deg2rad(rng.uniform(-self.max_turn_deg, self.max_turn_deg))
        c, s = np.cos(angle), np.sin(angle)
        turn = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        log_max = np.log(self.max_scale)
        stretch = np.diag(np.exp(rng.uniform(-log_max, log_max, size=3)))
        return turn @ stretch

    def __call__(self, points: np.ndarray, normals: np.ndarray, rng: np.random.Generator
                 ) -> tuple[np.ndarray, np.ndarray]:
        """(points, unit normals) of one cloud (N, 3) after a random augmentation, float32."""
        m = self.matrix(rng)
        origin = cloud_origin(torch.from_numpy(points)[None])[0].numpy()
        moved = (points - origin) @ m.T + origin
        turned = normals @ np.linalg.inv(m)  # rows n -> (M^-T n)^T
        turned /= np.maximum(np.linalg.norm(turned, axis=1, keepdims=True), 1e-12)
        return moved.astype(np.float32), turned.astype(np.float32)
