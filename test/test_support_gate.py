"""The support gate: a support segmenter's mask zeroes the AFM's calibrated map there, travels inside the AFM
file (`calibrate-afm --support`), and `tune-afm` scores the gated maps."""

from __future__ import annotations

import dataclasses

import pytest
import torch
from test_afm_ensemble import _constant_flow, _inputs, _save

from afforddex_core.affordance.metrics import point_iou
from afforddex_core.affordance.subsets import predict_on_subsets
from afforddex_core.affordance.support import SupportConfig, SupportSegmenter
from afforddex_core.eval.afm_tuning import SceneMaps, score_grid
from afforddex_core.model_files import load_model
from afforddex_core.nn.pointnet2 import PointNet2Config, SAScale
from afforddex_core.training import checkpoint
from afforddex_core.training.calibrated_file import InferenceSettings, write_calibrated

SMALL_SUPPORT = SupportConfig(subset_points=64, subsets=2, pointnet=PointNet2Config(
    in_features=6, centres=(16, 4), scales=((SAScale(0.1, 8, (16, 16)),), (SAScale(0.3, 8, (16, 32)),)),
    out_features=16))


class _BelowZ:
    """A support mask by height: what predict_on_subsets asks of a segmenter."""

    def __init__(self, z: float) -> None:
        self.z = z

    def support_mask(self, points: torch.Tensor, normals: torch.Tensor | None = None) -> torch.Tensor:
        return points[..., 2] < self.z


def _segmenter(bias: float) -> SupportSegmenter:
    """A real segmenter whose every point has support logit `bias`."""
    seg = SupportSegmenter(SMALL_SUPPORT).eval()
    torch.nn.init.zeros_(seg.head.weight)
    torch.nn.init.constant_(seg.head.bias, bias)
    return seg


def _save_support(seg: SupportSegmenter, path) -> None:
    checkpoint.save_atomic({"format": checkpoint.FORMAT, "kind": "support", "model": seg.state_dict(),
                            "model_config": seg.cfg.to_dict(), "train_config": {"split": "close_set", "epochs": 1,
                                                                                 "seed": 0},
                            "data_hash": "0" * 40, "metrics": {"val_support_iou": 0.9}}, path)


def test_the_calibrated_map_is_zero_exactly_on_the_gated_points():
    points, text, direction = _inputs()
    flow = _constant_flow(0.8)
    got = predict_on_subsets((flow,), points, text, direction, temperature=0.0, support=_BelowZ(0.05))
    low = points[..., 2] < 0.05
    assert 0 < int(low.sum()) < low.numel()
    assert torch.all(got[low] == 0.0) and torch.allclose(got[~low], torch.full_like(got[~low], 0.8), atol=1e-5)
    raw = predict_on_subsets((flow,), points, text, direction, temperature=0.0, calibrated=False,
                             support=_BelowZ(0.05))
    assert torch.allclose(raw, torch.full_like(raw, 0.8), atol=1e-5)  # a raw map is never gated


@pytest.mark.parametrize("bias", [-5.0, 5.0])
def test_a_segmenter_that_sees_no_support_or_only_support_leaves_the_map_alone(bias):
    points, text, direction = _inputs()
    seg = _segmenter(bias)
    assert not bool(seg.support_mask(points).any())  # all support would leave nothing to grasp: not gated either
    flow = _constant_flow(0.7)
    got = predict_on_subsets((flow,), points, text, direction, temperature=0.0, support=seg)
    assert torch.allclose(got, torch.full_like(got, 0.7), atol=1e-5)


def test_the_probability_does_not_touch_the_callers_random_stream():
    points = _inputs(n=300)[0]
    seg = SupportSegmenter(SMALL_SUPPORT).eval()
    torch.manual_seed(3)
    before = torch.rand(4)
    torch.manual_seed(3)
    first = seg.probability(points)
    after = torch.rand(4)
    assert torch.equal(before, after) and torch.equal(first, seg.probability(points))
    assert first.shape == (1, 300) and bool(((first >= 0) & (first <= 1)).all())


def _afm_segmenter_and_cloud(tmp_path):
    """(AFM file of a constant 0.8 map, an untrained small segmenter, AFM inputs, random unit normals)."""
    afm_path = tmp_path / "afm.pt"
    _save(_constant_flow(0.8), afm_path, 0)
    points, text, direction = _inputs()
    normals = torch.nn.functional.normalize(torch.randn_like(points), dim=-1)
    torch.manual_seed(0)
    return afm_path, SupportSegmenter(SMALL_SUPPORT).eval(), (points, text, direction), normals


def test_calibrate_afm_embeds_the_segmenter_and_every_predict_is_gated(tmp_path):
    sup_path, out = tmp_path / "support.pt", tmp_path / "gated.pt"
    afm_path, seg, (points, text, direction), normals = _afm_segmenter_and_cloud(tmp_path)
    middle = float(seg.probability(points, normals).median())  # its threshold there: some points gated, not all
    gating = SupportSegmenter(dataclasses.replace(SMALL_SUPPORT, threshold=middle)).eval()
    gating.load_state_dict(seg.state_dict())
    _save_support(gating, sup_path)
    state = write_calibrated(afm_path, InferenceSettings(support=str(sup_path)), out)
    assert state["calibration"]["support"] == str(sup_path)
    afm, meta = load_model(out)
    assert isinstance(afm.support, SupportSegmenter) and "support" in meta
    got = afm.predict(points, text, direction, temperature=0.0, normals=normals)
    mask = afm.support.support_mask(points, normals)
    assert 0 < int(mask.sum()) < mask.numel()
    # the file keeps half-precision weights: 0.8 to about 1e-4
    assert torch.all(got[mask] == 0.0) and torch.allclose(got[~mask], torch.full_like(got[~mask], 0.8), atol=1e-3)
    again = write_calibrated(out, InferenceSettings(level=0.4), tmp_path / "again.pt")  # kept when calibrated again
    assert "support" in again and again["calibration"]["support"] == str(sup_path)
    plain, _ = load_model(afm_path)
    assert plain.support is None


def test_calibrate_afm_refuses_a_support_file_of_another_kind(tmp_path):
    afm_path = tmp_path / "afm.pt"
    _save(_constant_flow(0.5), afm_path, 0)
    with pytest.raises(ValueError, match="support segmenter"):
        write_calibrated(afm_path, InferenceSettings(support=str(afm_path)), tmp_path / "out.pt")


def test_the_tuning_grid_scores_the_gated_maps():
    gen = torch.Generator().manual_seed(1)
    points = torch.rand(200, 3, generator=gen)
    raw, truth = torch.rand(3, 200, generator=gen), (torch.rand(3, 200, generator=gen) > 0.6).float()
    support = points[:, 2] < 0.3
    plain = score_grid([SceneMaps(points.numpy(), raw, truth)], [0.5], [0])[(0, 0.5)]
    gated = score_grid([SceneMaps(points.numpy(), raw, truth, support)], [0.5], [0])[(0, 0.5)]
    want = point_iou(((raw >= 0.5) & ~support).float(), truth).mean()
    assert gated == pytest.approx(float(want)) and gated != pytest.approx(plain)


def test_the_support_threshold_is_set_at_calibration_and_checked(tmp_path):
    sup_path, out = tmp_path / "support.pt", tmp_path / "gated.pt"
    afm_path, seg, (points, _, _), normals = _afm_segmenter_and_cloud(tmp_path)
    _save_support(seg, sup_path)
    probability = seg.probability(points, normals)
    level = float(probability.quantile(0.25))  # three quarters of the points above it
    state = write_calibrated(afm_path, InferenceSettings(support=str(sup_path), support_threshold=level), out)
    assert state["calibration"]["support_threshold"] == pytest.approx(level)
    afm, _ = load_model(out)
    assert afm.support.cfg.threshold == pytest.approx(level)
    gated = afm.support.support_mask(points, normals).float().mean().item()
    assert 0.6 < gated < 0.9  # its own level would gate by its own probabilities, not by this one
    kept = write_calibrated(out, InferenceSettings(level=0.4), tmp_path / "again.pt")  # kept when calibrated again
    assert kept["support"]["model_config"]["threshold"] == pytest.approx(level)
    assert checkpoint.load(sup_path)["model_config"]["threshold"] == SMALL_SUPPORT.threshold  # the source untouched
    with pytest.raises(ValueError, match="needs a support segmenter"):
        write_calibrated(afm_path, InferenceSettings(support_threshold=0.7), tmp_path / "none.pt")
    with pytest.raises(ValueError, match=r"in \(0, 1\)"):
        write_calibrated(afm_path, InferenceSettings(support=str(sup_path), support_threshold=1.0), tmp_path / "x.pt")
