"""Synthesise and validate the grasps of one object: initialise per group, optimise, check, hold-test."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
import torch

from afforddex_core.data.objects.instance import ObjectInstance
from afforddex_core.data.objects.supports import support_pieces
from afforddex_core.data.semantics import semantics_of
from afforddex_core.data.synthesis.energy import EnergyWeights, GraspTarget
from afforddex_core.data.synthesis.groups import GraspGroup, groups_for
from afforddex_core.data.synthesis.hand_frames import grasp_frame
from afforddex_core.data.synthesis.hold_test import HoldTester
from afforddex_core.data.synthesis.init import initial_poses
from afforddex_core.data.synthesis.metrics import grasp_metrics
from afforddex_core.data.synthesis.optimise import OptimiserConfig, optimise
from afforddex_core.data.synthesis.squeeze import squeeze_targets
from afforddex_core.geometry.rotations import matrix_to_quat
from afforddex_core.hand.config import load_hand_config
from afforddex_core.hand.model import HandModel

MAX_PENETRATION = 0.005  # m
MIN_PART_FRACTION = 0.8
MAX_APPROACH_DEG = 45.0
MIN_CONTACT_LINKS = 2


@dataclass(frozen=True)
class SynthesisConfig:
    groups_per_object: int = 4
    candidates_per_group: int = 16
    optimiser: OptimiserConfig = OptimiserConfig()
    weights: EnergyWeights = EnergyWeights()
    object_points: int = 2048  # dense samples for the checks; the energy uses every 16th


class HandModels:
    """The hand twice: a light surface sample for the energy, a dense one for the checks."""

    def __init__(self, hand: str) -> None:
        cfg = load_hand_config(hand)
        self.light = HandModel(dataclasses.replace(cfg, surface_points=512))
        self.dense = HandModel(cfg)
        self.frame = grasp_frame(cfg.name)

    @property
    def name(self) -> str:
        return self.dense.name


def object_groups(obj: ObjectInstance, count: int) -> list[GraspGroup]:
    """`count` groups of the object; consecutive instances of a category take consecutive groups, so the
    category's instances cover all of its groups between them."""
    groups = groups_for(semantics_of(obj))
    start = obj.index * count
    return [groups[(start + k) % len(groups)] for k in range(min(count, len(groups)))]


def synthesise_object(obj: ObjectInstance, hands: HandModels, config: SynthesisConfig, seed: int) -> list[dict]:
    """The validated grasps of `obj` as records (dicts, JSON-ready), every metric included."""
    rng = np.random.default_rng([seed, obj.index] + [ord(c) for c in obj.category])
    torch.manual_seed(int(rng.integers(2**31)))
    pts, nrm, pid = obj.surface(config.object_points, seed=int(rng.integers(2**31)))
    dense_points = torch.tensor(pts, dtype=torch.float32)
    support = support_pieces(obj)
    tester = HoldTester(hands.dense.config, obj)
    groups = object_groups(obj, config.groups_per_object)
    n = config.candidates_per_group
    inits = []
    for group in groups:  # all groups in one batch: one optimisation per object
        sel = pid == obj.parts.index(group.part)
        inits.append(initial_poses(hands.light, hands.frame, pts[sel], nrm[sel], group.vector, n, rng))
    rot, trans, q = (torch.cat(x) for x in zip(*inits, strict=False))
    of = [g for g in groups for _ in range(n)]
    directions = torch.tensor(np.stack([g.vector for g in of]), dtype=torch.float32)
    target = GraspTarget(obj, [g.part for g in of], directions, dense_points[::16], support)
    out = optimise(hands.light, hands.frame, target, rot, trans, q, config.optimiser, config.weights)
    squeeze = squeeze_targets(hands.dense, obj, out.rotation, out.translation, out.joints)
    records: list[dict] = []
    for k, group in enumerate(groups):
        rows = slice(k * n, (k + 1) * n)
        m = grasp_metrics(hands.dense, obj, group.part, group.vector, hands.frame.approach, out.rotation[rows],
                          out.translation[rows], out.joints[rows], dense_points)
        geometric = ((m.penetration < MAX_PENETRATION) & (m.part_fraction >= MIN_PART_FRACTION)
                     & (m.approach_angle <= MAX_APPROACH_DEG) & (m.contact_links >= MIN_CONTACT_LINKS))
        for j in np.flatnonzero(geometric):
            i = k * n + int(j)
            r, t, qi, si = (out.rotation[i].numpy(), out.translation[i].numpy(), out.joints[i].numpy(),
                            squeeze[i].numpy())
            verdict = tester.test(r, t, qi, si)
            if verdict.count == 0:
                continue
            records.append({
                "object": obj.name, "part": group.part, "direction": group.direction,
                "intentions": list(group.intentions), "hand": hands.name,
                "quat_wxyz": _round(matrix_to_quat(r)), "translation": _round(t), "joints": _round(qi),
                "squeeze": _round(si), "held": verdict.held.astype(int).tolist(), "held_count": verdict.count,
                "shift_m": _round(verdict.shift), "penetration_m": round(float(m.penetration[j]), 6),
                "part_fraction": round(float(m.part_fraction[j]), 4), "contact_points": int(m.contacts[j]),
                "contact_links": int(m.contact_links[j]), "approach_deg": round(float(m.approach_angle[j]), 2),
                "energy": {key: round(float(v[i]), 6) for key, v in out.energy.items()},
            })
    return records


def _round(a: np.ndarray, digits: int = 6) -> list[float]:
    return [round(float(x), digits) for x in np.asarray(a).ravel()]
