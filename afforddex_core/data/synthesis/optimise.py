"""Gradient descent on the grasp energy for a batch of hands (Adam), contacts re-chosen as it goes.

Each finger contributes one contact: the candidate point on its pads nearest the object, re-chosen
every `reselect_every` steps (DexGraspNet switches contacts at random; nearest-per-finger converges in
far fewer steps on a CPU).
"""

from __future__ import annotations

from dataclasses import dataclass

import torch

from afforddex_core.data.objects.instance import ObjectInstance
from afforddex_core.data.synthesis.energy import EnergyWeights, GraspTarget, grasp_energy
from afforddex_core.data.synthesis.hand_frames import GraspFrame
from afforddex_core.geometry.torch_rotations import rot6d_to_matrix
from afforddex_core.hand.model import HandModel, HandPose


@dataclass(frozen=True)
class OptimiserConfig:
    steps: int = 100
    lr_translation: float = 0.003
    lr_rotation: float = 0.02
    lr_joints: float = 0.04
    reselect_every: int = 20


@dataclass
class OptimisedBatch:
    rotation: torch.Tensor  # (B, 3, 3)
    translation: torch.Tensor  # (B, 3)
    joints: torch.Tensor  # (B, J)
    energy: dict[str, torch.Tensor]  # final terms, (B,) each


def finger_groups(model: HandModel) -> list[torch.Tensor]:
    """Contact-candidate indices per finger (links grouped by their two-letter prefix: if_, ff, th, ...)."""
    names = [model.link_names[i][:2] for i in model.contact_link.tolist()]
    return [torch.tensor([i for i, n in enumerate(names) if n == f]) for f in sorted(set(names))]


def nearest_per_finger(obj: ObjectInstance, candidates: torch.Tensor, fingers: list[torch.Tensor]) -> torch.Tensor:
    """(B, K) index of each finger's candidate nearest the object surface."""
    with torch.no_grad():
        d = obj.sdf(candidates).abs()  # (B, C)
        return torch.stack([f[d[:, f].argmin(dim=1)] for f in fingers], dim=1)  # (B, K)


def optimise(model: HandModel, frame: GraspFrame, target: GraspTarget, rotation: torch.Tensor,
             translation: torch.Tensor, joints: torch.Tensor, config: OptimiserConfig = OptimiserConfig(),
             weights: EnergyWeights = EnergyWeights()) -> OptimisedBatch:
    rot6d = rotation[:, :, :2].transpose(1, 2).reshape(-1, 6).clone().requires_grad_(True)
    trans = translation.clone().requires_grad_(True)
    q = joints.clone().requires_grad_(True)
    opt = torch.optim.Adam([{"params": [trans], "lr": config.lr_translation},
                            {"params": [rot6d], "lr": config.lr_rotation},
                            {"params": [q], "lr": config.lr_joints}])
    fingers = finger_groups(model)
    approach_local = torch.as_tensor(frame.approach, dtype=model.dtype)
    chosen = None
    terms: dict[str, torch.Tensor] = {}
    for step in range(config.steps + 1):
        pose: HandPose = model.forward(rot6d, trans, q)
        candidates, _ = model.contact_candidates(pose)
        if chosen is None or step % config.reselect_every == 0:
            chosen = nearest_per_finger(target.obj, candidates, fingers)
        contacts = torch.gather(candidates, 1, chosen[..., None].expand(-1, -1, 3))
        approach = pose.root[:, :3, :3] @ approach_local
        terms = grasp_energy(model, pose, contacts, approach, target, weights)
        if step == config.steps:
            break
        opt.zero_grad()
        terms["total"].sum().backward()
        opt.step()
        with torch.no_grad():
            q.copy_(torch.maximum(torch.minimum(q, model.upper), model.lower))
    with torch.no_grad():
        rot = rot6d_to_matrix(rot6d)
    return OptimisedBatch(rot.detach(), trans.detach(), q.detach(), {k: v.detach() for k, v in terms.items()})
