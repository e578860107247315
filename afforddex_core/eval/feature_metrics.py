"""FID and R-precision of grasps in the evaluator's feature space, collected over an evaluation run.

Guidances are registered once each with their category and grasp group; grasps are added under a label
("ground truth", or a method and stage) with the guidance they were made for. FID compares each label's
grasp features with the ground truth's; R-precision ranks each grasp's own guidance in a pool of 32
(retrieval.guidance_pools: 3 of the same category and another group, 28 of other categories).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import torch

from afforddex_core.eval.evaluator import GraspEvaluator, hand_object_cloud
from afforddex_core.eval.retrieval import POOL_SIZE, frechet_distance, guidance_pools, r_precision
from afforddex_core.hand.config import HandConfig
from afforddex_core.hand.model import HandModel

GROUND_TRUTH = "ground truth"


class FeatureMetrics:
    def __init__(self, evaluator: GraspEvaluator, hand_cfg: HandConfig, text_encoder) -> None:
        self.evaluator, self.text_encoder = evaluator, text_encoder
        self.hand = HandModel(dataclasses.replace(hand_cfg, surface_points=evaluator.cfg.hand_surface_points))
        self.guidances: list[tuple[str, str, str]] = []  # (category, group key, sentence)
        self._entry: dict[tuple[str, str, str], int] = {}
        self.features: dict[str, list[np.ndarray]] = {}
        self.entries: dict[str, list[int]] = {}

    def guidance(self, category: str, group_key: str, sentence: str) -> int:
        """The index of a guidance (registered on first sight)."""
        key = (category, group_key, sentence)
        if key not in self._entry:
            self._entry[key] = len(self.guidances)
            self.guidances.append(key)
        return self._entry[key]

    @torch.no_grad()
    def add(self, label: str, entry: int, rotation: torch.Tensor, translation: torch.Tensor, joints: torch.Tensor,
            object_points: torch.Tensor) -> None:
        """Grasps (B, ...) made for guidance `entry` on an object cloud (N, 3), N >= the evaluator's object points."""
        pose = self.hand.forward(rotation.float(), translation.float(), joints.float())
        n = self.evaluator.cfg.object_points
        idx = torch.linspace(0, object_points.shape[0] - 1, n).round().long()
        obj = object_points[idx].float()[None].expand(rotation.shape[0], -1, -1)
        points, flag = hand_object_cloud(self.hand, pose, obj, self.evaluator.cfg.hand_points)
        self.features.setdefault(label, []).append(self.evaluator.grasp_features(points, flag).numpy())
        self.entries.setdefault(label, []).extend([entry] * rotation.shape[0])

    @torch.no_grad()
    def summary(self, seed: int = 0) -> dict[str, dict[str, float]]:
        """Per label: FID against the ground truth (when both have two or more grasps), R-precision top 1-3;
        empty when there are too few guidances for a pool."""
        cats = [c for c, _, _ in self.guidances]
        if len(self.guidances) < POOL_SIZE or not self.features:
            return {}
        pools = guidance_pools(cats, [k for _, k, _ in self.guidances], np.random.default_rng(seed))
        text = self.evaluator.text_features(self.text_encoder.encode([s for _, _, s in self.guidances])).numpy()
        feats = {label: np.concatenate(f) for label, f in self.features.items()}
        reference = feats.get(GROUND_TRUTH)
        out = {}
        for label, f in feats.items():
            top = r_precision(f, text, pools[np.asarray(self.entries[label])])
            row = {f"top{k}": v for k, v in top.items()}
            if reference is not None and len(reference) > 1 and len(f) > 1:
                row["fid"] = frechet_distance(f, reference)
            row["grasps"] = len(f)
            out[label] = row
        return out
