"""Scenes rebuilt from a release: placement, clouds and labels, affordance, determinism, resume, Datasets,
the contact sheet."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest
import torch
from PIL import Image

from afforddex_core.data.builder.contact_sheet import contact_sheet
from afforddex_core.data.builder.plan import BuildError, BuildPlan
from afforddex_core.data.builder.rebuild import object_from_record, rebuild
from afforddex_core.data.builder.runner import run_build
from afforddex_core.data.builder.store import ReleaseStore
from afforddex_core.data.datasets import AffordanceSamples, GraspSamples
from afforddex_core.data.objects import build_object
from afforddex_core.data.objects.pieces import PiecesSdf
from afforddex_core.data.scenes.make_scene import quarter_turns
from afforddex_core.data.scenes.placement import place
from afforddex_core.data.synthesis.hand_frames import grasp_frame
from afforddex_core.data.synthesis.optimise import OptimiserConfig
from afforddex_core.data.synthesis.synthesize import SynthesisConfig
from afforddex_core.hand.model import HandModel
from afforddex_core.intention.directions import WORLD_AXES

QUIET = {"report": lambda _: None}


@pytest.fixture(scope="module")
def release(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("release")
    light = SynthesisConfig(groups_per_object=2, candidates_per_group=8, optimiser=OptimiserConfig(steps=50))
    run_build(BuildPlan(("cylinder", "knife"), 1, synthesis=light), out, workers=0, **QUIET)
    return out


@pytest.fixture(scope="module")
def scenes(release, tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("scenes")
    summary = rebuild(release, out, scenes_per_object=2, workers=0, **QUIET)
    assert summary.scenes_made == 4 and summary.scenes_failed == 0
    return out


def _load(path: Path) -> dict:
    with np.load(path) as z:
        d = {k: z[k] for k in z.files}
    d["meta"] = json.loads(str(d["meta"]))
    return d


def test_scene_cloud_and_labels(scenes):
    knife = _load(scenes / "scenes" / "knife_000_s0.npz")
    assert knife["points"].shape == (4096, 3) and knife["normals"].shape == (4096, 3)
    assert set(np.unique(knife["object_label"])) == {0, 1}, "the knife lies on its cylindrical base"
    assert knife["points"][:, 2].min() > 0.0, "the table top is cut away"
    parts = knife["meta"]["parts"]
    on = knife["object_label"] == 0
    assert set(np.unique(knife["part_label"][on])) == set(range(len(parts)))
    assert np.all(knife["part_label"][~on] == -1)
    assert (scenes / "scenes" / "knife_000_s0.jpg").is_file()


def test_affordance_sits_on_the_group_part_and_is_in_0_1(scenes):
    for path in sorted((scenes / "scenes").glob("*.npz")):
        z = _load(path)
        aff = z["affordance"].astype(float)
        assert aff.shape == (len(z["meta"]["groups"]), 4096) and aff.min() >= 0 and aff.max() <= 1
        assert z["contact"].shape == (len(z["hand_pose"]), 4096)
        on = z["object_label"] == 0
        for g in range(len(aff)):
            mask = z["part_mask"][g]
            assert aff[g].max() > 0.5
            if (on & ~mask).sum() > 50:  # an object with another part: the map favours the group's part
                assert aff[g][mask].mean() > aff[g][on & ~mask].mean()


def test_kept_grasps_clear_the_support_and_come_from_the_labelled_direction(release, scenes):
    model = HandModel("leap")
    frame = grasp_frame(model.name)
    for path in sorted((scenes / "scenes").glob("*.npz")):
        z = _load(path)
        record = json.loads((release / "objects" / f"{z['meta']['object']}.json").read_text())["object"]
        obj = build_object(record["category"], record["index"], record["params"])
        support = place(obj, z["meta"]["quarter_turns"]).support
        pose = z["hand_pose"].astype(np.float64)
        hp = model.forward(torch.tensor(pose[:, :3, :3], dtype=torch.float32),
                           torch.tensor(pose[:, :3, 3], dtype=torch.float32), torch.tensor(z["joints"]))
        surface = model.surface_points(hp)[0]
        assert float(PiecesSdf(support)(surface).min()) > -1e-3
        for k, g in enumerate(z["grasp_group"]):
            direction = z["meta"]["groups"][g]["direction"]
            approach = pose[k, :3, :3] @ frame.approach
            assert np.degrees(np.arccos(approach @ -WORLD_AXES[direction])) < 50


def test_rebuild_is_deterministic_and_resumes(release, scenes, tmp_path):
    again = rebuild(release, tmp_path, scenes_per_object=2, workers=0, **QUIET)
    assert again.scenes_made == 4
    for path in sorted((scenes / "scenes").glob("*.npz")):
        a, b = _load(path), _load(tmp_path / "scenes" / path.name)
        assert a["meta"] == b["meta"]
        for key in a:
            if key != "meta":
                assert np.array_equal(a[key], b[key]), key
    resumed = rebuild(release, tmp_path, scenes_per_object=2, workers=0, **QUIET)
    assert resumed.scenes_made == 0 and resumed.scenes_skipped == 4
    assert len(json.loads((tmp_path / "index.json").read_text())) == 4


def test_an_objects_scenes_show_it_from_four_different_sides(release, tmp_path):
    record = ReleaseStore(release).read_objects()[0]["object"]
    cylinder = object_from_record(record)
    for index in range(4):
        turns = [quarter_turns(dataclasses.replace(cylinder, index=index), k) for k in range(4)]
        assert sorted(turns) == [0, 1, 2, 3]
        assert turns[1] == (turns[0] + 2) % 4, "the first two scenes: opposite sides"
    with pytest.raises(ValueError, match="4 scenes"):
        quarter_turns(cylinder, 4)
    with pytest.raises(BuildError, match="1 to 4"):
        rebuild(release, tmp_path, scenes_per_object=5, workers=0, **QUIET)
    assert not (tmp_path / "scenes").exists(), "refused before anything is written"


def test_datasets_give_model_ready_items(scenes):
    aff = AffordanceSamples(scenes)
    item = aff[0]
    assert item["points"].shape == (4096, 3) and item["affordance"].shape == (4096,)
    assert float(item["direction"].sum()) == 1.0 and item["text"].startswith(item["intention"].replace("handover", "hand over"))
    grasps = GraspSamples(scenes, object_points=1024)
    g = grasps[0]
    assert g["object_points"].shape == (1024, 3) and g["affordance"].shape == (1024,)
    assert g["joints"].shape == (16,) and torch.allclose(g["rotation"] @ g["rotation"].T, torch.eye(3), atol=1e-5)
    assert len(GraspSamples(scenes, objects={"knife_000"})) < len(grasps)
    with pytest.raises(FileNotFoundError, match="rebuild"):
        AffordanceSamples(scenes / "nowhere")


@pytest.mark.parametrize("text", ["[", '{"scene": "a"}', '[{"scene": "a"}]'])
def test_a_spoilt_scene_index_is_refused_with_its_path_by_training_and_eval(tmp_path, text):
    from afforddex_core.eval.model_eval import eval_scenes
    from afforddex_core.training.data import split_objects

    (tmp_path / "index.json").write_text(text)
    for read in (lambda: AffordanceSamples(tmp_path), lambda: split_objects(tmp_path, "open_set_a"),
                 lambda: eval_scenes(tmp_path, "open_set_a", "all", 1)):
        with pytest.raises(ValueError, match=f"{tmp_path / 'index.json'} is not .*data rebuild"):
            read()


def test_contact_sheet_is_drawn(scenes, tmp_path):
    out = contact_sheet(sorted((scenes / "scenes").glob("*.npz")), tmp_path / "sheet.png")
    pixels = np.asarray(Image.open(out).convert("L"), dtype=float)
    assert pixels.std() > 10, "the sheet is not blank"


def test_a_scene_whose_views_see_too_few_points_is_skipped_and_named_not_a_crash(release, tmp_path, monkeypatch):
    import afforddex_core.data.scenes.make_scene as make_scene

    def too_few(*_args, **_kwargs):
        raise ValueError("only 3991 points after voxel filtering; need 4096")

    monkeypatch.setattr(make_scene, "render_scene", too_few)
    summary = rebuild(release, tmp_path, scenes_per_object=2, workers=0, **QUIET)
    assert summary.scenes_made == 0 and summary.scenes_failed == 4
    failures = [json.loads(line) for line in (tmp_path / "failures.jsonl").read_text().splitlines()]
    assert len(failures) == 4 and all("3991 points" in f["reason"] for f in failures)
    again = rebuild(release, tmp_path, scenes_per_object=2, workers=0, **QUIET)  # resumed: not tried again
    assert again.scenes_failed == 0 and again.scenes_failed_before == 4
    assert len((tmp_path / "failures.jsonl").read_text().splitlines()) == 4  # no line written twice
    lines = (tmp_path / "failures.jsonl").read_text().splitlines()
    (tmp_path / "failures.jsonl").write_text("\n".join([*lines[:3], lines[3][:9]]) + "\n")  # cut while written
    retried = rebuild(release, tmp_path, scenes_per_object=2, workers=0, **QUIET)
    assert retried.scenes_failed_before == 3 and retried.scenes_failed == 1
