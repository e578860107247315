"""The benchmark (`afforddex eval --split`, afforddex_core/benchmark/): its sanity checks on scenes rebuilt
from the committed release (one object of each of Open Set A's unseen categories), reproducibility, the
written tables, charts and JSON, and the DDPM baseline's cost against flow matching."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import torch
from cpu_share import cpu_threads

from afforddex_core.benchmark.methods import METHODS, MODELS, model_path, parse_methods, parse_split
from afforddex_core.benchmark.run import BenchConfig, merge_results, run_benchmark
from afforddex_core.data.builder.rebuild import rebuild
from afforddex_core.data.splits import unseen_categories
from afforddex_core.eval.model_eval import EvalConfig, evaluate, table
from afforddex_core.grasp.gfm import GFMConfig, GraspFlow
from afforddex_core.model_files import shipped_dir
from afforddex_core.nn import diffusion

RELEASE = Path(__file__).resolve().parents[1] / "dataset" / "release"
CHANCE = 1 / 32


@pytest.fixture(scope="module")
def scenes(tmp_path_factory) -> tuple[Path, Path]:
    """(scene dir, release dir): the first object with grasps of each unseen category, one scene each."""
    release = tmp_path_factory.mktemp("release")
    shutil.copy(RELEASE / "manifest.json", release / "manifest.json")
    (release / "objects").mkdir()
    for category in unseen_categories("open_set_a"):
        for path in sorted((RELEASE / "objects").glob(f"{category}_*.json")):
            if json.loads(path.read_text())["grasps"]:
                shutil.copy(path, release / "objects" / path.name)
                break
    out = tmp_path_factory.mktemp("scenes")
    summary = rebuild(release, out, scenes_per_object=1, workers=2, report=lambda _: None)
    assert summary.scenes_made >= 9
    return out, release


def _cfg(scenes, **kw) -> BenchConfig:
    data, release = scenes
    return BenchConfig(data=str(data), release=str(release), **{"stride": 1, "grasps": 4, "iterations": 40, **kw})


def test_ground_truth_beats_random_poses_on_every_intention_metric(scenes):
    torch.set_num_threads(cpu_threads())
    result = run_benchmark(_cfg(scenes), [METHODS["ours"]])
    gt, rnd = result["methods"]["ground_truth"], result["methods"]["random"]
    assert result["scenes"] >= 9 and gt["grasps"] >= 30
    assert gt["fid"] < rnd["fid"], (gt, rnd)
    assert gt["cd_cm"] < 0.01 < rnd["cd_cm"]  # the ground truth is its own nearest (float rounding)
    for k in ("top1", "top2", "top3"):
        assert gt[k] > rnd[k], (k, gt, rnd)
    assert gt["top1"] > 3 * CHANCE, gt  # well above chance (1/32)
    assert gt["sim_paper_pct"] > rnd["sim_paper_pct"] and gt["q1"] > rnd["q1"]
    ours = result["methods"]["ours"]
    assert ours["cd_cm"] < rnd["cd_cm"] and 0.0 <= ours["map_iou"] <= 1.0


def _figures(result: dict) -> dict:
    """Every figure but the wall-clock times."""
    return {m: {k: v for k, v in row.items() if k != "seconds_per_case"} for m, row in result["methods"].items()}


def test_same_seed_same_numbers_whatever_else_runs(scenes):
    torch.set_num_threads(cpu_threads())
    cfg = _cfg(scenes, stride=4, iterations=10)
    both = run_benchmark(cfg, [METHODS["gt_affordance"], METHODS["ours"]])
    alone = run_benchmark(cfg, [METHODS["gt_affordance"]])
    ours = run_benchmark(cfg, [METHODS["ours"]])
    assert _figures(both)["gt_affordance"] == _figures(alone)["gt_affordance"]
    merged = merge_results(alone, ours)  # `afforddex eval --merge`: rows added without re-running the rest
    assert _figures(merged) == _figures(both) and list(merged["methods"])[2:] == ["ours", "gt_affordance"]
    with pytest.raises(ValueError, match="another configuration"):
        merge_results(alone, dict(ours, config={**ours["config"], "iterations": 11}))
    before_option = dict(alone, config={k: v for k, v in alone["config"].items() if k != "gfm_temperature"})
    assert _figures(merge_results(before_option, ours)) == _figures(both)  # those results sampled at 1, as now
    with pytest.raises(ValueError, match="another configuration"):
        merge_results(alone, dict(ours, config={**ours["config"], "gfm_temperature": 0.5}))
    other_seed = run_benchmark(_cfg(scenes, stride=4, iterations=10, seed=1), [METHODS["gt_affordance"]])
    assert _figures(other_seed)["gt_affordance"] != _figures(alone)["gt_affordance"]


def test_cli_writes_the_tables_json_and_charts_and_names_untrained_methods(scenes, tmp_path):
    data, release = scenes
    out = tmp_path / "results"
    cmd = [sys.executable, "-m", "afforddex_ros.cli", "eval", "--split", "A", "--methods", "ours,no_opt,contact",
           "--data", str(data), "--release", str(release), "--stride", "5", "--grasps", "2", "--iterations", "20",
           "--out", str(out), "--models-root", str(tmp_path / "none")]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-3000:]
    md = (out / "open_set_a.md").read_text()
    assert "| AffordDex: AFM + GFM + optimisation |" in md and "| without optimisation |" in md
    assert "**optimisation**" in md and "contact map instead of affordance" in md and "Not trained yet" in md
    result = json.loads((out / "open_set_a.json").read_text())
    assert set(result["methods"]) == {"ground_truth", "random", "ours", "no_opt"}
    assert result["missing"] == {"contact": ["afm_contact", "gfm_contact"]}
    assert (out / "open_set_a_bars.png").read_bytes()[:4] == b"\x89PNG"
    bad = subprocess.run(cmd[:4] + ["--split", "C"], capture_output=True, text=True, timeout=120)
    assert bad.returncode == 2 and "unknown split 'C'" in bad.stderr


def test_eval_models_scores_raw_and_optimised_grasps_reproducibly(scenes):
    """`afforddex eval models` (the issue-8 table): the same seed gives the same numbers; the optimisation
    lowers the mean max-penetration of the shipped GFM's grasps; every figure is in its range."""
    torch.set_num_threads(cpu_threads())
    data, release = scenes
    cfg = EvalConfig(data=str(data), release=str(release), stride=4, grasps=2, iterations=40)
    d = shipped_dir()
    runs = [evaluate(cfg, d / "afm.pt", {"affordance": d / "gfm.pt"}, log=lambda _: None) for _ in range(2)]
    assert runs[0] == runs[1]
    r = runs[0]
    m = r["methods"]["affordance"]
    assert r["scenes"] >= 3 and m["grasps"] == 2 * r["scenes"] and 0.0 <= r["point_iou"] <= 1.0
    assert m["opt_mean_pen_mm"] < m["raw_mean_pen_mm"], m
    assert 0.0 < m["opt_moved_chamfer_cm"] < 3.0 and 0.0 < m["opt_gt_chamfer_cm"] < 20.0, m
    for stage in ("raw", "opt"):
        assert 0.0 <= m[f"{stage}_sim_paper_pct"] <= 100.0 and m[f"{stage}_q1"] >= 0.0
        assert 0.0 <= m[f"{stage}_under_table_pct"] <= 100.0
    assert m["opt_under_table_pct"] <= m["raw_under_table_pct"], m  # the optimisation's table term
    assert r["optimize"]["iterations"] == 40 and r["optimize"]["table_z"] == 0.0
    assert "| affordance | GFM + optimisation |" in table(r)
    for by in (r["point_iou_by_category"], r["point_iou_by_part"]):  # either breakdown makes up the whole
        assert sum(c["maps"] for c in by.values()) == r["affordance_items"]
        assert abs(sum(c["maps"] * c["point_iou"] for c in by.values()) / r["affordance_items"] - r["point_iou"]) < 1e-9
        assert all(f"| {c} | {v['maps']} |" in table(r) for c, v in by.items())
    assert {k.split("/")[0] for k in r["point_iou_by_part"]} == set(r["point_iou_by_category"])


def test_eval_models_refuses_a_missing_dataset_and_a_checkpoint_of_the_wrong_kind(scenes, tmp_path):
    from typer.testing import CliRunner

    from afforddex_ros.cli import app

    data, release = scenes
    d, cli = shipped_dir(), CliRunner()
    missing = cli.invoke(app, ["eval", "models", "--data", str(tmp_path / "none"), "--affordance-only"])
    assert missing.exit_code == 2 and "has no index.json: rebuild the dataset" in missing.output, missing.output
    swapped = cli.invoke(app, ["eval", "models", "--data", str(data), "--release", str(release), "--affordance-only",
                               "--afm", str(d / "gfm.pt")])
    assert swapped.exit_code == 2 and "of kind 'afm'" in swapped.output, swapped.output
    tuned = cli.invoke(app, ["tune-afm", str(d / "gfm.pt"), "--data", str(data)])
    assert tuned.exit_code == 2 and "tune-afm scores an AFM" in tuned.output, tuned.output
    nowhere = str(tmp_path / "none" / "result.json")  # refused before the work, not after it
    for command in (["eval", "models", "--data", str(data), "--affordance-only"], ["tune-afm", str(d / "afm.pt")]):
        late = cli.invoke(app, [*command, "--out", nowhere])
        assert late.exit_code == 2 and "there is no folder" in late.output, late.output


def test_eval_scenes_take_a_splits_objects_or_all_of_a_scene_directory(scenes):
    from afforddex_core.eval.model_eval import eval_scenes

    data, _ = scenes
    every, unseen = (eval_scenes(data, "open_set_a", o, 1) for o in ("all", "unseen"))
    names = [s["object"] for s in every]
    indexed = {s["object"] for s in json.loads((Path(data) / "index.json").read_text()) if s["grasps"] > 0}
    assert names == sorted(indexed) and {s["object"] for s in unseen} <= indexed  # all: every object, once
    assert all(s["scene"] == f"{s['object']}_s0" for s in every)  # each object's first scene
    assert eval_scenes(data, "open_set_a", "all", 2) == every[::2]
    other = eval_scenes(data, "open_set_a", "all", 2, offset=1)  # the half stride 2 leaves out
    assert other == every[1::2] and len(other) + len(every[::2]) == len(every)
    with pytest.raises(ValueError, match="offset must"):
        eval_scenes(data, "open_set_a", "all", 2, offset=2)
    with pytest.raises(ValueError, match="objects must be"):
        eval_scenes(data, "open_set_a", "train", 1)
    with pytest.raises(ValueError, match="holds no scene with grasps of open_set_a's unseen-category test objects"):
        eval_scenes(data, "open_set_a", "unseen", 1000, offset=999)  # none chosen: refused, not a NaN table


def test_method_and_split_names():
    assert [m.key for m in parse_methods("all")] == list(METHODS)
    assert [m.key for m in parse_methods("ddim, ours,ddim")] == ["ddim", "ours"]
    with pytest.raises(ValueError, match="unknown methods"):
        parse_methods("ours,best")
    assert parse_split("one-shot") == "one_shot_a" and parse_split("open_set_b") == "open_set_b"
    assert all(k in MODELS for m in METHODS.values() for k in m.models())
    assert model_path("afm", "open_set_a", Path("/nonexistent")).name == "afm.pt"  # the shipped one
    assert model_path("gfm_ddpm", "open_set_b", Path("/nonexistent")) is None


def test_ddpm_sampling_calls_the_network_five_times_as_often_as_flow_matching():
    """The same network: flow matching's 20 Euler steps against DDPM's 100 ancestral levels, each one network
    call (what each costs is measured by `afforddex bench stages`, which also times DDIM at 20 steps)."""
    flow = GraspFlow(GFMConfig()).eval()
    ddpm = GraspFlow(GFMConfig(objective="ddpm")).eval()
    assert sum(p.numel() for p in flow.parameters()) == sum(p.numel() for p in ddpm.parameters())
    points, aff = torch.rand(1, 512, 3) * 0.1, torch.rand(1, 512)
    text, direction = torch.randn(1, 384), torch.zeros(1, 6)

    def calls(net, sampler, steps) -> int:
        count, velocity = [0], net.velocity
        net.velocity = lambda *a: count.__setitem__(0, count[0] + 1) or velocity(*a)
        x, _ = net.sample(points, aff, text, direction, 8, steps, sampler=sampler)
        assert torch.isfinite(x).all() and x.shape == (8, 25)
        return count[0]

    assert (calls(flow, "euler", 20), calls(ddpm, "ddpm", None), calls(ddpm, "ddim", 20)) == (20, diffusion.LEVELS, 20)
    with pytest.raises(ValueError, match="samples with"):
        flow.sample(points, aff, text, direction, 2, sampler="ddpm")


def test_diffusion_schedule_and_samplers_recover_a_known_clean_sample():
    abar = diffusion.alpha_bar()
    assert abar[0] == 1 and abar[-1] < 1e-3 and bool((abar[1:] < abar[:-1]).all())
    target = torch.tensor([[0.3, -0.7, 0.1]])
    oracle = lambda x, t: target.expand_as(x)  # noqa: E731 - a perfect denoiser
    noise = torch.randn(4, 3, generator=torch.Generator().manual_seed(0))
    assert torch.allclose(diffusion.ddim_sample(oracle, noise, 10), target.expand(4, -1), atol=1e-5)
    assert torch.allclose(diffusion.ddpm_sample(oracle, noise), target.expand(4, -1), atol=1e-5)
    k = torch.tensor([1, 100])
    noisy = diffusion.add_noise(target.expand(2, -1), k, noise[:2])
    assert torch.allclose(noisy[0], target[0], atol=0.15) and not torch.allclose(noisy[1], target[0], atol=0.15)
