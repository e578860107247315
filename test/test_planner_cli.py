"""`afforddex plan` and `afforddex bench plan` as a user runs them; the planner's input checks."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from afforddex_core.arm.reachability import Verdict
from afforddex_core.model_files import shipped_dir
from afforddex_core.planner import GraspPlanner, PlanningError
from afforddex_core.planner_benchmark import mug_cloud

CLI = [sys.executable, "-m", "afforddex_ros.cli"]


def test_plan_prints_grasps_and_draws_a_png(tmp_path):
    cloud = tmp_path / "mug.npy"
    np.save(cloud, mug_cloud(4096, 0))
    png, js = tmp_path / "plan.png", tmp_path / "grasps.json"
    done = subprocess.run([*CLI, "plan", "--cloud", str(cloud), "--command", "use the mug by its handle", "--grasps",
                           "3", "--iterations", "10", "--png", str(png), "--json", str(js)],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout + done.stderr
    assert "instruction: use the mug by contacting the handle" in done.stdout
    assert done.stdout.count("\n   ") >= 3 and png.stat().st_size > 10_000 and js.exists()


def test_plan_refuses_bad_files_clearly(tmp_path):
    bad = tmp_path / "bad.npy"
    np.save(bad, np.zeros((10, 2)))
    done = subprocess.run([*CLI, "plan", "--cloud", str(bad), "--command", "lift the mug"], capture_output=True,
                          text=True, timeout=300)
    assert done.returncode == 2 and "N x 3" in done.stderr
    np.save(bad, mug_cloud(1024, 0))
    done = subprocess.run([*CLI, "plan", "--cloud", str(bad), "--command", "lift the mug", "--base-pose", "0,0,0"],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 2 and "--base-pose must be six" in done.stderr
    for extra, reason in ((["--png", str(bad / "plan.png")], f"there is no folder {bad}"),
                          (["--json", str(tmp_path)], "is a folder"),
                          (["--table-top-z", "nan"], "--table-top-z must be a finite height"),
                          (["--afm", str(shipped_dir() / "gfm.pt")], "swapped or of the wrong kind")):
        done = subprocess.run([*CLI, "plan", "--cloud", str(bad), "--command", "lift the mug", *extra],
                              capture_output=True, text=True, timeout=300)
        assert done.returncode == 2 and reason in done.stderr, (extra, done.stderr)


def test_plan_says_which_output_it_could_not_write_and_writes_the_others(tmp_path, monkeypatch):
    import json

    from typer.testing import CliRunner

    import afforddex_core.render.plan_png as plan_png
    from afforddex_ros.cli import app

    def disk_full(*_args, **_kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(plan_png, "plan_png", disk_full)
    cloud, js = tmp_path / "mug.npy", tmp_path / "grasps.json"
    np.save(cloud, mug_cloud(1024, 0))
    done = CliRunner().invoke(app, ["plan", "--cloud", str(cloud), "--command", "use the mug by its handle",
                                    "--grasps", "2", "--iterations", "2", "--png", str(tmp_path / "p.png"),
                                    "--json", str(js)])
    assert done.exit_code == 2 and "could not write" in done.output and "No space left" in done.output, done.output
    assert len(json.loads(js.read_text())) == 2 and "   1 " in done.output  # the grasps are printed and kept


def test_bench_plan_prints_stage_figures():
    done = subprocess.run([*CLI, "bench", "plan", "--calls", "2", "--grasps", "2", "--iterations", "5",
                           "--check-motion"], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout + done.stderr
    for stage in ("intention", "afm", "gfm", "optimize", "rank", "total"):
        assert stage in done.stdout
    assert "execution check in the ranking:" in done.stdout and "of 2 grasps executable" in done.stdout


@pytest.fixture(scope="module")
def planner() -> GraspPlanner:
    return GraspPlanner()


def test_planner_input_checks(planner):
    with pytest.raises(PlanningError, match="N x 3"):
        planner.prepare_cloud(np.zeros((5, 4, 3)))
    with pytest.raises(PlanningError, match="usable points"):
        planner.prepare_cloud(np.full((100, 3), np.inf))
    pts, notes = planner.prepare_cloud(np.concatenate([mug_cloud(5000, 1), np.full((3, 3), np.nan)]))
    assert pts.shape == (4096, 3) and any("NaN" in n for n in notes)
    with pytest.raises(PlanningError, match="neither a command nor an instruction"):
        planner.plan(mug_cloud(4096, 0))
    with pytest.raises(PlanningError, match="num_grasps"):
        planner.plan(mug_cloud(4096, 0), command="lift the mug", num_grasps=1000)


def test_grasps_the_arm_cannot_reach_are_ranked_last_and_counted(planner):
    """With a reachability check (the grasp_generation node passes the arm's), grasps that fail it come after
    every grasp that passes, whatever their other scores, and the result says how many."""
    cloud = mug_cloud(4096, 0)
    free = planner.plan(cloud, command="use the mug by its handle", num_grasps=6)
    assert free.success and all(g.reachable is None for g in free.grasps)
    left = {round(float(g.grasp.translation[1]), 6) for g in free.grasps if g.grasp.translation[1] > 0}
    assert 0 < len(left) < 6
    starts = []

    class RightHalf:  # "the arm reaches only the right half", with an open pre-shape
        def scene(self, _cloud, arm_q=None):
            starts.append(arm_q)
            return lambda pose, q: (Verdict("", 0.0 * q) if pose[1, 3] <= 0
                                  else Verdict("unreachable: the left half", 0.0 * q, "out of reach"))

    planner.reachability = RightHalf()
    measured = np.linspace(-0.5, 0.5, 6)
    try:
        checked = planner.plan(cloud, command="use the mug by its handle", num_grasps=6, arm_q=measured)
    finally:
        planner.reachability = None
    assert len(starts) == 1 and starts[0] is measured  # the check plans from the arm's measured joints
    verdicts = [g.reachable for g in checked.grasps]
    assert verdicts == sorted(verdicts, reverse=True), verdicts  # every True before every False
    assert (f"{len(left)} of 6 grasps cannot be executed by the arm (ranked last): {len(left)} out of reach"
            in checked.limitations)
    assert all(g.execution_note == ("" if g.reachable else "unreachable: the left half") for g in checked.grasps)
    assert all(g.execution_kind == ("" if g.reachable else "out of reach") for g in checked.grasps)
    assert all(np.all(g.pregrasp_joints == 0.0) for g in checked.grasps)  # the execution check's pre-shape
