"""AFM map calibration: smoothing and the level mapping, the identity by default, the calibrated checkpoint
(`calibrate-afm`) and the shortcut `tune-afm` scores the grid by."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import torch
from test_afm_ensemble import SMALL, _inputs, _save

from afforddex_core.affordance.afm import AffordanceFlow
from afforddex_core.affordance.calibration import MapCalibration, calibrate, rescale, smooth
from afforddex_core.affordance.metrics import point_iou
from afforddex_core.eval.afm_tuning import SceneMaps, score_grid
from afforddex_core.model_files import load_model
from afforddex_core.training import checkpoint
from afforddex_core.training.calibrated_file import InferenceSettings, calibrated_state


def test_the_default_calibration_leaves_the_map_unchanged_bit_for_bit():
    torch.manual_seed(0)
    flow = AffordanceFlow(SMALL).eval()
    points, text, direction = _inputs()
    got = flow.predict(points, text, direction, generator=torch.Generator().manual_seed(1))
    raw = flow.predict(points, text, direction, generator=torch.Generator().manual_seed(1), calibrated=False)
    assert SMALL.calibration.identity and torch.equal(got, raw)


@pytest.mark.parametrize("level", [0.2, 0.35, 0.5, 0.7])
def test_the_level_becomes_one_half_and_the_map_stays_monotone_in_0_1(level):
    x = torch.linspace(0.0, 1.0, 1001)
    y = rescale(x, level)
    assert y[0] == 0.0 and y[-1] == 1.0 and bool((y[1:] >= y[:-1]).all())
    assert torch.equal(y >= 0.5, x >= level)  # what score_grid relies on
    assert float(rescale(torch.tensor([level]), level)) == pytest.approx(0.5)


def test_smoothing_is_the_mean_over_the_nearest_points():
    gen = torch.Generator().manual_seed(0)
    points = torch.rand(2, 500, 3, generator=gen, dtype=torch.float64)
    maps = torch.rand(2, 500, generator=gen, dtype=torch.float64)
    got = smooth(maps, points, 12)
    for b in range(2):
        d = torch.cdist(points[b], points[b], compute_mode="donot_use_mm_for_euclid_dist")
        want = maps[b][d.topk(12, largest=False).indices].mean(-1)
        assert torch.allclose(got[b], want)
    assert torch.equal(smooth(maps, points, 1), maps)
    assert torch.allclose(smooth(maps, points, 10_000), maps.mean(-1, keepdim=True).expand_as(maps))


def test_bad_calibrations_are_refused():
    for bad in ({"level": 0.0}, {"level": 1.0}, {"neighbours": -1}):
        with pytest.raises(ValueError):
            MapCalibration(**bad)


def test_the_grid_shortcut_scores_what_the_calibrated_map_scores():
    gen = torch.Generator().manual_seed(2)
    points = torch.rand(300, 3, generator=gen)
    raw, truth = torch.rand(3, 300, generator=gen), (torch.rand(3, 300, generator=gen) > 0.6).float()
    grid = score_grid([SceneMaps(points.numpy(), raw, truth)], (0.4, 0.5, 0.6), (0, 8))
    for (k, lv), iou in grid.items():
        cal = calibrate(raw, points.expand(3, -1, -1), MapCalibration(lv, k))
        assert iou == pytest.approx(float(point_iou(cal, truth).mean()))
    assert len(set(grid.values())) > 1  # the settings differ


def test_a_calibrated_checkpoint_keeps_the_weights_and_predicts_calibrated(tmp_path):
    torch.manual_seed(0)
    src = _save(AffordanceFlow(SMALL).eval(), tmp_path / "a.pt", 0)
    state = calibrated_state(checkpoint.load(src), InferenceSettings(0.3, 0.4, 8, "a test"), str(src))
    checkpoint.save_atomic(state, tmp_path / "c.pt")
    base, _ = load_model(src)
    tuned, meta = load_model(tmp_path / "c.pt")
    assert tuned.cfg == dataclasses.replace(base.cfg, temperature=0.3, calibration_level=0.4, smoothing_neighbours=8)
    assert meta["calibration"]["chosen_on"] == "a test" and meta["data_hash"] == "abc"
    points, text, direction = _inputs()
    raw = base.predict(points, text, direction, generator=torch.Generator().manual_seed(1), temperature=0.3)
    got = tuned.predict(points, text, direction, generator=torch.Generator().manual_seed(1))
    assert torch.allclose(got, calibrate(raw, points, MapCalibration(0.4, 8)))
    with pytest.raises(ValueError, match="level"):
        calibrated_state(checkpoint.load(src), InferenceSettings(level=1.5), str(src))


def test_the_cli_writes_a_calibrated_afm_and_refuses_other_models(tmp_path):
    import json

    from typer.testing import CliRunner

    from afforddex_ros.cli import app

    src = _save(AffordanceFlow(SMALL), tmp_path / "a.pt", 0)
    tuning = {"afm": "dev.pt", "split": "open_set_a_dev", "objects": "unseen", "maps": 10,
              "best": {"temperature": 0.25, "neighbours": 16, "level": 0.45, "point_iou": 0.5}}
    (tmp_path / "t.json").write_text(json.dumps(tuning))
    res = CliRunner().invoke(app, ["calibrate-afm", str(src), "--from-tuning", str(tmp_path / "t.json"),
                                   "--neighbours", "4", "--out", str(tmp_path / "c.pt")])
    assert res.exit_code == 0, res.output
    cfg = load_model(tmp_path / "c.pt")[0].cfg
    assert (cfg.temperature, cfg.smoothing_neighbours, cfg.calibration_level) == (0.25, 4, 0.45)
    card = (tmp_path / "c.md").read_text()
    assert "open_set_a_dev" in card and "raw level 0.45 -> 0.5" in card
    res = CliRunner().invoke(app, ["calibrate-afm", str(src), "--level", "0.3", "--chosen-on", "three folds",
                                   "--out", str(tmp_path / "h.pt")])  # settings given by hand, said where from
    assert res.exit_code == 0, res.output
    assert "settings chosen on: three folds" in (tmp_path / "h.md").read_text()
    gfm = {**checkpoint.load(src), "kind": "gfm"}
    checkpoint.save_atomic(gfm, tmp_path / "g.pt")
    res = CliRunner().invoke(app, ["calibrate-afm", str(tmp_path / "g.pt"), "--level", "0.4", "--out",
                                   str(tmp_path / "x.pt")])
    assert res.exit_code == 2 and "takes an AFM" in res.output and not (tmp_path / "x.pt").exists()


def test_calibrate_afm_switches_to_the_mean_map_from_a_mean_map_tuning_or_by_hand(tmp_path):
    import json

    from typer.testing import CliRunner

    from afforddex_ros.cli import app

    src = _save(AffordanceFlow(SMALL), tmp_path / "a.pt", 0)
    assert load_model(src)[0].cfg.mean_map is False  # an AFM samples the flow unless told otherwise
    tuning = {"afm": "dev.pt", "split": "open_set_a_dev", "objects": "unseen", "maps": 10, "mean_map": True,
              "best": {"temperature": 1.0, "neighbours": 32, "level": 0.35, "point_iou": 0.3}}
    (tmp_path / "t.json").write_text(json.dumps(tuning))
    res = CliRunner().invoke(app, ["calibrate-afm", str(src), "--from-tuning", str(tmp_path / "t.json"), "--out",
                                   str(tmp_path / "m.pt")])
    assert res.exit_code == 0 and "one-step mean map" in res.output, res.output
    assert load_model(tmp_path / "m.pt")[0].cfg.mean_map is True
    assert "the one-step mean map" in (tmp_path / "m.md").read_text()
    res = CliRunner().invoke(app, ["calibrate-afm", str(tmp_path / "m.pt"), "--flow-samples", "--out",
                                   str(tmp_path / "f.pt")])
    assert res.exit_code == 0 and load_model(tmp_path / "f.pt")[0].cfg.mean_map is False


def test_calibrate_gfm_sets_the_sampling_temperature_and_keeps_the_weights(tmp_path):
    import shutil

    from typer.testing import CliRunner

    from afforddex_core.model_files import shipped_dir
    from afforddex_ros.cli import app

    src = tmp_path / "gfm.pt"
    shutil.copy(shipped_dir() / "gfm.pt", src)
    (tmp_path / "gfm.md").write_text("# a GFM card\n")
    run = CliRunner().invoke(app, ["calibrate-gfm", str(src), "--temperature", "0.3", "--out", str(tmp_path / "c.pt"),
                                   "--chosen-on", "a test"])
    assert run.exit_code == 0, run.output
    before, _ = load_model(src)
    after, meta = load_model(tmp_path / "c.pt")
    assert after.cfg.temperature == 0.3 and meta["calibration"]["chosen_on"] == "a test"
    assert all(torch.equal(v, before.state_dict()[k]) for k, v in after.state_dict().items())
    assert "sampling temperature 0.3" in (tmp_path / "c.md").read_text()
    run = CliRunner().invoke(app, ["calibrate-gfm", str(src), "--temperature", "0.4"])  # in place: the card grows
    assert run.exit_code == 0, run.output
    assert load_model(src)[0].cfg.temperature == 0.4
    assert (tmp_path / "gfm.md").read_text().startswith("# a GFM card\n") and "temperature 0.4" in (
        tmp_path / "gfm.md").read_text()
    afm = CliRunner().invoke(app, ["calibrate-gfm", str(shipped_dir() / "afm.pt"), "--temperature", "0.5",
                                   "--out", str(tmp_path / "x.pt")])
    assert afm.exit_code == 2 and "calibrate-gfm takes a GFM" in afm.output and not (tmp_path / "x.pt").exists()


def test_the_grid_scores_a_crop_trained_afm_as_it_predicts_calibrated_among_its_kept_points():
    from test_fixture_gate import _scene

    from afforddex_core.affordance.fixtures import FixtureGate

    torch.manual_seed(0)
    afm = AffordanceFlow(dataclasses.replace(SMALL, crop_fixtures=True)).eval()
    afm.support = FixtureGate()
    points, normals, _ = _scene("hammer")
    pts, nrm = torch.from_numpy(points)[None], torch.from_numpy(normals)[None]
    text, direction = torch.randn(1, 8), torch.eye(6)[None, 0]
    gated = afm.support.support_mask(pts, nrm)[0]
    raw = afm.predict(pts, text, direction, generator=torch.Generator().manual_seed(4), normals=nrm, calibrated=False)
    truth = (torch.rand(1, len(points), generator=torch.Generator().manual_seed(5)) > 0.6).float()
    scene = SceneMaps(points, raw, truth, gated, cropped=True)
    grid = score_grid([scene], (0.45, 0.5), (0, 8))
    for (k, lv), iou in grid.items():
        afm.cfg = dataclasses.replace(afm.cfg, calibration_level=lv, smoothing_neighbours=k)
        cal = afm.predict(pts, text, direction, generator=torch.Generator().manual_seed(4), normals=nrm)
        assert iou == pytest.approx(float(point_iou(cal, truth).mean()))
    whole = score_grid([dataclasses.replace(scene, cropped=False)], (0.45,), (8,))  # smoothed across the gate
    assert whole[(8, 0.45)] != grid[(8, 0.45)]


def test_the_grid_scores_a_scene_with_one_kept_point_unsmoothed():
    points = np.array([[0.0, 0.0, 0.0], [0.01, 0.0, 0.0], [0.02, 0.0, 0.0]], dtype=np.float32)
    raw, truth = torch.tensor([[0.2, 0.7, 0.4]]), torch.tensor([[0.0, 1.0, 1.0]])
    one_kept = SceneMaps(points, raw, truth, torch.tensor([True, False, True]), cropped=True)
    grid = score_grid([one_kept], (0.5,), (0, 8))
    assert grid[(8, 0.5)] == grid[(0, 0.5)] == pytest.approx(float(point_iou(torch.tensor([[0.0, 1.0, 0.0]]),
                                                                              truth).mean()))
