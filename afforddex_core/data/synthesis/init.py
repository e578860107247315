"""Initial hand poses for one group: the palm facing the group's part from the group's direction."""

from __future__ import annotations

import numpy as np
import torch

from afforddex_core.data.synthesis.hand_frames import GraspFrame
from afforddex_core.hand.model import HandModel

MAX_TILT = np.radians(25.0)  # approach jitter around the group direction


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def initial_poses(model: HandModel, frame: GraspFrame, points: np.ndarray, normals: np.ndarray, direction: np.ndarray,
                  batch: int, rng: np.random.Generator, standoff: float = 0.01,
                  joint_noise: float = 0.1) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """(rot (B, 3, 3), translation (B, 3), joints (B, J)). points/normals: the group part's surface
    samples; those facing `direction` are preferred as the spot the hand's grasp centre aims at."""
    facing = normals @ direction > 0.3
    pool = np.flatnonzero(facing) if facing.sum() >= 4 else np.arange(len(points))
    spots = points[rng.choice(pool, batch)]
    tilt = rng.normal(size=(batch, 3))
    tilt -= (tilt @ direction)[:, None] * direction
    angle = rng.uniform(0, MAX_TILT, batch)[:, None]
    side = np.cos(angle) * direction + np.sin(angle) * _unit(tilt + 1e-9)  # object -> hand, jittered
    approach = -side
    helper = _unit(rng.normal(size=(batch, 3)))
    fingers = _unit(np.cross(approach, helper))
    world = np.stack([approach, fingers, np.cross(approach, fingers)], axis=2)  # columns
    local = np.stack([frame.approach, frame.fingers, np.cross(frame.approach, frame.fingers)], axis=1)
    rot = world @ local.T
    centre = spots + side * standoff
    trans = centre - rot @ frame.centre
    q = model.named_pose("pregrasp", batch).cpu().numpy()
    q = np.clip(q + rng.normal(scale=joint_noise, size=q.shape), model.lower.cpu().numpy(), model.upper.cpu().numpy())
    dt = model.dtype
    return torch.tensor(rot, dtype=dt), torch.tensor(trans, dtype=dt), torch.tensor(q, dtype=dt)
