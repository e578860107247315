"""Training normals as the planner sees them: estimated on each scene's whole cloud (geometry/normals.py), not the
dataset's mesh normals. Each scene's estimate is made once, when the scene is first read (about 0.09 s for 4096
points), and kept for the rest of the run."""

from __future__ import annotations

import numpy as np

from afforddex_core.geometry.normals import outward_normals


class EstimatedNormals:
    """(N, 3) float32 estimated outward normals of a scene's whole cloud, by scene name, computed once each."""

    def __init__(self) -> None:
        self._by_scene: dict[str, np.ndarray] = {}

    def __call__(self, scene: str, points: np.ndarray) -> np.ndarray:
        normals = self._by_scene.get(scene)
        if normals is None or len(normals) != len(points):
            normals = self._by_scene[scene] = outward_normals(points)
        return normals
