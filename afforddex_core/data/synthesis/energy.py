"""The grasp energy, in the spirit of DexGraspNet, plus intention terms.

E = w_fc E_fc + w_dis E_dis + w_pen E_pen + w_spen E_spen + w_joints E_joints      (DexGraspNet)
  + w_part E_part + w_dir E_dir + w_support E_support                               (ours)

E_fc     || G f ||: G the 6 x 3k grasp matrix of the k contact points, f the inward object normals there
E_dis    sum |sdf(contact)|: contacts on the object surface
E_pen    sum of penetration depths: hand surface points inside the object (analytic object sdf) and
         a sparse set of object surface points inside the hand (catches thin parts between hand samples)
E_spen   overlap of the hand's self-penetration spheres
E_joints distance outside the joint limits
E_part   sum relu(sdf_part(contact) - tol): contacts on the group's part
E_dir    1 + a . d: the palm's approach a opposite the group's direction d
E_support sum relu(margin - sdf_support(hand surface)): the table and shelf out of reach
"""

from __future__ import annotations

from dataclasses import dataclass, field

import torch

from afforddex_core.data.objects.instance import ObjectInstance
from afforddex_core.data.objects.pieces import Piece, PiecesSdf
from afforddex_core.hand.model import HandModel, HandPose


@dataclass(frozen=True)
class EnergyWeights:
    fc: float = 1.0
    dis: float = 100.0
    pen: float = 300.0
    spen: float = 10.0
    joints: float = 1.0
    part: float = 100.0
    dir: float = 2.0
    support: float = 100.0
    part_tol: float = 0.004  # m
    support_margin: float = 0.005  # m


@dataclass
class GraspTarget:
    """What one batch optimises against: the object, each element's group part and direction, the support."""

    obj: ObjectInstance
    parts: list[str]  # (B,) the group part of each batch element
    direction: torch.Tensor  # (B, 3) unit, object towards the hand
    object_points: torch.Tensor  # (N, 3) surface samples
    support: list[Piece]
    support_sdf: PiecesSdf = field(init=False)

    def __post_init__(self) -> None:
        self.support_sdf = PiecesSdf(self.support)  # built once, queried every step

    def part_sdf(self, points: torch.Tensor) -> torch.Tensor:
        """Signed distance of points (B, K, 3) to each element's own part."""
        out = torch.zeros(points.shape[:-1], dtype=points.dtype)
        for part in sorted(set(self.parts)):
            rows = torch.tensor([i for i, p in enumerate(self.parts) if p == part])
            out[rows] = self.obj.sdf(points[rows], part=part)
        return out


def _normals(obj: ObjectInstance, points: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """(sdf, outward unit normal) at points; the sdf carries gradients, the normal is a constant of the step
    (as DexGraspNet takes it from the mesh)."""
    d = obj.sdf(points)
    with torch.enable_grad():
        p = points.detach().requires_grad_(True)
        (g,) = torch.autograd.grad(obj.sdf(p).sum(), p)
    return d, g / (g.norm(dim=-1, keepdim=True) + 1e-9)


def force_closure(contacts: torch.Tensor, inward: torch.Tensor) -> torch.Tensor:
    """DexGraspNet's E_fc = || G f || for contacts (B, K, 3) with unit inward normals (B, K, 3)."""
    b, k, _ = contacts.shape
    x, y, z = contacts.unbind(-1)
    zero = torch.zeros_like(x)
    skew = torch.stack([zero, -z, y, z, zero, -x, -y, x, zero], -1).reshape(b, k, 3, 3)
    eye = torch.eye(3, dtype=contacts.dtype).expand(b, k, 3, 3)
    g = torch.cat([eye, skew], dim=2)  # (B, K, 6, 3): each contact's force and torque map
    wrench = (g @ inward[..., None]).squeeze(-1).sum(1)  # (B, 6)
    return wrench.norm(dim=-1)


def grasp_energy(model: HandModel, pose: HandPose, contacts: torch.Tensor, approach: torch.Tensor,
                 target: GraspTarget, w: EnergyWeights = EnergyWeights()) -> dict[str, torch.Tensor]:
    """All terms (B,) and their weighted sum 'total'. contacts: (B, K, 3) world points; approach (B, 3)."""
    sdf, normal = _normals(target.obj, contacts)
    part_sdf = target.part_sdf(contacts)
    surface, _, _ = model.surface_points(pose)
    inside_object = torch.relu(-target.obj.sdf(surface)).sum(-1)
    hand_sd = model.signed_distance(pose, target.object_points)
    support = target.support_sdf(surface)
    terms = {
        "fc": force_closure(contacts, -normal),
        "dis": sdf.abs().sum(-1),
        "pen": inside_object + torch.relu(-hand_sd).sum(-1),
        "spen": model.self_penetration(pose),
        "joints": model.joint_limit_penalty(pose.joints),
        "part": torch.relu(part_sdf - w.part_tol).sum(-1),
        "dir": 1.0 + (approach * target.direction).sum(-1),
        "support": torch.relu(w.support_margin - support).sum(-1),
    }
    terms["total"] = sum(getattr(w, k) * v for k, v in terms.items())
    return terms
