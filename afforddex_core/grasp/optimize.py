"""Affordance-guided grasp optimisation (AffordDexGrasp section 3.4, supplement B): a test-time refinement
of GFM's coarse grasps that lowers penetration while keeping the intention (the affordance contacts).

L = 100 L_aff-dist + 10 L_aff-finger + 100 L_pen + 10 L_spen + 100 L_joint (+ 1000 L_table, ours)

L_aff-dist    sum over contact candidates p with d(p_coarse) < tau1 or d(p) < tau1 of d(p), where d is the
              distance to the nearest object point of affordance > tau2, divided by the number of
              candidates (the LEAP model has 256; a plain sum would outweigh penetration 100 to 1)
L_aff-finger  sum over fingertips whose coarse position had d < tau3 of their displacement from it
L_pen         sum of penetration depths of object points inside the hand (the hand's signed distance)
L_spen        the hand's self-penetration; L_joint: distance outside the joint limits
L_table       sum of depths of the hand's collision spheres below the table plane (z = table_z + margin)
The penetration term looks at the cloud points nearest each hand (re-picked every 25 iterations).
All grasps of a request are optimised together as one batch with Adam.
With `compiled`, each step (loss, gradient by torch.func.grad, Adam's update) and each re-pick run as
torch.compile (inductor) graphs: on 2 CPU cores 200 steps take about 0.35-0.45 s instead of 1.2 s, after a
first call that compiles for about a minute (again for a new batch size; the compiled code is cached on
disk). The terms are the same ones by plain autograd; the loss and gradient agree with the eager path's to
about 1e-4 of their size (float sums in another order), Adam's update with the fused kernel's to rounding.
Over 200 steps that can flip a choice of nearest points, so a grasp may end a few millimetres elsewhere.
"""

from __future__ import annotations

from dataclasses import dataclass

import fpsample
import numpy as np
import torch

from afforddex_core.geometry.torch_rotations import matrix_to_rot6d, rot6d_to_matrix
from afforddex_core.grasp.adam_steps import AdamSteps
from afforddex_core.hand.model import HandModel, HandPose, ShapeCandidates


@dataclass(frozen=True)
class OptimizeConfig:
    iterations: int = 200
    # step sizes chosen on the validation objects (seen-category test objects of Open Set A): 3e-4 / 2e-3 /
    # 3e-3 removed 66 % of the mean max-penetration and moved the hand 0.90 cm (hand chamfer); 5e-4 / 3e-3 /
    # 5e-3 removed 74 % but moved it 1.15 cm
    lr_translation: float = 3e-4  # m per step (Adam)
    lr_rotation: float = 2e-3
    lr_joints: float = 3e-3  # rad per step
    aff_dist: float = 100.0
    aff_finger: float = 10.0
    pen: float = 100.0
    spen: float = 10.0
    joint: float = 100.0
    # the table term outweighs the others: at 100 the contact and penetration terms pushed 10 of the demo cloud's
    # 32 grasps to 1-25 mm under the table top (some deeper than the GFM had them), at 1000 none
    table: float = 1000.0
    tau1: float = 0.02  # m: contact candidates within this of the affordance area are pulled onto it
    tau2: float = 0.5  # affordance value that makes a point part of the area
    tau3: float = 0.02  # m: fingertips within this of the area keep their place
    table_z: float | None = 0.0  # m; None: no table term
    # m: the spheres' bottom stays this far above the table, so that the arm planner's primitive collision geoms
    # of the hand (grasp_dispatch's), which reach 6.8 mm lower than the spheres in the median (p90 9.5 mm) over
    # random hand poses, clear it too: the demo cloud's grasps that the arm can execute rose from 13 to 21 of 32
    table_margin: float = 0.008
    near_points: int = 160  # per grasp: the cloud points nearest the hand that the penetration term sees
    shape_candidates: int = 4  # hand shapes per point for its signed distance
    refresh_every: int = 25  # iterations between re-picking those points and shapes
    area_points: int = 384  # the affordance area is farthest-point thinned to this many points
    area_candidates: int = 12  # area points per contact candidate, its nearest at the last refresh
    compiled: bool = False  # run each step as a torch.compile graph (see the module's docstring)


@dataclass
class OptimizedGrasps:
    rotation: torch.Tensor  # (B, 3, 3)
    translation: torch.Tensor  # (B, 3)
    joints: torch.Tensor  # (B, J)
    terms: dict[str, torch.Tensor]  # the final loss terms, (B,) each


def _area_distance(points: torch.Tensor, area: torch.Tensor) -> torch.Tensor:
    """(B, K) distance of points (B, K, 3) to the nearest area point (M, 3); +inf when the area is empty."""
    if area.shape[0] == 0:
        return torch.full(points.shape[:-1], float("inf"), dtype=points.dtype, device=points.device)
    # |p|^2 + |a|^2 - 2 p.a by one matmul (cdist's backward is slow on CPUs); the root only of the minimum
    sq = (points * points).sum(-1, keepdim=True) + (area * area).sum(-1) - 2.0 * points @ area.T
    return sq.min(dim=-1).values.clamp_min(1e-12).sqrt()


class _NearCloud:
    """The cloud points nearest each grasp's hand and their candidate hand shapes, and the affordance-area
    points nearest each contact candidate, re-picked now and then: only points near the hand can enter
    it, and a candidate's nearest area point is among its few nearest of the last refresh."""

    def __init__(self, hand: HandModel, cloud: torch.Tensor, area: torch.Tensor, cfg: OptimizeConfig) -> None:
        self.hand, self.cloud, self.area, self.cfg = hand, cloud, area, cfg

    def refresh(self, r6: torch.Tensor, t: torch.Tensor, q: torch.Tensor) -> None:
        """Re-pick at the pose (r6, t, q)."""
        pick = _compiled_pick if self.cfg.compiled else _pick
        area_near, self.points, shapes, kind, size = pick(self.hand, self.cloud, self.area, r6, t, q, self.cfg)
        self.candidates = ShapeCandidates(shapes, kind, size)
        if area_near is not None:
            self.area_near = area_near

    def penetration(self, pose: HandPose, dense: bool = False) -> torch.Tensor:
        return self.hand.penetration_near(pose, self.points, self.candidates, dense)

    def area_distance(self, contacts: torch.Tensor) -> torch.Tensor:
        """(B, K) distance of each contact candidate (B, K, 3) to the affordance area (+inf when empty)."""
        if self.area.shape[0] == 0:
            return torch.full(contacts.shape[:-1], float("inf"), dtype=contacts.dtype, device=contacts.device)
        with torch.no_grad():  # the nearest of the candidate's area points; the gradient flows through it alone
            pick = (contacts[:, :, None] - self.area_near).norm(dim=-1).argmin(dim=-1)
        nearest = torch.gather(self.area_near, 2, pick[:, :, None, None].expand(-1, -1, 1, 3))[:, :, 0]
        return (contacts - nearest).norm(dim=-1)


@torch.no_grad()
def _pick(hand: HandModel, cloud: torch.Tensor, area: torch.Tensor, r6: torch.Tensor, t: torch.Tensor,
          q: torch.Tensor, cfg: OptimizeConfig) -> tuple[torch.Tensor | None, ...]:
    """What _NearCloud.refresh keeps: (area points nearest each contact candidate (B, K, k, 3) or None for an
    empty area, cloud points nearest each hand (B, n, 3), their candidate shapes' indices, kinds and sizes)."""
    pose = hand.forward_unchecked(rot6d_to_matrix(r6), t, q)
    area_near = None
    if area.shape[0]:
        contacts, _ = hand.contact_candidates(pose)
        k = min(cfg.area_candidates, area.shape[0])
        sq = (contacts * contacts).sum(-1, keepdim=True) + (area * area).sum(-1) - 2.0 * contacts @ area.T
        area_near = area[sq.topk(k, dim=-1, largest=False).indices]
    spheres, radii = hand.penetration_spheres(pose)  # a cheap proxy of the hand's volume
    gap = (torch.cdist(cloud[None].expand(pose.batch, -1, -1), spheres) - radii).amin(-1)
    points = cloud[gap.topk(min(cfg.near_points, cloud.shape[0]), dim=-1, largest=False).indices]
    cand = hand.nearest_shapes(pose, points, cfg.shape_candidates)
    return area_near, points, cand.shapes, cand.kind, cand.size


# inductor options for the optimisation's graphs, whose tensors are a few thousand numbers, most of them xyz
# triples: one thread (two threads' synchronisation costs more than it parallelises), 8-wide vectors (16-wide
# ones run mostly masked over a last dimension of 3) and a C++ wrapper (the Python one's per-kernel calls and
# allocations cost about as much as the kernels); on 2 CPU cores each step 1.3 ms instead of 2.0 ms
_SMALL_TENSORS = {"cpp.threads": 1, "cpp.simdlen": 8, "cpp_wrapper": True}

# compiled for the first request's sizes; the affordance area's size changes between requests, and a second
# size makes torch.compile recompile once with that size symbolic
_compiled_pick = torch.compile(_pick)


@dataclass
class _Coarse:
    """What the terms keep of the coarse grasp: its fingertips and which contacts and tips were near the area."""

    tips: torch.Tensor  # (B, F, 3)
    contact_near: torch.Tensor  # (B, K) bool: d(p_coarse) < tau1
    tip_near: torch.Tensor  # (B, F) bool: d(q_coarse) < tau3


def _thin(area: torch.Tensor, count: int) -> torch.Tensor:
    """At most `count` farthest-point samples of the area: distances to it change by about their spacing."""
    if area.shape[0] <= count:
        return area
    idx = fpsample.bucket_fps_kdline_sampling(area.detach().cpu().float().numpy(), count, h=5, start_idx=0)
    return area[torch.as_tensor(idx.astype(np.int64), device=area.device)]


def loss_terms(hand: HandModel, pose: HandPose, near: _NearCloud, coarse: _Coarse, cfg: OptimizeConfig,
               dense: bool = False) -> dict[str, torch.Tensor]:
    """The terms (B,) each and their weighted "total". dense: the penetration terms by plain autograd over
    every pair (what torch.compile traces) instead of the backward passes that visit penetrating pairs only."""
    contacts, tips, spheres = hand.body_points(pose)
    d_now = near.area_distance(contacts)
    pulled = coarse.contact_near | (d_now < cfg.tau1)
    terms = {
        "aff_dist": torch.where(pulled, d_now, torch.zeros_like(d_now)).sum(-1) / d_now.shape[-1],
        "aff_finger": ((tips - coarse.tips).norm(dim=-1) * coarse.tip_near).sum(-1),
        "pen": near.penetration(pose, dense).sum(-1),
        "spen": hand.self_penetration_dense(spheres) if dense else hand.self_penetration(pose, spheres),
        "joint": hand.joint_limit_penalty_unchecked(pose.joints),
    }
    if cfg.table_z is not None:
        bottom = spheres[..., 2] - hand.sphere_radius
        terms["table"] = torch.relu(cfg.table_z + cfg.table_margin - bottom).sum(-1)
    terms["total"] = sum(getattr(cfg, k) * v for k, v in terms.items())
    return terms


def _step_total(hand: HandModel, r6: torch.Tensor, t: torch.Tensor, q: torch.Tensor, near: _NearCloud,
                coarse: _Coarse, cfg: OptimizeConfig, dense: bool) -> torch.Tensor:
    """The batch's summed loss at the pose (r6, t, q): what each step differentiates."""
    pose = hand.forward_unchecked(rot6d_to_matrix(r6), t, q)  # checked by optimize_grasps' first forward
    return loss_terms(hand, pose, near, coarse, cfg, dense)["total"].sum()


def _step_gradient(hand: HandModel, r6: torch.Tensor, t: torch.Tensor, q: torch.Tensor, near: _NearCloud,
                   coarse: _Coarse, cfg: OptimizeConfig) -> tuple[torch.Tensor, ...]:
    """The gradient of the dense step loss by (t, r6, q), by torch.func.grad: traced as one graph, so that
    torch.compile fuses the forward and backward passes and no autograd graph is built at run time."""
    def total(t: torch.Tensor, r6: torch.Tensor, q: torch.Tensor) -> torch.Tensor:
        return _step_total(hand, r6, t, q, near, coarse, cfg, True)

    return torch.func.grad(total, argnums=(0, 1, 2))(t, r6, q)


def _adam_step(hand: HandModel, adam: AdamSteps, near: _NearCloud, coarse: _Coarse, cfg: OptimizeConfig) -> None:
    """One step of the compiled path: the gradient (_step_gradient) and Adam's update of (t, r6, q) in place."""
    t, r6, q = adam.params
    adam.step_in_graph(_step_gradient(hand, r6, t, q, near, coarse, cfg))


# compiled at their first call, per shape (dynamic=False: no slower shape-generic code); _SMALL_TENSORS is for
# CPUs, a GPU's graphs keep inductor's defaults (dynamo keeps each backend's graphs apart)
_compiled_adam_step = {"cpu": torch.compile(_adam_step, fullgraph=True, dynamic=False, options=_SMALL_TENSORS),
                       "gpu": torch.compile(_adam_step, fullgraph=True, dynamic=False)}


def optimize_grasps(hand: HandModel, rotation: torch.Tensor, translation: torch.Tensor, joints: torch.Tensor,
                    cloud: torch.Tensor, affordance: torch.Tensor, cfg: OptimizeConfig = OptimizeConfig()
                    ) -> OptimizedGrasps:
    """Refine a batch of grasps (rotation (B, 3, 3), translation (B, 3), joints (B, J)) on one cloud
    (N, 3) with its affordance (N,). Returns the refined grasps and their final terms."""
    if cloud.dim() != 2 or cloud.shape[-1] != 3 or affordance.shape != cloud.shape[:1]:
        raise ValueError(f"cloud must be (N, 3) with affordance (N,), got {tuple(cloud.shape)} and "
                         f"{tuple(affordance.shape)}")
    if cfg.iterations < 0:
        raise ValueError("iterations must be >= 0")
    dt = hand.dtype
    cloud, affordance = cloud.to(dt), affordance.to(dt)
    area = _thin(cloud[affordance > cfg.tau2], cfg.area_points)
    with torch.no_grad():
        start = hand.forward(rotation.to(dt), translation.to(dt), joints.to(dt))
        tips = hand.fingertips(start)
        coarse = _Coarse(tips, _area_distance(hand.contact_candidates(start)[0], area) < cfg.tau1,
                         _area_distance(tips, area) < cfg.tau3)
    # the compiled path differentiates by torch.func; the eager one by autograd through its sparse backward passes
    r6 = matrix_to_rot6d(rotation.to(dt)).clone().requires_grad_(not cfg.compiled)
    t = translation.to(dt).clone().requires_grad_(not cfg.compiled)
    q = joints.to(dt).clone().requires_grad_(not cfg.compiled)
    adam = AdamSteps([t, r6, q], [cfg.lr_translation, cfg.lr_rotation, cfg.lr_joints])
    near = _NearCloud(hand, cloud, area, cfg)
    compiled_step = _compiled_adam_step["cpu" if t.device.type == "cpu" else "gpu"]
    for i in range(cfg.iterations):
        if i % cfg.refresh_every == 0:
            near.refresh(r6, t, q)
        if cfg.compiled:
            compiled_step(hand, adam, near, coarse, cfg)
        else:
            total = _step_total(hand, r6, t, q, near, coarse, cfg, False)
            adam.step(torch.autograd.grad(total, [t, r6, q]))
    with torch.no_grad():
        q_final = torch.maximum(torch.minimum(q, hand.upper), hand.lower)
        rot = rot6d_to_matrix(r6)
        pose = hand.forward(rot, t, q_final)
        near.refresh(r6, t, q_final)
        terms = loss_terms(hand, pose, near, coarse, cfg)
    return OptimizedGrasps(rot.detach(), t.detach(), q_final.detach(), {k: v.detach() for k, v in terms.items()})
