"""Normals estimated from a cloud, and the planner feeding them to an AFM trained with normals."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import torch

from afforddex_core.data.objects.catalog import sample_object
from afforddex_core.geometry.normals import outward_normals
from afforddex_core.planner import GraspPlanner
from afforddex_core.planner_benchmark import mug_cloud

REPO = Path(__file__).resolve().parents[1]
NORMALS_AFM = REPO / "afforddex_core" / "checkpoints" / "leap_right_open_set_a" / "afm.pt"  # the shipped AFM takes normals


@pytest.mark.parametrize("name", ["mug", "apple", "spoon"])
def test_estimated_normals_agree_with_the_mesh(name):
    points, mesh_normals, _ = sample_object(name, 0, seed=0).surface(4096, seed=1)
    normals = outward_normals(points)
    cos = np.einsum("ij,ij->i", normals, mesh_normals)
    assert normals.shape == points.shape and np.allclose(np.linalg.norm(normals, axis=1), 1.0, atol=1e-5)
    assert np.median(np.abs(cos)) > 0.95  # the same plane
    assert (cos > 0).mean() > 0.9  # turned the same way (a mug's inside and a spoon's bowl are where it errs)


def test_bad_clouds_are_refused():
    with pytest.raises(ValueError, match=r"\(N, 3\)"):
        outward_normals(np.zeros((5, 2)))
    with pytest.raises(ValueError, match="at least 3"):
        outward_normals(np.zeros((2, 3)))


def test_the_planner_gives_a_normals_afm_its_normals():
    planner = GraspPlanner(afm=NORMALS_AFM)
    assert planner.afm.cfg.normals
    result = planner.plan(mug_cloud(4096, 0), command="pick up the mug by its handle", num_grasps=2)
    assert result.success, result.message
    assert result.affordance.shape == (4096,) and 0.0 <= result.affordance.min() <= result.affordance.max() <= 1.0
    assert result.affordance.max() > 0.5 and len(result.grasps) == 2


def test_the_stage_timer_gives_a_normals_afm_its_normals():
    from afforddex_core.benchmark.timing import SENTENCE, StageTimer, TimingConfig
    from afforddex_core.model_files import load_model, shipped_dir
    from afforddex_core.text import get_text_encoder

    afm, encoder = load_model(NORMALS_AFM)[0], get_text_encoder("minilm")
    masked = encoder.encode(["use the object by its handle"])  # as a category-masked AFM reads SENTENCE
    timer = StageTimer(afm, load_model(shipped_dir() / "gfm.pt")[0], None, encoder.encode([SENTENCE]), masked)
    seen = []
    predict = afm.predict
    afm.predict = lambda points, text, *a, **k: seen.append(text) or predict(points, text, *a, **k)
    tiny = TimingConfig(points=1024, grasps=2, afm_steps=2, gfm_steps=2, iterations=2, repeats=1)
    stages = timer.stages(tiny, only_pipeline=True)
    assert set(stages) == {"afm", "gfm", "optimise"} and all(s > 0 for s in stages.values())
    assert seen and all(torch.equal(t, masked) for t in seen)  # the AFM is timed on its own sentence
