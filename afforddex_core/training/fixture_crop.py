"""Training clouds without their known fixtures: each scene's points that the known-fixture gate
(affordance/fixtures/) keeps, found once per scene on normals estimated from its whole cloud, as the planner
finds them. An AFM trained on these reads only the object (AFMConfig.crop_fixtures); one trained with the gate's flags
as a point feature (AFMConfig.fixture_flags) reads them from `flags`."""

from __future__ import annotations

import numpy as np

from afforddex_core.affordance.fixtures import FixtureGate
from afforddex_core.training.scene_normals import EstimatedNormals


class FixtureCrop:
    """(K,) int indices of a scene's points off its known fixtures, by scene name, found once each."""

    def __init__(self, gate: FixtureGate | None = None, normals: EstimatedNormals | None = None) -> None:
        self.gate = gate or FixtureGate()
        self.normals = normals or EstimatedNormals()
        self._by_scene: dict[str, np.ndarray] = {}

    def flags(self, scene: str, points: np.ndarray) -> np.ndarray:
        """(N,) bool: the scene's points on a known fixture, found once a scene."""
        mask = self._by_scene.get(scene)
        if mask is None:
            mask = self._by_scene[scene] = self.gate.cloud_mask(points, self.normals(scene, points))
        return mask

    def __call__(self, scene: str, points: np.ndarray) -> np.ndarray:
        return np.flatnonzero(~self.flags(scene, points))
