"""The known-fixture gate (affordance/fixtures/): the dataset's base, pen holder and stand are found by their shapes
in rendered scene clouds, objects on the table are left alone, and an AFM file set to it (`calibrate-afm
--fixtures all`) zeroes every map there."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from test_afm_ensemble import _constant_flow, _save

from afforddex_core.affordance.fixtures import FixtureConfig, FixtureGate
from afforddex_core.data.objects.catalog import sample_object
from afforddex_core.data.scenes.cloud import SHELF, render_scene
from afforddex_core.data.scenes.placement import place
from afforddex_core.geometry.normals import outward_normals
from afforddex_core.model_files import load_model
from afforddex_core.training.calibrated_file import InferenceSettings, write_calibrated


def _scene(category: str, index: int = 3) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(points, estimated normals, shelf labels) of a catalogue object's rendered scene on its own support."""
    obj = sample_object(category, index, 0)
    placement = place(obj, 0)
    cloud = render_scene(obj, placement.scene_from_object, placement.support, 0)
    return cloud.points, outward_normals(cloud.points), cloud.object_label == SHELF


@pytest.mark.parametrize("category", ["hammer", "knife", "pen", "headphones"])
def test_a_fixture_under_an_object_is_found_and_the_object_kept(category):
    points, normals, shelf = _scene(category)
    mask = FixtureGate().cloud_mask(points, normals)
    assert shelf.sum() > 500
    assert (mask & shelf).sum() > 0.8 * shelf.sum()
    assert (mask & ~shelf).sum() < 0.02 * (~shelf).sum()


@pytest.mark.parametrize("category", ["bottle", "mug", "cylinder", "cup"])
def test_no_point_of_an_object_standing_on_the_table_is_gated(category):
    points, normals, shelf = _scene(category)
    assert not shelf.any()
    assert not FixtureGate().cloud_mask(points, normals).any()


def _cylinder(radius: float, top: float, n: int = 3000, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Points and outward normals of a vertical cylinder's side from the table cut (4 mm) to `top`, at the origin."""
    rng = np.random.default_rng(seed)
    a, z = rng.uniform(0, 2 * np.pi, n), rng.uniform(0.004, top, n)
    normals = np.stack([np.cos(a), np.sin(a), np.zeros(n)], axis=1)
    return np.stack([radius * np.cos(a), radius * np.sin(a), z], axis=1), normals


def _slab(top: float, n: int = 1500, seed: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """The upper face of a flat 16 x 4 cm object lying across the top of the cylinder."""
    rng = np.random.default_rng(seed)
    xy = rng.uniform([-0.08, -0.02], [0.08, 0.02], (n, 2))
    return np.column_stack([xy, np.full(n, top + 0.01)]), np.tile([0.0, 0.0, 1.0], (n, 1))


def test_a_cylinder_of_the_base_radius_is_a_base_only_where_it_ends_under_an_object():
    gate = FixtureGate()
    side, side_n = _cylinder(0.03, 0.10)
    slab, slab_n = _slab(0.10)
    carried = gate.cloud_mask(np.concatenate([side, slab]), np.concatenate([side_n, slab_n]))
    assert carried[: len(side)].mean() > 0.95 and not carried[len(side):].any()
    bottle, bottle_n = _cylinder(0.03, 0.20)  # the same side going on above the base's height: a bottle
    assert not gate.cloud_mask(bottle, bottle_n).any()
    alone, alone_n = _cylinder(0.03, 0.10)  # nothing on it: a solid cylinder is an object
    assert not gate.cloud_mask(alone, alone_n).any()


def test_calibrate_afm_sets_the_gate_and_every_predict_is_zero_on_the_fixture(tmp_path):
    afm_path = _save(_constant_flow(0.8), tmp_path / "afm.pt", 0)
    state = write_calibrated(afm_path, InferenceSettings(fixtures="all"), tmp_path / "gated.pt")
    assert state["calibration"]["fixtures"] and FixtureConfig.from_dict(state["fixtures"]) == FixtureConfig()
    afm, _ = load_model(tmp_path / "gated.pt")
    assert isinstance(afm.support, FixtureGate) and "known fixtures" in afm.support.words()
    points, normals, shelf = _scene("hammer")
    pts, nrm = torch.from_numpy(points)[None], torch.from_numpy(normals)[None]
    got = afm.predict(pts, torch.randn(1, 8), torch.eye(6)[None, 0], temperature=0.0, normals=nrm)[0]
    mask = afm.support.support_mask(pts, nrm)[0]
    assert bool((mask & torch.from_numpy(shelf)).sum() > 0.8 * shelf.sum())
    assert torch.all(got[mask] == 0.0) and torch.allclose(got[~mask], torch.full_like(got[~mask], 0.8), atol=1e-3)
    again = write_calibrated(tmp_path / "gated.pt", InferenceSettings(level=0.4), tmp_path / "again.pt")
    assert "fixtures" in again  # kept when calibrated again
    off = write_calibrated(tmp_path / "gated.pt", InferenceSettings(fixtures="none"), tmp_path / "off.pt")
    assert "fixtures" not in off and load_model(tmp_path / "off.pt")[0].support is None


def test_one_gate_at_a_time_and_unknown_fixture_settings_are_refused(tmp_path):
    from test_support_gate import SMALL_SUPPORT, _save_support

    from afforddex_core.affordance.support import SupportSegmenter

    afm_path = _save(_constant_flow(0.5), tmp_path / "afm.pt", 0)
    _save_support(SupportSegmenter(SMALL_SUPPORT).eval(), tmp_path / "support.pt")
    with pytest.raises(ValueError, match="not both"):
        write_calibrated(afm_path, InferenceSettings(support=str(tmp_path / "support.pt"), fixtures="all"),
                         tmp_path / "out.pt")
    with pytest.raises(ValueError, match="does not know"):
        FixtureConfig.from_dict({**FixtureConfig().to_dict(), "shelf": {}})
    with pytest.raises(ValueError, match="does not know"):
        FixtureConfig.from_dict({**FixtureConfig().to_dict(), "base": {"radius": 0.03, "colour": "red"}})


def test_a_cell_chooses_its_fixtures_by_name():
    points, normals, shelf = _scene("headphones")
    assert FixtureGate(FixtureConfig.of_shapes("stand")).cloud_mask(points, normals).any()
    assert not FixtureGate(FixtureConfig.of_shapes("base,holder")).cloud_mask(points, normals).any()
    assert FixtureConfig.of_shapes("all") == FixtureConfig() and not FixtureConfig.of_shapes("none").fixtures()
    with pytest.raises(ValueError, match="unknown fixture shelf"):
        FixtureConfig.of_shapes("base,shelf")


def test_the_shipped_planner_gates_the_base_and_says_so_on_its_own_table_height():
    from afforddex_core.planner import GraspPlanner

    planner = GraspPlanner()
    assert isinstance(planner.afm.support, FixtureGate)  # the shipped AFM carries the gate
    points, _, shelf = _scene("hammer")
    result = planner.plan(points, command="hold the hammer by its handle", num_grasps=2)
    assert any("cylindrical base" in n for n in result.limitations)
    assert np.array_equal(result.points, points)  # a 4096-point cloud is taken whole
    assert (result.affordance[shelf] == 0.0).mean() > 0.8 and result.affordance[~shelf].max() > 0.5
    mug, _, _ = _scene("mug")
    assert not any("fixture" in n for n in planner.plan(mug, command="use the mug", num_grasps=2).limitations)
    raised = points + np.array([0.0, 0.0, 0.7], dtype=np.float32)  # a table top at z = 0.7 of the cloud's frame
    assert not planner.fixture_notes(raised, None)
    planner.afm.support = planner.afm.support.on_table(0.7)
    assert any("cylindrical base" in n for n in planner.fixture_notes(raised, None))


def test_the_gate_stands_on_the_cell_table_with_the_table_term_off():
    import dataclasses

    from afforddex_core.planner import GraspPlanner, PlannerConfig

    no_term = dataclasses.replace(PlannerConfig().optimize, table_z=None)
    assert GraspPlanner(config=PlannerConfig(optimize=no_term)).afm.support.table_z == 0.0
    cell = GraspPlanner(config=PlannerConfig(table_top_z=0.7, optimize=no_term))
    assert cell.afm.support.table_z == 0.7
    points, _, _ = _scene("hammer")
    assert any("cylindrical base" in n for n in cell.fixture_notes(points + np.float32([0, 0, 0.7]), None))
    termed = dataclasses.replace(no_term, table_z=0.3)  # without table_top_z: the optimisation's table
    assert GraspPlanner(config=PlannerConfig(optimize=termed)).afm.support.table_z == 0.3


def test_a_flag_afm_flags_every_known_shape_on_the_cell_table_whatever_its_map_gate(tmp_path):
    import dataclasses

    from test_afm_ensemble import SMALL

    from afforddex_core.planner import GraspPlanner, PlannerConfig

    flags_file = _save(_constant_flow(0.5, dataclasses.replace(SMALL, normals=True, fixture_flags=True)),
                       tmp_path / "flags.pt", 0)
    points, _, _ = _scene("hammer")
    raised = torch.from_numpy(points + np.float32([0, 0, 0.7]))[None]  # the cell's table top at z = 0.7
    for fixtures in ("none", "holder"):  # the cell's map gate does not choose what the AFM reads
        planner = GraspPlanner(afm=flags_file, config=PlannerConfig(table_top_z=0.7, fixtures=fixtures))
        features = planner.afm.cloud_normals(raised)
        base = FixtureGate().on_table(0.7).support_mask(raised, features[..., :3])[0]
        assert base.sum() > 500 and torch.equal(features[0, :, 3].bool(), base)
    on_floor = GraspPlanner(afm=flags_file, config=PlannerConfig(table_top_z=0.0, fixtures="none"))
    assert not on_floor.afm.cloud_normals(raised)[0, :, 3].any()  # a table at 0 finds no base 0.7 m up


def test_setting_only_the_gate_keeps_where_the_weights_and_settings_came_from(tmp_path):
    afm_path = _save(_constant_flow(0.5), tmp_path / "afm.pt", 0)
    tuned = write_calibrated(afm_path, InferenceSettings(level=0.4, chosen_on="three folds"), tmp_path / "tuned.pt")
    gated = write_calibrated(tmp_path / "tuned.pt", InferenceSettings(fixtures="all"), tmp_path / "gated.pt")
    assert tuned["calibration"]["source"] == gated["calibration"]["source"] == str(afm_path)
    assert gated["calibration"]["chosen_on"] == "three folds" and gated["calibration"]["level"] == 0.4
    retuned = write_calibrated(tmp_path / "gated.pt", InferenceSettings(level=0.3), tmp_path / "retuned.pt")
    assert retuned["calibration"]["chosen_on"] == "" and "fixtures" in retuned


def test_a_cell_sets_its_fixtures_in_the_planner_and_plan_names_them(tmp_path):
    import subprocess
    import sys

    from afforddex_core.planner import GraspPlanner, PlannerConfig

    points, _, _ = _scene("headphones")
    no_stand = GraspPlanner(config=PlannerConfig(fixtures="base,holder"))
    assert not no_stand.fixture_notes(points, None)
    assert GraspPlanner(config=PlannerConfig(fixtures="none")).afm.support is None
    with pytest.raises(ValueError, match="unknown fixture"):
        GraspPlanner(config=PlannerConfig(fixtures="shelf"))
    np.save(tmp_path / "headphones.npy", points)
    cli = [sys.executable, "-m", "afforddex_ros.cli", "plan", "--cloud", str(tmp_path / "headphones.npy"),
           "--command", "lift the headphones by the headband", "--grasps", "2", "--iterations", "20",
           "--png", str(tmp_path / "plan.png")]
    shown = subprocess.run(cli, capture_output=True, text=True, timeout=300)
    assert shown.returncode == 0, shown.stderr[-2000:]
    assert "looks like a headphone stand" in shown.stdout
    hidden = subprocess.run(cli + ["--fixtures", "none"], capture_output=True, text=True, timeout=300)
    assert hidden.returncode == 0 and "headphone stand" not in hidden.stdout


def test_a_cloud_with_points_far_away_still_shows_its_base():
    """Stray points tens of metres off (a fused cloud's outliers) neither hide the base nor make the vote grid
    as large as the cloud: the grid is sparse."""
    points, normals, shelf = _scene("hammer")
    rng = np.random.default_rng(0)
    stray = np.column_stack([rng.uniform(-20, 20, (200, 2)), rng.uniform(0.01, 0.09, 200)]).astype(np.float32)
    stray_normals = np.tile(np.array([1.0, 0.0, 0.0], np.float32), (200, 1))
    mask = FixtureGate().cloud_mask(np.concatenate([points, stray]), np.concatenate([normals, stray_normals]))
    assert (mask[: len(points)] & shelf).sum() > 0.8 * shelf.sum() and not mask[len(points):].any()


def test_an_afm_trained_on_cropped_clouds_reads_only_the_points_its_gate_keeps():
    from dataclasses import replace

    from test_afm_ensemble import SMALL

    from afforddex_core.affordance.afm import AffordanceFlow

    torch.manual_seed(0)
    cropped = AffordanceFlow(replace(SMALL, crop_fixtures=True, smoothing_neighbours=8, calibration_level=0.4)).eval()
    whole = AffordanceFlow(replace(cropped.cfg, crop_fixtures=False)).eval()
    whole.load_state_dict(cropped.state_dict())
    points, normals, _ = _scene("hammer")
    pts, nrm = torch.from_numpy(points)[None], torch.from_numpy(normals)[None]
    text, direction = torch.randn(1, 8), torch.eye(6)[None, 0]
    gate = FixtureGate()
    mask = gate.support_mask(pts, nrm)[0]
    assert mask.sum() > 500
    cropped.support = gate
    got = cropped.predict(pts, text, direction, generator=torch.Generator().manual_seed(3), normals=nrm)[0]
    want = whole.predict(pts[:, ~mask], text, direction, generator=torch.Generator().manual_seed(3),
                         normals=nrm[:, ~mask])[0]  # the kept points alone, calibrated among themselves
    assert torch.all(got[mask] == 0.0) and torch.equal(got[~mask], want)
    whole.support = gate  # the same weights not trained so read the whole cloud, then gate
    read_whole = whole.predict(pts, text, direction, generator=torch.Generator().manual_seed(3), normals=nrm)[0]
    assert torch.all(read_whole[mask] == 0.0) and not torch.equal(read_whole[~mask], want)
    # two clouds with different fixtures' points in one batch: each row reads its own kept points
    order = torch.randperm(pts.shape[1], generator=torch.Generator().manual_seed(1))
    both, both_n = torch.cat([pts, pts[:, order]]), torch.cat([nrm, nrm[:, order]])
    rows = cropped.predict(both, text.repeat(2, 1), direction.repeat(2, 1), normals=both_n)
    assert torch.all(rows[0, mask] == 0.0) and torch.all(rows[1, mask[order]] == 0.0)
    assert (rows[:, ~mask] > 0).any() and torch.isfinite(rows).all()


def test_the_card_of_a_crop_trained_afm_says_what_it_reads(tmp_path):
    from dataclasses import replace

    from test_afm_ensemble import SMALL

    from afforddex_core.affordance.afm import AffordanceFlow
    from afforddex_core.training.cards import write_calibrated_card

    src = _save(AffordanceFlow(replace(SMALL, crop_fixtures=True)), tmp_path / "afm.pt", 0)
    gated = write_calibrated(src, InferenceSettings(fixtures="all"), tmp_path / "gated.pt")
    assert "reads only the points the gate keeps" in write_calibrated_card(tmp_path / "gated.pt", gated, "c").read_text()
    bare = write_calibrated(src, InferenceSettings(level=0.4), tmp_path / "bare.pt")
    assert "it reads the whole cloud" in write_calibrated_card(tmp_path / "bare.pt", bare, "c").read_text()
