"""User meshes with per-face part labels: read, checked, usable by synthesis; bad files are named."""

from __future__ import annotations

import json

import numpy as np
import pytest
import torch

from afforddex_core.data.objects import ObjectError, sample_object
from afforddex_core.data.objects.user_mesh import load_user_object
from afforddex_core.data.synthesis.hold_test import HoldTester
from afforddex_core.hand.config import load_hand_config


def _write(tmp_path, mesh, face_parts, parts, category="mug", name="mine"):
    mesh.export(tmp_path / f"{name}.obj")
    (tmp_path / f"{name}.json").write_text(json.dumps({"category": category, "parts": parts,
                                                       "face_parts": list(map(int, face_parts))}))
    return tmp_path / f"{name}.obj"


@pytest.fixture
def mug():
    return sample_object("mug", 0, 0)


def test_a_labelled_mesh_reads_back_with_its_parts_and_distances(tmp_path, mug):
    lm = mug.labelled_mesh
    path = _write(tmp_path, lm.mesh, lm.face_part, list(mug.parts))
    obj = load_user_object(path)
    assert obj.name == "user_mine" and obj.parts == mug.parts
    assert np.array_equal(obj.labelled_mesh.face_part, lm.face_part)
    pts, _, _ = mug.surface(400, seed=1)
    assert float(obj.sdf(torch.tensor(pts, dtype=torch.float32)).abs().max()) < 2e-3
    lo, hi = mug.bounds
    q = torch.tensor(np.random.default_rng(0).uniform(lo - 0.02, hi + 0.02, (3000, 3)), dtype=torch.float32)
    exact = mug.sdf(q)  # the pieces' distance is exact outside the object
    outside = exact > 2e-3
    error = (obj.sdf(q) - exact)[outside].abs()
    assert float(torch.quantile(error, 0.95)) < 1.5e-3 and float(error.max()) < 4e-3
    HoldTester(load_hand_config("leap"), obj)  # MuJoCo takes its part hulls


def test_bad_meshes_are_named(tmp_path, mug):
    lm = mug.labelled_mesh
    parts = list(mug.parts)
    holed = lm.mesh.copy()
    holed.update_faces(np.arange(len(holed.faces)) != 0)
    cases = [
        (_write(tmp_path, holed, lm.face_part[1:], parts, name="holed"), "not watertight"),
        (_write(tmp_path, lm.mesh, np.r_[-1, lm.face_part[1:]], parts, name="unlabelled"), "1 faces have no part"),
        (_write(tmp_path, lm.mesh, lm.face_part[:10], parts, name="short"), "but 10 labels"),
        (_write(tmp_path, lm.mesh, lm.face_part, ["spout", "body", "rim"], name="odd"), "'spout'"),
        (_write(tmp_path, lm.mesh.copy().apply_scale(100), lm.face_part, parts, name="cm"), "in metres"),
    ]
    for path, message in cases:
        with pytest.raises(ObjectError, match=message):
            load_user_object(path)
    with pytest.raises(ObjectError, match="does not exist"):
        load_user_object(tmp_path / "nothing.obj")


def test_a_user_mesh_builds_into_the_release(tmp_path, mug):
    from afforddex_core.data.builder.plan import BuildPlan
    from afforddex_core.data.builder.runner import run_build
    from afforddex_core.data.synthesis.optimise import OptimiserConfig
    from afforddex_core.data.synthesis.synthesize import SynthesisConfig

    lm = mug.labelled_mesh
    path = _write(tmp_path, lm.mesh, lm.face_part, list(mug.parts))
    light = SynthesisConfig(groups_per_object=1, candidates_per_group=6, optimiser=OptimiserConfig(steps=30))
    summary = run_build(BuildPlan((), synthesis=light, user_meshes=(str(path),)), tmp_path / "out", workers=0,
                        report=lambda _: None)
    assert summary.objects_done == 1 and summary.objects_failed == 0
    record = json.loads((tmp_path / "out" / "objects" / "user_mine.json").read_text())
    assert record["object"]["mesh"] == str(path) and record["object"]["name"] == "user_mine"
