"""The squeeze target of a grasp: joints moved so the finger contacts press into the object, as
DexGraspNet's test drives its hand (the target of the joint controllers, not a pose the hand reaches)."""

from __future__ import annotations

import torch

from afforddex_core.data.objects.instance import ObjectInstance
from afforddex_core.data.synthesis.optimise import finger_groups, nearest_per_finger
from afforddex_core.hand.model import HandModel

SQUEEZE_RAD = 0.2  # the largest joint step


def squeeze_targets(model: HandModel, obj: ObjectInstance, rotation: torch.Tensor, translation: torch.Tensor,
                    joints: torch.Tensor, amount: float = SQUEEZE_RAD) -> torch.Tensor:
    """(B, J) joint targets: a step of at most `amount` rad per joint down the gradient of the summed
    signed distance of each finger's nearest pad point, within the joint limits."""
    with torch.enable_grad():
        q = joints.detach().clone().requires_grad_(True)
        pose = model.forward(rotation, translation, q)
        candidates, _ = model.contact_candidates(pose)
        chosen = nearest_per_finger(obj, candidates, finger_groups(model))
        contacts = torch.gather(candidates, 1, chosen[..., None].expand(-1, -1, 3))
        (grad,) = torch.autograd.grad(obj.sdf(contacts).sum(), q)
    step = -grad / grad.abs().amax(dim=1, keepdim=True).clamp_min(1e-9) * amount
    return torch.maximum(torch.minimum(joints + step, model.upper), model.lower).detach()
