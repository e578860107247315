"""Each map's own Otsu level (MapCalibration.otsu, `calibrate-afm --otsu`): the cut, its use in the calibration
and the calibrated checkpoint."""

from __future__ import annotations

import json

import pytest
import torch
from test_afm_ensemble import SMALL, _inputs, _save
from typer.testing import CliRunner

from afforddex_core.affordance.afm import AffordanceFlow
from afforddex_core.affordance.calibration import MapCalibration, calibrate, otsu_levels, smooth
from afforddex_core.model_files import load_model
from afforddex_ros.cli import app


def _two_clusters(low: float, high: float, n: int, gen: torch.Generator) -> torch.Tensor:
    labels = torch.rand(n, generator=gen) < 0.3
    return torch.where(labels, high, low) + 0.02 * torch.randn(n, generator=gen)


def test_each_map_gets_the_cut_between_its_own_two_clusters():
    gen = torch.Generator().manual_seed(0)
    maps = torch.stack([_two_clusters(0.1, 0.4, 800, gen), _two_clusters(0.5, 0.9, 800, gen)])
    level = otsu_levels(maps)
    assert level.shape == (2, 1)
    assert 0.16 < float(level[0]) < 0.34 and 0.56 < float(level[1]) < 0.84
    for m, lv, mid in zip(maps, level[:, 0], (0.25, 0.7), strict=True):
        assert torch.equal(m >= lv, m >= mid)  # exactly the upper cluster


def test_the_cut_has_the_largest_between_class_variance_of_the_bin_edges():
    gen = torch.Generator().manual_seed(1)
    maps = torch.rand(3, 500, generator=gen) ** torch.tensor([[1.0], [2.0], [0.5]])
    level = otsu_levels(maps, bins=64)

    def between(m: torch.Tensor, cut: float) -> float:
        hi = m >= cut
        if hi.all() or not hi.any():
            return 0.0
        return float(hi.float().mean() * (~hi).float().mean() * (m[hi].mean() - m[~hi].mean()) ** 2)

    for m, lv in zip(maps, level[:, 0], strict=True):
        lo, span = float(m.min()), float(m.max() - m.min())
        best = max(between(m, lo + span * i / 64) for i in range(1, 64))
        assert between(m, float(lv)) >= 0.99 * best


def test_a_map_of_one_value_keeps_the_fallback_level():
    maps = torch.cat([torch.full((1, 50), 0.42), torch.linspace(0, 1, 50)[None]])
    level = otsu_levels(maps, fallback=0.3)
    assert float(level[0]) == pytest.approx(0.3) and float(level[1]) != pytest.approx(0.3)


def test_the_otsu_calibration_is_one_half_exactly_at_each_maps_level_and_stays_in_0_1():
    gen = torch.Generator().manual_seed(2)
    points = torch.rand(2, 400, 3, generator=gen)
    raw = torch.stack([_two_clusters(0.1, 0.4, 400, gen), _two_clusters(0.5, 0.9, 400, gen)]).clamp(0, 1)
    cal = MapCalibration(0.3, 8, otsu=True)
    assert not cal.identity and "Otsu" in cal.words()
    got = calibrate(raw, points, cal)
    smoothed = smooth(raw, points, 8)
    assert torch.equal(got >= 0.5, smoothed >= otsu_levels(smoothed, 0.3))
    assert float(got.min()) >= 0.0 and float(got.max()) <= 1.0
    order = smoothed.argsort(dim=1)  # monotone within each map
    assert bool((got.gather(1, order).diff(dim=1) >= -1e-6).all())


def test_calibrate_afm_otsu_writes_an_afm_that_predicts_with_each_maps_level(tmp_path):
    torch.manual_seed(0)
    src = _save(AffordanceFlow(SMALL).eval(), tmp_path / "a.pt", 0)
    res = CliRunner().invoke(app, ["calibrate-afm", str(src), "--otsu", "--level", "0.3", "--neighbours", "8",
                                   "--out", str(tmp_path / "o.pt")])
    assert res.exit_code == 0 and "Otsu" in res.output, res.output
    tuned = load_model(tmp_path / "o.pt")[0]
    assert tuned.cfg.otsu_level and tuned.cfg.calibration == MapCalibration(0.3, 8, True)
    assert "each map's Otsu level" in (tmp_path / "o.md").read_text()
    points, text, direction = _inputs()
    base = load_model(src)[0]
    raw = base.predict(points, text, direction, generator=torch.Generator().manual_seed(1), calibrated=False)
    got = tuned.predict(points, text, direction, generator=torch.Generator().manual_seed(1))
    assert torch.allclose(got, calibrate(raw, points, MapCalibration(0.3, 8, True)))
    res = CliRunner().invoke(app, ["calibrate-afm", str(tmp_path / "o.pt"), "--fixed-level", "--out",
                                   str(tmp_path / "f.pt")])
    assert res.exit_code == 0 and not load_model(tmp_path / "f.pt")[0].cfg.otsu_level
    assert json.dumps(load_model(tmp_path / "f.pt")[1]["calibration"])  # the record stays JSON
