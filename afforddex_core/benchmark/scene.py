"""One benchmark case: a test scene, the group of its first grasp, the object, and how grasps on it score.

Per grasp: max penetration (the object's 4096 surface samples inside the hand, m), simulation success by
both criteria (eval/sim_success.py), Q1 (eval/force_closure.py), the hand chamfer to the nearest
ground-truth grasp of the group (m); per case: the diversity of its samples (eval/diversity.py).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch

from afforddex_core.data.builder.rebuild import object_from_record
from afforddex_core.data.datasets import direction_one_hot, load_scene
from afforddex_core.data.objects.instance import ObjectInstance
from afforddex_core.data.synthesis.hold_test import HoldTester
from afforddex_core.eval.diversity import grasp_diversity
from afforddex_core.eval.force_closure import grasp_q1
from afforddex_core.eval.grasp_metrics import max_penetration
from afforddex_core.eval.sim_success import simulate
from afforddex_core.hand.model import HandModel

Grasps = tuple[torch.Tensor, torch.Tensor, torch.Tensor]  # rotation (B, 3, 3), translation (B, 3), joints (B, J)


@dataclass
class Case:
    scene: str
    category: str
    z: dict  # the scene file
    group: int
    sentence: str
    direction: torch.Tensor  # (1, 6)
    points: torch.Tensor  # (1, N, 3) the scene cloud
    gt_rows: np.ndarray  # the group's ground-truth grasps (rows of the scene's grasp arrays)
    obj: ObjectInstance
    object_from_scene: np.ndarray
    surface: np.ndarray  # (4096, 3) object surface samples, scene frame
    normals: np.ndarray
    tester: HoldTester

    def gt_grasps(self, count: int) -> Grasps:
        rows = self.gt_rows[:count]
        pose = torch.from_numpy(self.z["hand_pose"][rows]).double()
        return pose[:, :3, :3], pose[:, :3, 3], torch.from_numpy(self.z["joints"][rows]).double()

    def target(self, kind: str) -> list[np.ndarray]:
        """The ground-truth maps of a map kind for this group (contact: one per group grasp)."""
        if kind == "contact":
            return [self.z["contact"][k].astype(np.float32) for k in self.gt_rows]
        if kind == "part":
            return [self.z["part_mask"][self.group].astype(np.float32)]
        return [self.z["affordance"][self.group].astype(np.float32)]


def load_case(data: Path, release: Path, scene: dict, hand: HandModel, z: dict | None = None) -> Case:
    """`z`: the scene file when the caller has already read it."""
    z = z if z is not None else load_scene(str(Path(data, "scenes", f"{scene['scene']}.npz")))
    g = int(z["grasp_group"][0])
    group = z["meta"]["groups"][g]
    record = json.loads(Path(release, "objects", f"{scene['object']}.json").read_text())["object"]
    obj = object_from_record(record)
    scene_from_object = z["scene_from_object"].astype(np.float64)
    surface, normals, _ = obj.surface(4096, seed=0)
    return Case(scene["scene"], z["meta"]["category"], z, g, group["sentences"][0],
                direction_one_hot(group["direction"])[None], torch.from_numpy(z["points"])[None],
                np.flatnonzero(z["grasp_group"] == g), obj, np.linalg.inv(scene_from_object),
                surface @ scene_from_object[:3, :3].T + scene_from_object[:3, 3], normals @ scene_from_object[:3, :3].T,
                HoldTester(hand.config, obj))


@dataclass
class Outcomes:
    """Per-grasp figures of one set of grasps on one case."""

    penetration: np.ndarray  # m
    all_six: np.ndarray
    paper: np.ndarray
    q1: np.ndarray
    gt_chamfer: np.ndarray  # m
    diversity: object  # eval/diversity.Diversity


def nearest_chamfer(hand: HandModel, pred: Grasps, gt: Grasps) -> np.ndarray:
    """(B,) symmetric hand chamfer (m) of each predicted grasp to its nearest ground-truth grasp."""
    pa = hand.surface_points(hand.forward(*(a.double() for a in pred)))[0]
    pb = hand.surface_points(hand.forward(*(a.double() for a in gt)))[0]
    out = []
    for p in pa:
        d = torch.cdist(p[None].expand(len(pb), -1, -1), pb)
        out.append(float((0.5 * (d.min(2).values.mean(-1) + d.min(1).values.mean(-1))).min()))
    return np.asarray(out)


@torch.no_grad()
def score(case: Case, grasps: Grasps, dense: HandModel, light: HandModel) -> Outcomes:
    r, t, q = (a.double() for a in grasps)
    pose = dense.forward(r, t, q)
    pen = max_penetration(dense, pose, torch.from_numpy(case.surface)).numpy()
    r_np, t_np, q_np = r.numpy(), t.numpy(), q.numpy()
    sim = simulate(dense, case.obj, case.object_from_scene, r_np, t_np, q_np, pen, case.tester)
    hand_pts, _, links = dense.surface_points(pose)
    centre = 0.5 * (case.surface.min(0) + case.surface.max(0))
    q1 = grasp_q1(hand_pts.numpy(), links.numpy(), case.surface, case.normals, centre, pen)
    chamfer = nearest_chamfer(light, (r, t, q), case.gt_grasps(len(case.gt_rows)))
    return Outcomes(pen, sim.all_six, sim.paper, np.asarray(q1), chamfer, grasp_diversity(r_np, t_np, q_np))
