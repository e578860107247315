"""Simulation success of grasps on known objects (MuJoCo; the synthesis hold test: the hand fixed, joints
squeezed a little past the grasp, gravity along each of six directions in turn).

Two criteria, both reported: DexGraspNet's (held under all six directions) and the AffordDexGrasp /
DexGYS one (held under at least one direction and max penetration under 5 mm)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from afforddex_core.data.objects.instance import ObjectInstance
from afforddex_core.data.synthesis.hold_test import HoldTester
from afforddex_core.data.synthesis.squeeze import squeeze_targets
from afforddex_core.hand.model import HandModel

PENETRATION_LIMIT = 0.005  # m


@dataclass(frozen=True)
class SimOutcome:
    held_count: np.ndarray  # (B,) directions held, 0..6
    all_six: np.ndarray  # (B,) bool
    paper: np.ndarray  # (B,) bool: >= 1 held and penetration < 5 mm


def simulate(hand: HandModel, obj: ObjectInstance, object_from_scene: np.ndarray, rotation: np.ndarray,
             translation: np.ndarray, joints: np.ndarray, penetration: np.ndarray,
             tester: HoldTester | None = None) -> SimOutcome:
    """Grasps (rotation (B, 3, 3), translation (B, 3), joints (B, J)) given in the scene frame."""
    r = object_from_scene[:3, :3] @ rotation
    t = translation @ object_from_scene[:3, :3].T + object_from_scene[:3, 3]
    tester = tester or HoldTester(hand.config, obj)
    dt = hand.dtype
    targets = squeeze_targets(hand, obj, torch.tensor(r, dtype=dt), torch.tensor(t, dtype=dt),
                              torch.tensor(joints, dtype=dt)).numpy()
    counts = np.array([tester.test(r[i], t[i], joints[i], targets[i]).count for i in range(len(r))])
    return SimOutcome(counts, counts == 6, (counts >= 1) & (np.asarray(penetration) < PENETRATION_LIMIT))
