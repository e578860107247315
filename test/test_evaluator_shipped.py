"""The shipped evaluator on the release's own grasps: ground truth is retrieved far above chance (1/32),
and grasps put on the wrong object are not."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import torch
from cpu_share import cpu_threads

from afforddex_core.data.builder.rebuild import object_from_record
from afforddex_core.eval.feature_metrics import FeatureMetrics
from afforddex_core.geometry.rotations import quat_to_matrix
from afforddex_core.hand.config import load_hand_config
from afforddex_core.intention.sentence import compose_sentence
from afforddex_core.model_files import load_model, shipped_dir
from afforddex_core.text import get_text_encoder

RELEASE = Path(__file__).resolve().parents[1] / "dataset" / "release" / "objects"


def _first_objects(count: int) -> list[dict]:
    """The first object (by name) of each of the first `count` categories that has grasps."""
    seen, out = set(), []
    for path in sorted(RELEASE.glob("*.json")):
        record = json.loads(path.read_text())
        category = record["object"]["category"]
        if category not in seen and record["grasps"]:
            seen.add(category)
            out.append(record)
        if len(out) == count:
            break
    return out


def test_ground_truth_grasps_find_their_guidance_far_above_chance():
    torch.set_num_threads(cpu_threads())
    evaluator, meta = load_model(shipped_dir() / "evaluator.pt")
    assert meta["kind"] == "evaluator"
    metrics = FeatureMetrics(evaluator, load_hand_config("leap_right"), get_text_encoder("minilm"))
    objects = []
    for record in _first_objects(12):
        obj = object_from_record(record["object"])
        cloud = torch.tensor(obj.surface(2048, seed=0)[0], dtype=torch.float32)
        groups = {}
        for g in record["grasps"]:
            groups.setdefault((g["part"], g["direction"]), g)
        for (part, direction), g in list(groups.items())[:4]:
            sentence = compose_sentence(obj.category, g["intentions"][0], part, direction)
            entry = metrics.guidance(obj.category, f"{part}/{direction}", sentence)
            objects.append((entry, g, cloud))
    rng = np.random.default_rng(0)
    other_clouds = [objects[(i + 1 + rng.integers(len(objects) - 1)) % len(objects)][2] for i in range(len(objects))]
    for (entry, g, cloud), wrong in zip(objects, other_clouds, strict=True):
        r = torch.tensor(quat_to_matrix(g["quat_wxyz"]))[None]
        t, q = torch.tensor([g["translation"]]), torch.tensor([g["joints"]])
        metrics.add("ground truth", entry, r, t, q, cloud)
        metrics.add("on another object", entry, r, t, q, wrong)
    summary = metrics.summary()
    assert len(metrics.guidances) >= 32
    truth, wrong = summary["ground truth"], summary["on another object"]
    assert truth["top1"] > 8 / 32 and truth["top3"] > 0.5, summary
    assert wrong["top3"] < truth["top3"] - 0.2, summary
    assert wrong["fid"] > 0.0
