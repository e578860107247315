"""Per-grasp geometric checks: penetration depth both ways, contacts on the part, approach angle."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from afforddex_core.data.objects.instance import ObjectInstance
from afforddex_core.hand.model import HandModel

CONTACT_DISTANCE = 0.004  # m: a hand surface point this close to the object touches it


@dataclass(frozen=True)
class GraspMetrics:
    penetration: np.ndarray  # (B,) m, the deepest point of hand in object or object in hand
    part_fraction: np.ndarray  # (B,) share of touching pad points whose nearest part is the group's
    contacts: np.ndarray  # (B,) touching pad points
    contact_links: np.ndarray  # (B,) distinct pad links touching
    approach_angle: np.ndarray  # (B,) deg between the palm's approach and the wanted one


@torch.no_grad()
def grasp_metrics(model: HandModel, obj: ObjectInstance, part: str, direction: np.ndarray, approach_local: np.ndarray,
                  rotation: torch.Tensor, translation: torch.Tensor, joints: torch.Tensor,
                  object_points: torch.Tensor) -> GraspMetrics:
    """`model` should sample its surface densely (the build uses 2048 points); object_points likewise."""
    pose = model.forward(rotation, translation, joints)
    surface, _, _ = model.surface_points(pose)
    d_hand = model.signed_distance(pose, object_points)  # (B, N)
    penetration = torch.maximum(torch.relu(-obj.sdf(surface)).amax(-1), torch.relu(-d_hand).amax(-1))
    pads, _ = model.contact_candidates(pose)  # contacts are where the finger and thumb pads touch
    link = model.contact_link
    d_obj = obj.sdf(pads)
    touching = d_obj.abs() < CONTACT_DISTANCE
    nearest_is_part = obj.sdf(pads, part=part) <= d_obj + 1e-3
    count = touching.sum(-1)
    on_part = (touching & nearest_is_part).sum(-1)
    links = torch.stack([torch.unique(link[t]).numel() * torch.ones(()) for t in touching]) if len(touching) else \
        torch.zeros(0)
    approach = pose.root[:, :3, :3] @ torch.as_tensor(approach_local, dtype=model.dtype)
    cos = (approach * -torch.as_tensor(direction, dtype=model.dtype)).sum(-1).clamp(-1, 1)
    return GraspMetrics(penetration.numpy(), (on_part / count.clamp_min(1)).numpy(), count.numpy(),
                        links.numpy().astype(int), np.degrees(torch.arccos(cos).numpy()))
