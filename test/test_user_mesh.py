"""User meshes with per-face part labels: read, checked, usable by synthesis; bad files are named."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
import torch
import trimesh

from afforddex_core.data.objects import ObjectError, sample_object
from afforddex_core.data.objects.user_mesh import load_user_object
from afforddex_core.data.semantics import semantics_of
from afforddex_core.data.synthesis.groups import groups_for
from afforddex_core.data.synthesis.hold_test import HoldTester
from afforddex_core.hand.config import load_hand_config


def _write(tmp_path, mesh, face_parts, parts, category="mug", name="mine", **labels):
    mesh.export(tmp_path / f"{name}.obj")
    (tmp_path / f"{name}.json").write_text(json.dumps({"category": category, "parts": parts,
                                                       "face_parts": list(map(int, face_parts)), **labels}))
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


BRICK = {"use": [], "hold": ["body"], "lift": ["body"], "handover": ["body"]}


def test_a_new_category_brings_its_intentions_and_gets_groups_from_them(tmp_path):
    box = trimesh.creation.box((0.05, 0.08, 0.12))
    obj = load_user_object(_write(tmp_path, box, [0] * len(box.faces), ["body"], "brick", intentions=BRICK))
    groups = groups_for(semantics_of(obj))
    assert {g.part for g in groups} == {"body"} and all(g.intentions == ("hold", "lift", "handover") for g in groups)
    cases = [({}, "'brick' is a new category, so say which parts each intention"),
             ({"intentions": {**BRICK, "throw": ["body"]}}, "unknown intentions \\['throw'\\]"),
             ({"intentions": {**BRICK, "hold": ["lid"]}}, "names parts it does not have: \\['lid'\\]"),
             ({"intentions": dict.fromkeys(BRICK, [])}, "no part of brick is meaningful")]
    for labels, message in cases:
        with pytest.raises(ObjectError, match=message):
            load_user_object(_write(tmp_path, box, [0] * len(box.faces), ["body"], "brick", name="bad", **labels))
    mug = sample_object("mug", 0, 0)
    with pytest.raises(ObjectError, match="known category, whose intentions come from the semantic table"):
        load_user_object(_write(tmp_path, mug.labelled_mesh.mesh, mug.labelled_mesh.face_part, list(mug.parts),
                                intentions=BRICK))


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


def test_a_release_of_only_the_users_objects_of_a_new_category(tmp_path):
    """`data build --meshes DIR --categories none`: the user's objects alone, a new category with its intentions; then
    `data rebuild` and `train afm` on them."""
    box = trimesh.creation.box((0.05, 0.08, 0.12))
    meshes = tmp_path / "meshes"
    meshes.mkdir()
    _write(meshes, box, [0] * len(box.faces), ["body"], "brick", name="brick", intentions=BRICK)
    cli = [sys.executable, "-m", "afforddex_ros.cli", "data", "build", "--categories", "none"]
    refused = subprocess.run([*cli, "--out", str(tmp_path / "empty")], capture_output=True, text=True, timeout=120)
    assert refused.returncode == 2 and "no categories or meshes" in refused.stderr, refused.stderr
    done = subprocess.run([*cli, "--meshes", str(meshes), "--out", str(tmp_path / "out")], capture_output=True,
                          text=True, timeout=600)
    assert done.returncode == 0 and "1 objects made" in done.stdout, done.stdout + done.stderr
    record = json.loads((tmp_path / "out" / "objects" / "user_brick.json").read_text())
    assert record["grasps"] and all(set(g["intentions"]) <= {"hold", "lift", "handover"} for g in record["grasps"])
    # and on to training, as a user would (the split named user objects by `<category>_<NNN>` before: a ValueError)
    rebuilt = subprocess.run([sys.executable, "-m", "afforddex_ros.cli", "data", "rebuild", str(tmp_path / "out"),
                              "--out", str(tmp_path / "scenes")], capture_output=True, text=True, timeout=300)
    assert rebuilt.returncode == 0, rebuilt.stdout + rebuilt.stderr
    trained = subprocess.run([sys.executable, "-m", "afforddex_ros.cli", "train", "afm", "--data", str(tmp_path / "scenes"),
                              "--out", str(tmp_path / "afm"), "--epochs", "1", "--threads", "1"], capture_output=True,
                             text=True, timeout=300)
    assert trained.returncode == 0 and (tmp_path / "afm" / "model.pt").is_file(), trained.stdout + trained.stderr
