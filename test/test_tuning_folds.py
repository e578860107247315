"""Settings chosen over several folds of held-out categories (`combine-tunings`): each fold weighs the same
whatever its number of AFMs, the per-fold figures, the best being one that gains on every fold, clear
refusals, and a result that `calibrate-afm --from-tuning` takes."""

from __future__ import annotations

import json

import pytest
from test_afm_ensemble import SMALL, _save
from typer.testing import CliRunner

from afforddex_core.affordance.afm import AffordanceFlow
from afforddex_core.eval.tuning_folds import combine_tunings, folds_table
from afforddex_core.model_files import load_model
from afforddex_ros.cli import app

OWN = {"temperature": 0.5, "neighbours": 0, "level": 0.5}


def _tuning(split: str, afm: str, own: float, smooth: float, low: float) -> dict:
    rows = [{**OWN, "point_iou": own}, {"temperature": 0.5, "neighbours": 16, "level": 0.5, "point_iou": smooth},
            {"temperature": 1.0, "neighbours": 0, "level": 0.3, "point_iou": low}]
    rows.sort(key=lambda r: -r["point_iou"])
    return {"afm": afm, "split": split, "objects": "unseen", "scenes": 99, "maps": 360, "iou_threshold": 0.5,
            "best": rows[0], "own_settings": {**OWN, "point_iou": own}, "rows": rows}


# fold 1 has three seeds; the low level wins there alone and by much, smoothing gains a little on both folds
FOLDS = [_tuning("dev", "s0.pt", 0.20, 0.21, 0.30), _tuning("dev", "s1.pt", 0.26, 0.27, 0.32),
         _tuning("dev", "s2.pt", 0.22, 0.23, 0.28), _tuning("dev2", "f2.pt", 0.30, 0.32, 0.29)]


def test_each_fold_weighs_the_same_and_rows_give_their_folds():
    out = combine_tunings(FOLDS)
    assert out["folds"] == 2 and out["afms_per_fold"] == {"dev": 3, "dev2": 1} and out["maps"] == 720
    own = out["own_settings"]
    assert own["folds"] == pytest.approx({"dev": 0.68 / 3, "dev2": 0.30})
    assert own["point_iou"] == pytest.approx((0.68 / 3 + 0.30) / 2) and own["folds_above_own"] == 0
    low = next(r for r in out["rows"] if r["level"] == 0.3)
    smooth = next(r for r in out["rows"] if r["neighbours"] == 16)
    assert low["point_iou"] == pytest.approx((0.30 + 0.29) / 2) and low["folds_above_own"] == 1
    assert smooth["folds_above_own"] == 2
    assert out["rows"][0] == low and out["best"] == smooth  # the best mean, but of those that gain on every fold
    assert "| 0.5 (own) | 0 | 0.5 |" in folds_table(out) and "dev (3 AFMs)" in folds_table(out)


def test_tunings_that_do_not_match_are_refused():
    other = {**FOLDS[3], "own_settings": {"temperature": 1.0, "neighbours": 0, "level": 0.5, "point_iou": 0.3}}
    with pytest.raises(ValueError, match="different own settings"):
        combine_tunings([FOLDS[0], other])
    with pytest.raises(ValueError, match="different objects"):
        combine_tunings([FOLDS[0], {**FOLDS[3], "objects": "val"}])
    with pytest.raises(ValueError, match="one sampler"):
        combine_tunings([FOLDS[0], {**FOLDS[3], "mean_map": True}])
    assert combine_tunings([{**t, "mean_map": True} for t in FOLDS])["mean_map"] is True
    with pytest.raises(ValueError, match="no tunings"):
        combine_tunings([])


def test_the_cli_combines_and_calibrate_afm_takes_the_result(tmp_path):
    paths = []
    for i, t in enumerate(FOLDS):
        paths.append(tmp_path / f"t{i}.json")
        paths[-1].write_text(json.dumps(t))
    res = CliRunner().invoke(app, ["combine-tunings", *map(str, paths), "--out", str(tmp_path / "c.json")])
    assert res.exit_code == 0, res.output
    assert "folds above own" in res.output
    src = _save(AffordanceFlow(SMALL), tmp_path / "a.pt", 0)
    res = CliRunner().invoke(app, ["calibrate-afm", str(src), "--from-tuning", str(tmp_path / "c.json"),
                                   "--out", str(tmp_path / "c.pt")])
    assert res.exit_code == 0, res.output
    cfg = load_model(tmp_path / "c.pt")[0].cfg
    assert (cfg.temperature, cfg.smoothing_neighbours, cfg.calibration_level) == (0.5, 16, 0.5)
    assert "dev + dev2" in (tmp_path / "c.md").read_text()
    bad = CliRunner().invoke(app, ["combine-tunings", str(tmp_path / "missing.json")])
    assert bad.exit_code == 2 and "error" in bad.output


def test_with_no_setting_gaining_on_every_fold_the_own_settings_stay():
    worse = _tuning("dev2", "f2.pt", 0.30, 0.29, 0.29)
    out = combine_tunings([*FOLDS[:3], worse])
    assert out["best"] == out["own_settings"]


def test_otsu_rows_stay_apart_from_the_fixed_level_and_calibrate_afm_takes_them(tmp_path):
    def with_otsu(t: dict, iou: float) -> dict:
        row = {"temperature": 0.5, "neighbours": 16, "level": 0.5, "otsu": True, "point_iou": iou}
        rows = sorted([*t["rows"], row], key=lambda r: -r["point_iou"])
        return {**t, "rows": rows, "best": rows[0]}

    tunings = [with_otsu(t, t["own_settings"]["point_iou"] + 0.05) for t in FOLDS]
    out = combine_tunings(tunings)
    otsu = [r for r in out["rows"] if r["otsu"]]
    fixed = next(r for r in out["rows"] if r["neighbours"] == 16 and not r["otsu"])
    assert len(otsu) == 1 and otsu[0]["point_iou"] > fixed["point_iou"]  # same numbers, another setting
    assert out["best"] == otsu[0] and "each map's Otsu" in folds_table(out)
    assert not combine_tunings(FOLDS)["best"].get("otsu")  # tunings without Otsu rows combine as before
    (tmp_path / "c.json").write_text(json.dumps(out))
    src = _save(AffordanceFlow(SMALL), tmp_path / "a.pt", 0)
    res = CliRunner().invoke(app, ["calibrate-afm", str(src), "--from-tuning", str(tmp_path / "c.json"),
                                   "--out", str(tmp_path / "o.pt")])
    assert res.exit_code == 0, res.output
    cfg = load_model(tmp_path / "o.pt")[0].cfg
    assert cfg.otsu_level and cfg.smoothing_neighbours == 16
