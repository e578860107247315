"""AFM ensembles: the members' subset maps averaged, one checkpoint file, refused when trained unalike."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest
import torch

from afforddex_core.affordance.afm import AffordanceFlow, AFMConfig
from afforddex_core.affordance.ensemble import AFMEnsemble
from afforddex_core.affordance.subsets import subsets_per_flow
from afforddex_core.model_files import load_model
from afforddex_core.nn.pointnet2 import PointNet2Config, SAScale
from afforddex_core.training import checkpoint
from afforddex_core.training.ensemble_file import write_ensemble

SMALL = AFMConfig(dim=32, latents=4, depth=1, heads=2, text_dim=8, steps=2, subset_points=64, subsets=4,
                  pointnet=PointNet2Config(centres=(32, 8), scales=((SAScale(0.1, 8, (16, 16)),),
                                                                    (SAScale(0.3, 8, (16, 32)),)),
                                           out_features=32))


def _constant_flow(affordance: float, cfg: AFMConfig = SMALL) -> AffordanceFlow:
    """A real AFM whose velocity is the constant 2a - 1: from zero noise it maps every point to `a`."""
    flow = AffordanceFlow(cfg).eval()
    last = flow.head[-1]
    torch.nn.init.zeros_(last.weight)
    torch.nn.init.constant_(last.bias, 2.0 * affordance - 1.0)
    return flow


def _inputs(n: int = 200):
    gen = torch.Generator().manual_seed(0)
    return torch.rand(1, n, 3, generator=gen) * 0.1, torch.randn(1, 8, generator=gen), torch.eye(6)[None, 0]


@pytest.mark.parametrize("members", [2, 3, 4])
def test_every_member_gets_an_equal_share_of_the_subsets(members):
    values = [0.1 + 0.2 * i for i in range(members)]
    calls: list[int] = []
    flows = [_constant_flow(v) for v in values]
    for f in flows:
        inner = f.sample
        f.sample = lambda *a, _inner=inner, **k: calls.append(a[0].shape[0]) or _inner(*a, **k)
    points, text, direction = _inputs()
    out = AFMEnsemble(flows).predict(points, text, direction, temperature=0.0)
    assert calls == [subsets_per_flow(SMALL.subsets, members)] * members
    assert torch.allclose(out, torch.full_like(out, sum(values) / members), atol=1e-5)


def test_a_small_cloud_is_sampled_whole_by_every_member():
    points, text, direction = _inputs(n=40)  # under subset_points
    out = AFMEnsemble([_constant_flow(0.2), _constant_flow(0.8)]).predict(points, text, direction, temperature=0.0)
    assert out.shape == (1, 40) and torch.allclose(out, torch.full_like(out, 0.5), atol=1e-5)


def test_members_must_share_one_config():
    with pytest.raises(ValueError, match="share one model config"):
        AFMEnsemble([_constant_flow(0.2), _constant_flow(0.2, dataclasses.replace(SMALL, normals=True))])
    with pytest.raises(ValueError, match="at least one"):
        AFMEnsemble([])


def _save(flow: AffordanceFlow, path: Path, seed: int, data_hash: str = "abc") -> Path:
    cfg = flow.cfg.to_dict()
    train = {"split": "open_set_a", "seed": seed, "data": "scenes", "hand": "leap_right", "epochs": 5}
    state = {"format": checkpoint.FORMAT, "kind": "afm", "model": flow.state_dict(), "model_config": cfg,
             "train_config": train, "data_hash": data_hash, "seconds": 60.0, "metrics": {"val_point_iou": 0.3}}
    checkpoint.save_atomic(checkpoint.inference_state(state), path)
    return path


def test_the_ensemble_file_loads_back_and_predicts_as_its_members(tmp_path):
    torch.manual_seed(0)
    a, b = AffordanceFlow(SMALL).eval(), AffordanceFlow(SMALL).eval()
    paths = [_save(a, tmp_path / "a.pt", 0), _save(b, tmp_path / "b.pt", 1)]
    state = write_ensemble(paths, tmp_path / "ensemble.pt")
    assert [m["train_config"]["seed"] for m in state["members"]] == [0, 1] and state["seconds"] == 120.0
    loaded, meta = load_model(tmp_path / "ensemble.pt")
    assert isinstance(loaded, AFMEnsemble) and meta["kind"] == "afm" and meta["train_config"]["split"] == "open_set_a"
    expected = AFMEnsemble([load_model(p)[0] for p in paths])  # the members as saved (half precision)
    points, text, direction = _inputs()
    got = loaded.predict(points, text, direction, generator=torch.Generator().manual_seed(3))
    want = expected.predict(points, text, direction, generator=torch.Generator().manual_seed(3))
    assert torch.equal(got, want) and 0.0 <= got.min() <= got.max() <= 1.0


def test_members_trained_unalike_are_refused(tmp_path):
    a = _save(AffordanceFlow(SMALL), tmp_path / "a.pt", 0)
    other_data = _save(AffordanceFlow(SMALL), tmp_path / "b.pt", 1, data_hash="def")
    with pytest.raises(ValueError, match="data hash"):
        write_ensemble([a, other_data], tmp_path / "e.pt")
    with pytest.raises(ValueError, match="at least two"):
        write_ensemble([a], tmp_path / "e.pt")
    ensemble = write_ensemble([a, _save(AffordanceFlow(SMALL), tmp_path / "c.pt", 2)], tmp_path / "e.pt")
    assert len(ensemble["members"]) == 2
    with pytest.raises(ValueError, match="not a single AFM"):
        write_ensemble([tmp_path / "e.pt", a], tmp_path / "f.pt")
    assert not (tmp_path / "f.pt").exists()


def test_the_cli_writes_the_ensemble_and_its_card(tmp_path):
    from typer.testing import CliRunner

    from afforddex_ros.cli import app

    a, b = _save(AffordanceFlow(SMALL), tmp_path / "a.pt", 0), _save(AffordanceFlow(SMALL), tmp_path / "b.pt", 1)
    res = CliRunner().invoke(app, ["ensemble-afm", str(a), str(b), "--out", str(tmp_path / "e.pt")])
    assert res.exit_code == 0, res.output
    assert isinstance(load_model(tmp_path / "e.pt")[0], AFMEnsemble)
    card = (tmp_path / "e.md").read_text()
    assert "ensemble of 2 AFMs" in card and card.count("| 0.3 |") == 2
    res = CliRunner().invoke(app, ["ensemble-afm", str(a), str(tmp_path / "missing.pt"), "--out", str(tmp_path / "f.pt")])
    assert res.exit_code == 2 and "no checkpoint" in res.output


def test_the_planner_plans_with_an_ensemble(tmp_path):
    from afforddex_core.model_files import shipped_dir
    from afforddex_core.planner import GraspPlanner
    from afforddex_core.planner_benchmark import mug_cloud

    shipped = shipped_dir() / "afm.pt"
    write_ensemble([shipped, shipped], tmp_path / "e.pt")
    planner = GraspPlanner(afm=tmp_path / "e.pt")
    assert isinstance(planner.afm, AFMEnsemble) and planner.afm.cfg.normals and planner.afm.cfg.mask_category
    result = planner.plan(mug_cloud(4096, 0), command="pick up the mug by its handle", num_grasps=2)
    assert result.success, result.message
    assert result.affordance.shape == (4096,) and 0.0 <= result.affordance.min() <= result.affordance.max() <= 1.0
    assert result.affordance.max() > 0.5 and len(result.grasps) == 2
