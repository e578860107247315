"""Training on the tiny dataset: AFM and GFM losses go down, checkpoints resume and load, DDP with two
gloo processes, the model card; the optimisation on real grasps; the planner on tiny-trained models."""

from __future__ import annotations

import csv
import dataclasses
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import torch
from cpu_share import cpu_threads

from afforddex_core.data.builder.plan import preset
from afforddex_core.data.builder.rebuild import rebuild
from afforddex_core.data.builder.runner import run_build
from afforddex_core.data.datasets import load_scene
from afforddex_core.grasp.optimize import OptimizeConfig, optimize_grasps
from afforddex_core.hand.config import load_hand_config
from afforddex_core.hand.model import HandModel
from afforddex_core.model_files import load_model
from afforddex_core.training.config import TrainConfig
from afforddex_core.training.loop import train

QUIET = {"report": lambda _: None}


@pytest.fixture(scope="module")
def tiny_release(tmp_path_factory) -> Path:
    """The tiny preset built (4 objects: cylinder, mug, bottle, knife)."""
    release = tmp_path_factory.mktemp("tiny_release")
    run_build(preset("tiny"), release, workers=0, **QUIET)
    return release


@pytest.fixture(scope="module")
def tiny(tiny_release, tmp_path_factory) -> Path:
    """The tiny preset rebuilt into scenes (4 objects, 8 scenes)."""
    release = tiny_release
    scenes = tmp_path_factory.mktemp("tiny_scenes")
    summary = rebuild(release, scenes, scenes_per_object=2, workers=0, **QUIET)
    assert summary.scenes_made == 8
    return scenes


def _losses(run: Path) -> list[float]:
    return [float(r["train_loss"]) for r in csv.DictReader((run / "metrics.csv").open())]


def test_afm_and_gfm_losses_go_down_and_checkpoints_load(tiny, tmp_path):
    torch.set_num_threads(cpu_threads())
    afm = TrainConfig(model="afm", data=str(tiny), out=str(tmp_path / "afm"), split="close_set", epochs=6, batch=8,
                      points=512, val_items=0)
    train(afm, log=lambda _: None)
    losses = _losses(tmp_path / "afm")
    assert len(losses) == 6 and np.mean(losses[-2:]) < np.mean(losses[:2]), losses
    gfm = TrainConfig(model="gfm", data=str(tiny), out=str(tmp_path / "gfm"), split="close_set", epochs=8, batch=16,
                      points=256)
    train(gfm, log=lambda _: None)
    losses = _losses(tmp_path / "gfm")
    assert np.mean(losses[-3:]) < np.mean(losses[:3]), losses
    for name in ("afm", "gfm"):
        model, meta = load_model(tmp_path / name / "model.pt")
        assert meta["kind"] == name and meta["data_hash"] and not model.training


def test_training_resumes_from_the_last_epoch(tiny, tmp_path):
    cfg = TrainConfig(model="afm", data=str(tiny), out=str(tmp_path / "run"), split="close_set", epochs=1, batch=8,
                      points=256, val_items=0, keep_epochs=True)
    train(cfg, log=lambda _: None)
    lines: list[str] = []
    train(dataclasses.replace(cfg, epochs=2), resume=True, log=lines.append)
    assert any("resuming afm at epoch 2/2" in line for line in lines)
    assert [int(r["epoch"]) for r in csv.DictReader((tmp_path / "run" / "metrics.csv").open())] == [1, 2]
    kept = [load_model(tmp_path / "run" / f"epoch_{e}.pt") for e in (1, 2)]  # keep_epochs: every epoch's weights
    assert [meta["epoch"] for _, meta in kept] == [1, 2] and "optimizer" not in kept[0][1]
    final = load_model(tmp_path / "run" / "model.pt")[0].state_dict()
    assert all(torch.equal(v, final[k]) for k, v in kept[1][0].state_dict().items())


def test_cli_trains_with_two_gloo_processes_and_writes_a_card(tiny, tmp_path):
    out = tmp_path / "ddp"
    cmd = [sys.executable, "-m", "afforddex_ros.cli", "train", "gfm", "--data", str(tiny), "--out", str(out),
           "--split", "close_set", "--epochs", "1", "--batch", "8", "--points", "256", "--nproc", "2", "--threads", "1",
           "--average-last", "0.5"]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=400)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-3000:]
    card = (out / "card.md").read_text()
    assert "Grasp Flow Matching" in card and "close_set" in card and "--nproc 2" in card
    assert "the mean over the last 0.5 of the steps" in card
    shipped, unaveraged = load_model(out / "model.pt")[1], load_model(out / "model_unaveraged.pt")[1]
    assert shipped["epoch"] == 1 and "train_loss" in shipped["metrics"]
    # the last step's file keeps the run's figures but any validation, which scored the mean
    assert unaveraged["metrics"] == {k: v for k, v in shipped["metrics"].items() if not k.startswith("val_")}


def test_bad_training_inputs_are_clear(tmp_path):
    with pytest.raises(FileNotFoundError, match="rebuild"):
        TrainConfig(model="afm", data=str(tmp_path), out=str(tmp_path / "x"))
    with pytest.raises(ValueError, match="model must be"):
        TrainConfig(model="xyz", data=str(tmp_path), out=str(tmp_path / "x"))


def test_optimisation_lowers_penetration_and_keeps_the_grasp(tiny):
    """Dataset grasps pushed 1 cm into their object: the optimisation must undo most of it, not wander off."""
    cfg = load_hand_config("leap_right")
    light, dense = HandModel(dataclasses.replace(cfg, surface_points=512)), HandModel(cfg)
    z = load_scene(str(tiny / "scenes" / "cylinder_000_s0.npz"))
    g = int(z["grasp_group"][0])
    rows = np.flatnonzero(z["grasp_group"] == g)[:4]
    pose = torch.from_numpy(z["hand_pose"][rows])
    pts = torch.from_numpy(z["points"])
    centre = pts.mean(0)
    towards = centre - pose[:, :3, 3]
    towards[:, 2] = 0.0
    start_t = pose[:, :3, 3] + 0.01 * towards / towards.norm(dim=-1, keepdim=True)
    q = torch.from_numpy(z["joints"][rows])
    out = optimize_grasps(light, pose[:, :3, :3], start_t, q, pts, torch.from_numpy(z["affordance"][g].astype(np.float32)),
                          OptimizeConfig(iterations=200))
    before = torch.relu(-dense.signed_distance(dense.forward(pose[:, :3, :3], start_t, q), pts)).amax(-1)
    after = torch.relu(-dense.signed_distance(dense.forward(out.rotation, out.translation, out.joints), pts)).amax(-1)
    assert after.mean() <= 0.7 * before.mean(), (before, after)
    assert (out.translation - start_t).norm(dim=-1).max() < 0.03



def test_the_table_term_lifts_the_hand_above_a_given_table_top(tiny):
    """A table top 1 cm above the hands' lowest collision sphere: with the term the optimisation lifts every
    hand clear of it (within 2 mm); without it (table_z None, the node's use_table false) they stay below."""
    light = HandModel(dataclasses.replace(load_hand_config("leap_right"), surface_points=512))
    z = load_scene(str(tiny / "scenes" / "cylinder_000_s0.npz"))
    g = int(z["grasp_group"][0])
    rows = np.flatnonzero(z["grasp_group"] == g)[:4]
    pose, q = torch.from_numpy(z["hand_pose"][rows]), torch.from_numpy(z["joints"][rows])
    pts, aff = torch.from_numpy(z["points"]), torch.from_numpy(z["affordance"][g].astype(np.float32))

    def lowest(r, t, joints) -> torch.Tensor:
        centres, _ = light.penetration_spheres(light.forward(r, t, joints))
        return (centres[..., 2] - light.sphere_radius).amin(-1)

    table = float(lowest(pose[:, :3, :3], pose[:, :3, 3], q).min()) + 0.01
    results = {}
    for table_z in (table, None):
        out = optimize_grasps(light, pose[:, :3, :3], pose[:, :3, 3], q, pts, aff,
                              OptimizeConfig(iterations=200, table_z=table_z))
        results[table_z] = lowest(out.rotation, out.translation, out.joints)
    assert bool((results[table] >= table + 0.003 - 0.002).all()), results
    assert float(results[None].min()) < table - 0.002, results


def test_the_evaluator_learns_to_tell_grasp_groups_apart_on_the_tiny_dataset(tiny, tmp_path):
    """Its contrastive loss goes down, batches hold every category, and the trained checkpoint loads."""
    torch.set_num_threads(cpu_threads())
    cfg = TrainConfig(model="evaluator", data=str(tiny), out=str(tmp_path / "ev"), split="close_set", epochs=6,
                      batch=16, points=256, val_items=32)
    train(cfg, log=lambda _: None)
    losses = _losses(tmp_path / "ev")
    assert np.mean(losses[-2:]) < np.mean(losses[:2]), losses
    model, meta = load_model(tmp_path / "ev" / "model.pt")
    assert meta["kind"] == "evaluator" and not model.training
    text = model.text_features(torch.randn(3, model.cfg.text_dim))
    assert torch.allclose(text.norm(dim=-1), torch.ones(3))


def test_the_support_segmenter_learns_the_tiny_knifes_shelf_and_loads(tiny, tmp_path):
    """Its cross-entropy goes down on the tiny dataset (the knife lies on the cylindrical base), its labels are the
    scenes' shelf points, and the checkpoint loads as a segmenter that gives a probability per point."""
    from afforddex_core.affordance.support import SupportSegmenter
    from afforddex_core.training.data import SupportItems, split_objects

    torch.set_num_threads(cpu_threads())
    train_objects = split_objects(tiny, "close_set")[0]
    items = SupportItems(tiny, train_objects, 256)
    shelf = [float(items[i]["support"].mean()) for i in range(len(items))]
    assert len(items) == 8 and max(shelf) > 0.2 and min(shelf) == 0.0  # the knife's scenes, and the others
    cfg = TrainConfig(model="support", data=str(tiny), out=str(tmp_path / "sup"), split="close_set", epochs=6,
                      batch=4, points=256, lr=1e-3, lr_min=1e-4)
    train(cfg, log=lambda _: None)
    losses = _losses(tmp_path / "sup")
    assert np.mean(losses[-2:]) < np.mean(losses[:2]), losses
    model, meta = load_model(tmp_path / "sup" / "model.pt")
    assert meta["kind"] == "support" and isinstance(model, SupportSegmenter) and not model.training
    z = load_scene(str(tiny / "scenes" / f"{items.items[0][0]}.npz"))
    p = model.probability(torch.from_numpy(z["points"])[None], torch.from_numpy(z["normals"])[None])
    assert p.shape == (1, len(z["points"])) and bool(((p >= 0) & (p <= 1)).all())


def test_support_scenes_show_objects_on_the_other_support_and_shelves_alone_and_train_the_segmenter(
        tiny_release, tiny, tmp_path):
    """`afforddex data support-scenes`: the table objects on the base and the knife on the table, each shelf alone,
    labelled; a second call makes nothing; a support run with them trains on its own objects' swapped scenes and every
    shelf scene, says so on its card, and refuses to resume with other support scenes."""
    from afforddex_core.data.builder.support_build import build_support_scenes
    from afforddex_core.training.cards import write_card
    from afforddex_core.training.data import SupportItems, split_objects

    torch.set_num_threads(cpu_threads())
    extra = tmp_path / "support_scenes"
    assert build_support_scenes(tiny_release, extra, shelves_per_kind=1, workers=0, **QUIET) == 7
    index = {s["scene"]: s for s in json.loads((extra / "index.json").read_text())}
    assert {s["support"] for s in index.values() if s["kind"] == "shelf"} == {"base", "penholder", "stand"}
    for name, s in index.items():
        z = load_scene(str(extra / "scenes" / f"{name}.npz"))
        on_support = float((z["object_label"] != 0).mean())
        assert len(z["points"]) == 4096 and z["normals"].shape == (4096, 3)
        if s["kind"] == "shelf":
            assert s["object"] is None and on_support == 1.0
        elif s["category"] == "knife":
            assert s["support"] == "table" and on_support == 0.0  # the table is cut away: all knife
        else:
            assert s["support"] == "base" and 0.05 < on_support < 0.95, (name, on_support)
    assert build_support_scenes(tiny_release, extra, shelves_per_kind=1, workers=0, **QUIET) == 7  # resumed
    train_objects = {"mug_000", "knife_000"}
    items = SupportItems(tiny, train_objects, 256, support_scenes=extra)
    named = sorted(item[0] for item in items.items if len(item) == 2)
    assert named == sorted(["swapped_knife_000", "swapped_mug_000", "shelf_base_00", "shelf_penholder_00",
                            "shelf_stand_00"])
    assert {float(items[i]["support"].mean()) for i in range(len(items)) if items.items[i][0] == "shelf_stand_00"} == {1.0}
    cfg = TrainConfig(model="support", data=str(tiny), out=str(tmp_path / "sup"), split="close_set", epochs=1,
                      batch=4, points=256, support_scenes=str(extra))
    train(cfg, log=lambda _: None)
    assert len(split_objects(tiny, "close_set")[0]) == 4
    card = write_card(tmp_path / "sup", "afforddex train support --support-scenes X").read_text()
    assert f"- support scenes: `{extra}`" in card
    other = tmp_path / "other_scenes"
    build_support_scenes(tiny_release, other, shelves_per_kind=2, workers=0, **QUIET)
    with pytest.raises(ValueError, match="other support scenes"):
        train(dataclasses.replace(cfg, epochs=2, support_scenes=str(other)), resume=True, log=lambda _: None)
    with pytest.raises(ValueError, match="option of the support segmenter"):
        dataclasses.replace(cfg, model="afm", support_scenes=str(extra))


def test_baseline_variants_train_load_and_sample(tiny, tmp_path):
    """The benchmark's baselines: maps of another kind (contact, part), DDPM, a training penetration loss."""
    from afforddex_core.training.cards import write_card
    from afforddex_core.training.data import AffordanceItems, GraspItems

    torch.set_num_threads(cpu_threads())
    objects = {s["object"] for s in json.loads((tiny / "index.json").read_text())}
    grasp_items = GraspItems(tiny, objects, 256, target="contact")
    name, k = grasp_items.items[0]
    z = load_scene(str(tiny / "scenes" / f"{name}.npz"))
    item = grasp_items[0]
    assert item["affordance"].shape == (256,) and float(item["affordance"].max()) <= 1.0
    part = AffordanceItems(tiny, objects, 128, target="part")[0]
    assert set(part["affordance"].unique().tolist()) <= {0.0, 1.0}
    assert z["contact"].shape[0] == len(z["grasp_group"])
    variants = {"ddpm": {"objective": "ddpm"}, "pen": {"penetration_loss": 10.0}, "contact": {"target": "contact"}}
    for name, extra in variants.items():
        cfg = TrainConfig(model="gfm", data=str(tiny), out=str(tmp_path / name), split="close_set", epochs=1,
                          batch=8, points=256, val_items=8, **extra)
        metrics = train(cfg, log=lambda _: None)
        model, meta = load_model(tmp_path / name / "model.pt")
        assert meta["train_config"]["objective"] == extra.get("objective", "flow")
        assert meta["train_config"]["penetration_loss"] == extra.get("penetration_loss", 0.0)
        assert np.isfinite(metrics["train_loss"])
        samplers = ("ddpm", "ddim") if name == "ddpm" else ("euler",)
        for sampler in samplers:
            x, _ = model.sample(torch.rand(1, 256, 3) * 0.1, torch.rand(1, 256), torch.randn(1, 384),
                                torch.zeros(1, 6), 2, 5, sampler=sampler)
            assert x.shape == (2, 25) and torch.isfinite(x).all()
    afm = TrainConfig(model="afm", data=str(tiny), out=str(tmp_path / "afm_part"), split="close_set", epochs=1,
                      batch=8, points=256, val_items=8, target="part", normals=True, mask_category=True,
                      augment=True)
    assert np.isfinite(train(afm, log=lambda _: None)["train_loss"])
    from afforddex_core.training.tasks import make_datasets

    objects = {s["object"] for s in json.loads((tiny / "index.json").read_text())}
    augmented, held = make_datasets(afm, objects, objects)
    assert augmented.augment is not None and held.augment is None  # validation clouds are never changed
    for items, moved in ((augmented, True), (held, False)):
        item = items[0]
        scene = torch.from_numpy(load_scene(str(tiny / "scenes" / f"{items.items[0][0]}.npz"))["points"])
        exact = "donot_use_mm_for_euclid_dist"
        off_cloud = torch.cdist(item["points"], scene, compute_mode=exact).min(dim=1).values.max()
        assert (off_cloud > 1e-3) if moved else (off_cloud < 1e-6)
        assert torch.allclose(item["normals"].norm(dim=1), torch.ones(256), atol=1e-4)
    part_afm = load_model(tmp_path / "afm_part" / "model.pt")[0]
    assert part_afm.cfg.normals and part_afm.cfg.mask_category
    assert part_afm.sentence_for("hold the mug from above", "mug") == "hold the object from above"
    card = write_card(tmp_path / "afm_part", "afforddex train afm").read_text()
    assert "part map instead of the affordance" in card and "the category named 'the object'" in card
    assert "turned and stretched" in card
    with pytest.raises(ValueError, match="GFM options"):
        TrainConfig(model="afm", data=str(tiny), out=str(tmp_path / "x"), objective="ddpm")
    with pytest.raises(ValueError, match="target must be"):
        TrainConfig(model="gfm", data=str(tiny), out=str(tmp_path / "x"), target="mask")
    with pytest.raises(ValueError, match="mask_category, augment, dropout, crop_fixtures and fixture_flags are AFM options"):
        TrainConfig(model="gfm", data=str(tiny), out=str(tmp_path / "x"), normals=True)


def test_afm_dropout_acts_in_training_only_and_a_run_keeps_it(tiny, tmp_path):
    from afforddex_core.affordance.afm import AffordanceFlow, AFMConfig
    from afforddex_core.training.cards import write_card

    torch.manual_seed(0)
    plain = AffordanceFlow(AFMConfig(text_dim=8))
    dropped = AffordanceFlow(AFMConfig(text_dim=8, dropout=0.3))
    assert plain.state_dict().keys() == dropped.state_dict().keys()  # older checkpoints load into either
    dropped.load_state_dict(plain.state_dict())
    points, text = torch.rand(2, 128, 3) * 0.1, torch.randn(2, 8)
    direction = torch.nn.functional.one_hot(torch.tensor([0, 3]), 6).float()
    args = (points, torch.full((2, 128), 0.5), text, direction)
    dropped.train()
    first = dropped.loss(*args, generator=torch.Generator().manual_seed(1))
    assert first != dropped.loss(*args, generator=torch.Generator().manual_seed(1))  # units dropped at random
    dropped.eval(), plain.eval()
    same = [m.sample(points, text, direction, steps=3, generator=torch.Generator().manual_seed(2))
            for m in (plain, dropped)]
    assert torch.equal(same[0], same[1])  # evaluation: the network without dropout
    for bad in ({"model": "gfm", "dropout": 0.1}, {"model": "afm", "dropout": 1.0}, {"model": "afm", "dropout": -0.1}):
        with pytest.raises(ValueError, match="dropout"):
            TrainConfig(data=str(tiny), out=str(tmp_path / "x"), **bad)
    cfg = TrainConfig(model="afm", data=str(tiny), out=str(tmp_path / "drop"), split="close_set", epochs=1, batch=8,
                      points=256, val_items=0, dropout=0.2)
    train(cfg, log=lambda _: None)
    model, meta = load_model(tmp_path / "drop" / "model.pt")
    assert model.cfg.dropout == 0.2 and meta["train_config"]["dropout"] == 0.2 and not model.training
    assert "trained with dropout 0.2" in write_card(tmp_path / "drop", "afforddex train afm").read_text()
    with pytest.raises(ValueError, match="--dropout 0.2"):  # a resume that would change the rate
        train(dataclasses.replace(cfg, epochs=2, dropout=0.0), resume=True, log=lambda _: None)


def test_validation_items_spread_over_the_whole_validation_set():
    from afforddex_core.training.tasks import Task

    idx = Task.validation_indices(None, 1000, 5)
    assert idx == [0, 250, 500, 749, 999]  # evenly from first to last: every object's items, not a few scenes'
    assert Task.validation_indices(None, 3, 256) == [0, 1, 2]
    assert Task.subset_indices(None, 1000, 5) == [0, 1, 2, 3, 4]  # --limit still takes the first items


def test_masked_training_items_never_name_their_category(tiny):
    from afforddex_core.training.data import AffordanceItems

    objects = {s["object"] for s in json.loads((tiny / "index.json").read_text())}
    plain, masked = AffordanceItems(tiny, objects, 64), AffordanceItems(tiny, objects, 64, masked=True)
    assert len(plain) == len(masked) > 0
    for i in range(0, len(plain), max(1, len(plain) // 20)):
        name = plain.items[i][0]
        category = load_scene(str(tiny / "scenes" / f"{name}.npz"))["meta"]["category"]
        a, b = plain[i]["text"], masked[i]["text"]
        assert f"the {category}" in a and f"the {category}" not in b and "the object" in b
        assert b == a.replace(f"the {category}", "the object")
        assert torch.equal(plain[i]["affordance"], masked[i]["affordance"])
    cats = {load_scene(str(tiny / "scenes" / f"{s['scene']}.npz"))["meta"]["category"] for s in plain.scenes}
    assert not any(f"the {c}" in s for s in masked.sentences() for c in cats)


def test_tune_afm_scores_settings_on_real_scenes_and_calibrate_afm_applies_the_best(tiny, tmp_path):
    from test_afm_ensemble import SMALL, _save
    from typer.testing import CliRunner

    from afforddex_core.affordance.afm import AffordanceFlow
    from afforddex_ros.cli import app

    torch.manual_seed(0)
    src = _save(AffordanceFlow(dataclasses.replace(SMALL, text_dim=384)), tmp_path / "afm.pt", 0)
    run = CliRunner().invoke(app, ["tune-afm", str(src), "--data", str(tiny), "--objects", "all", "--temperatures", "0,0.5", "--levels", "0.4,0.6", "--neighbours", "0,8",
                                   "--out", str(tmp_path / "t.json")])
    assert run.exit_code == 0, run.output
    result = json.loads((tmp_path / "t.json").read_text())
    rows = result["rows"]
    assert result["scenes"] > 0 and result["maps"] >= result["scenes"]
    assert len(rows) == 2 * (3 + 1) * 2  # temperatures x (levels with the AFM's own 0.5, and Otsu's) x neighbours
    otsu = [r for r in rows if r["otsu"]]
    assert len(otsu) == 4 and all(r["level"] == 0.5 for r in otsu)  # a constant map's level: the AFM's own
    assert rows == sorted(rows, key=lambda r: -r["point_iou"]) and result["best"] == rows[0]
    assert all(0.0 <= r["point_iou"] <= 1.0 for r in rows)
    own = result["own_settings"]
    assert (own["temperature"], own["neighbours"], own["level"]) == (0.5, 0, 0.5)
    run = CliRunner().invoke(app, ["calibrate-afm", str(src), "--from-tuning", str(tmp_path / "t.json"), "--out",
                                   str(tmp_path / "c.pt")])
    assert run.exit_code == 0, run.output
    cfg = load_model(tmp_path / "c.pt")[0].cfg
    best = result["best"]
    assert (cfg.temperature, cfg.smoothing_neighbours, cfg.calibration_level, cfg.otsu_level) == (
        best["temperature"], best["neighbours"], best["level"], best["otsu"])
    assert result["mean_map"] is False and cfg.mean_map is False
    run = CliRunner().invoke(app, ["tune-afm", str(src), "--data", str(tiny), "--objects", "all", "--temperatures", "1",
                                   "--levels", "0.4", "--neighbours", "0", "--mean-map", "--no-otsu", "--out",
                                   str(tmp_path / "m.json")])
    assert run.exit_code == 0 and "one-step mean maps" in run.output, run.output
    mean = json.loads((tmp_path / "m.json").read_text())
    assert not any(r["otsu"] for r in mean["rows"]) and len(mean["rows"]) == 2 * 2  # temperature 1 and the own 0.5, levels 0.4 and 0.5
    assert mean["mean_map"] is True and mean["rows"] != result["rows"]
    bad = CliRunner().invoke(app, ["tune-afm", str(src), "--data", str(tiny), "--levels", "1.2"])
    assert bad.exit_code == 2 and "levels must lie in (0, 1)" in bad.output


def test_the_tail_mean_of_the_weights_ships_and_resumes(tiny, tmp_path):
    cfg = TrainConfig(model="afm", data=str(tiny), out=str(tmp_path / "avg"), split="close_set", epochs=1, batch=8,
                      points=256, val_items=0, average_last=0.5)
    train(cfg, log=lambda _: None)
    steps = int(next(csv.DictReader((tmp_path / "avg" / "metrics.csv").open()))["step"])
    lines: list[str] = []
    train(dataclasses.replace(cfg, epochs=2), resume=True, log=lines.append)  # the schedule grew: a new mean
    assert any("weight mean starts again" in line for line in lines), lines
    rows = list(csv.DictReader((tmp_path / "avg" / "metrics.csv").open()))
    assert int(rows[-1]["averaged_steps"]) == steps  # the last half of 2 x steps
    mean, meta = load_model(tmp_path / "avg" / "model.pt")
    last, _ = load_model(tmp_path / "avg" / "model_unaveraged.pt")
    assert meta["train_config"]["average_last"] == 0.5
    differ = [k for k, v in mean.state_dict().items() if not torch.equal(v, last.state_dict()[k])]
    assert differ, "the shipped weights should be the mean, not the last step's"
    with pytest.raises(ValueError, match="average-last"):  # a run resumed without its own setting
        train(dataclasses.replace(cfg, epochs=3, average_last=0.0), resume=True, log=lambda _: None)


def test_afm_items_can_take_the_normals_the_planner_estimates_and_a_run_keeps_its_choice(tiny, tmp_path):
    from afforddex_core.geometry.normals import outward_normals
    from afforddex_core.training.data import AffordanceItems

    objects = {s["object"] for s in json.loads((tiny / "index.json").read_text())}
    mesh = AffordanceItems(tiny, objects, 64)
    estimated = AffordanceItems(tiny, objects, 64, estimated_normals=True)
    for i in range(0, len(mesh), max(1, len(mesh) // 5)):
        a, b = mesh[i], estimated[i]
        assert torch.equal(a["points"], b["points"]) and torch.equal(a["affordance"], b["affordance"])
        z = load_scene(str(tiny / "scenes" / f"{mesh.items[i][0]}.npz"))
        whole = outward_normals(z["points"])  # the estimate on the scene's whole cloud, then the item's subset
        at = {tuple(p): k for k, p in enumerate(z["points"].tolist())}
        pick = [at[tuple(p)] for p in a["points"].tolist()]
        assert np.allclose(b["normals"].numpy(), whole[pick], atol=1e-6)
        assert torch.equal(a["normals"], torch.from_numpy(z["normals"][pick]))  # the default: mesh normals
    assert not torch.equal(mesh[0]["normals"], estimated[0]["normals"])
    with pytest.raises(ValueError, match="normals"):  # only an AFM with normals can train on estimated ones
        TrainConfig(model="afm", data=str(tiny), out=str(tmp_path / "x"), estimated_normals=True)
    cfg = TrainConfig(model="afm", data=str(tiny), out=str(tmp_path / "est"), split="close_set", epochs=1, batch=8,
                      points=256, val_items=0, normals=True, estimated_normals=True)
    train(cfg, log=lambda _: None)
    _, meta = load_model(tmp_path / "est" / "model.pt")
    assert meta["train_config"]["estimated_normals"] is True
    with pytest.raises(ValueError, match="estimated-normals"):  # a resume that would switch the normals' kind
        train(dataclasses.replace(cfg, epochs=2, estimated_normals=False), resume=True, log=lambda _: None)


def test_afm_items_of_a_crop_run_hold_no_known_fixture_point_and_a_run_keeps_its_choice(tiny, tmp_path):
    from afforddex_core.affordance.fixtures import FixtureGate
    from afforddex_core.geometry.normals import outward_normals
    from afforddex_core.training.data import AffordanceItems, target_map

    objects = {s["object"] for s in json.loads((tiny / "index.json").read_text())}
    whole = AffordanceItems(tiny, objects, 64)
    cropped = AffordanceItems(tiny, objects, 64, crop_fixtures=True)
    assert len(whole) == len(cropped)
    gated_scenes = 0
    for i in range(len(cropped)):
        name, g, _ = cropped.items[i]
        z = load_scene(str(tiny / "scenes" / f"{name}.npz"))
        gated = FixtureGate().cloud_mask(z["points"], outward_normals(z["points"]))
        gated_scenes += bool(gated.any())
        item = cropped[i]
        at = {tuple(p): k for k, p in enumerate(z["points"].tolist())}
        pick = np.array([at[tuple(p)] for p in item["points"].tolist()])
        assert not gated[pick].any()  # every point drawn is off the fixtures
        assert torch.equal(item["affordance"], torch.from_numpy(target_map(z, "affordance", g, None)[pick]))
    assert gated_scenes > 0, "the tiny knife stands on a fixture: some scene should show it"
    with pytest.raises(ValueError, match="AFM options"):
        TrainConfig(model="gfm", data=str(tiny), out=str(tmp_path / "x"), crop_fixtures=True)
    cfg = TrainConfig(model="afm", data=str(tiny), out=str(tmp_path / "crop"), split="close_set", epochs=1, batch=8,
                      points=256, val_items=0, crop_fixtures=True)
    train(cfg, log=lambda _: None)
    afm, meta = load_model(tmp_path / "crop" / "model.pt")
    assert meta["train_config"]["crop_fixtures"] is True and afm.cfg.crop_fixtures
    with pytest.raises(ValueError, match="crop-fixtures"):  # a resume that would switch what the AFM reads
        train(dataclasses.replace(cfg, epochs=2, crop_fixtures=False), resume=True, log=lambda _: None)


def test_afm_items_of_a_flag_run_carry_the_gate_flag_and_the_model_reads_it_at_inference(tiny, tmp_path):
    from afforddex_core.affordance.fixtures import FixtureGate
    from afforddex_core.geometry.normals import outward_normals
    from afforddex_core.training.data import AffordanceItems

    objects = {s["object"] for s in json.loads((tiny / "index.json").read_text())}
    plain = AffordanceItems(tiny, objects, 64)
    flagged = AffordanceItems(tiny, objects, 64, fixture_flags=True)
    flagged_points = 0
    for i in range(len(flagged)):
        name, _, _ = flagged.items[i]
        z = load_scene(str(tiny / "scenes" / f"{name}.npz"))
        gated = FixtureGate().cloud_mask(z["points"], outward_normals(z["points"]))
        a, b = plain[i], flagged[i]
        assert torch.equal(a["points"], b["points"]) and b["normals"].shape == (64, 4)
        assert torch.equal(b["normals"][:, :3], a["normals"])  # the mesh normals, then the flag
        at = {tuple(p): k for k, p in enumerate(z["points"].tolist())}
        pick = np.array([at[tuple(p)] for p in b["points"].tolist()])
        assert torch.equal(b["normals"][:, 3], torch.from_numpy(gated[pick].astype(np.float32)))
        flagged_points += int(b["normals"][:, 3].sum())
    assert flagged_points > 0, "the tiny knife stands on a fixture: some items should flag its points"
    with pytest.raises(ValueError, match="normals"):  # the flag follows the normals
        TrainConfig(model="afm", data=str(tiny), out=str(tmp_path / "x"), fixture_flags=True)
    with pytest.raises(ValueError, match="do not go together"):
        TrainConfig(model="afm", data=str(tiny), out=str(tmp_path / "x"), normals=True, fixture_flags=True,
                    crop_fixtures=True)
    cfg = TrainConfig(model="afm", data=str(tiny), out=str(tmp_path / "flags"), split="close_set", epochs=1, batch=8,
                      points=256, val_items=8, normals=True, fixture_flags=True)
    train(cfg, log=lambda _: None)
    afm, meta = load_model(tmp_path / "flags" / "model.pt")
    assert meta["train_config"]["fixture_flags"] is True and afm.cfg.fixture_flags
    from afforddex_core.training.cards import write_card

    card = write_card(tmp_path / "flags", "afforddex train afm --normals --fixture-flags").read_text()
    assert "gate's flag as a point feature" in card
    from typer.testing import CliRunner

    from afforddex_ros.cli import app

    cli = CliRunner()
    for fixtures, line in (("none", "not set to 0 on them"), ("all", "the map is 0 on the known fixtures")):
        out = tmp_path / f"calibrated_{fixtures}.pt"
        done = cli.invoke(app, ["calibrate-afm", str(tmp_path / "flags" / "model.pt"), "--fixtures", fixtures,
                                "--out", str(out)])
        assert done.exit_code == 0, done.output
        assert line in out.with_suffix(".md").read_text()
    z = load_scene(str(tiny / "scenes" / f"{flagged.items[0][0]}.npz"))
    pts = torch.from_numpy(z["points"])[None]
    features = afm.cloud_normals(pts)  # estimated normals and the default gate's flag
    assert features.shape == (1, len(z["points"]), 4)
    assert torch.equal(features[0, :, 3].bool(), FixtureGate().support_mask(pts, features[..., :3])[0])
    text, direction = torch.zeros(1, afm.cfg.text_dim), torch.zeros(1, 6)
    gen = torch.Generator().manual_seed(0)
    out = afm.predict(pts, text, direction, 2, gen, normals=features)
    assert out.shape == pts.shape[:2] and torch.isfinite(out).all()
    with pytest.raises(ValueError, match="fixture flag"):  # three channels are not what it reads
        afm.predict(pts, text, direction, 2, gen, normals=features[..., :3])
    with pytest.raises(ValueError, match="fixture-flags"):  # a resume that would switch what the AFM reads
        train(dataclasses.replace(cfg, epochs=2, fixture_flags=False), resume=True, log=lambda _: None)
