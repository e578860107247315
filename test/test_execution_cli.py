"""`afforddex make-grasp`, `execute`, `bench-ik`: the user's quick checks without ROS."""

from __future__ import annotations

import json
import subprocess
import sys

CLI = [sys.executable, "-m", "afforddex_ros.cli"]


def run(*args: str, timeout: float = 300) -> subprocess.CompletedProcess:
    return subprocess.run([*CLI, *args], capture_output=True, text=True, timeout=timeout)


def test_make_grasp_then_execute_lifts_the_box(tmp_path):
    grasp = tmp_path / "box.json"
    made = run("make-grasp", str(grasp), "--kind", "box", "--size", "0.034,0.034,0.08")
    assert made.returncode == 0, made.stderr
    data = json.loads(grasp.read_text())
    assert data["object"]["kind"] == "box" and len(data["joint_positions"]) == 16
    done = run("execute", str(grasp))
    assert done.returncode == 0, done.stdout + done.stderr
    for phase in ("approach", "pregrasp", "grasp", "squeeze", "lift"):
        assert phase in done.stdout
    assert "object LIFTED" in done.stdout and "real time" in done.stdout


def test_execute_reports_bad_files_clearly(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text('{"wrist_pose": {"position": [0, 0]}}')
    out = run("execute", str(bad))
    assert out.returncode == 2 and "not a usable grasp file" in out.stderr


def test_make_grasp_refuses_an_unknown_kind_and_a_position_that_is_not_a_number(tmp_path):
    out = run("make-grasp", str(tmp_path / "g.json"), "--kind", "blob")
    assert out.returncode == 2 and "unknown object kind 'blob'; known: box, cylinder, mug" in out.stderr, out.stderr
    out = run("make-grasp", str(tmp_path / "g.json"), "--xy", "nan,0")
    assert out.returncode == 2 and "must be finite numbers" in out.stderr, out.stderr
    assert not (tmp_path / "g.json").exists()


def test_bench_ik_prints_the_rate_and_time():
    out = run("bench-ik", "--poses", "20")
    assert out.returncode == 0, out.stderr
    assert "solved within 1 mm and 1 deg" in out.stdout and "median" in out.stdout


def test_execute_plan_replays_each_grasp_on_a_fresh_twin(tmp_path):
    """A plan of three grasps of a box: the constructed one lifts it, the same pose with the hand open does not,
    and one far out of the arm's reach is refused by the execution check before any motion."""
    import numpy as np

    from afforddex_core.sim.grasps import construct_grasp
    from afforddex_core.sim.objects import SimObject
    from afforddex_core.viewer.plan_file import plan_from_hands, save_plan

    box = SimObject("box", (0.034, 0.034, 0.08))
    goal = construct_grasp(box)[0].goal
    palm = goal.world_from_palm
    far = palm[:3, 3] + np.array([1.5, 0.0, 0.0])
    rng = np.random.default_rng(0)
    cloud = rng.uniform(-1.0, 1.0, (2048, 3)) * np.array(box.size) + box.start_position  # the box's volume
    hands = [(palm[:3, :3], palm[:3, 3], goal.hand_q), (palm[:3, :3], palm[:3, 3], np.zeros(16)),
             (palm[:3, :3], far, goal.hand_q)]
    path = tmp_path / "plan.npz"
    save_plan(path, plan_from_hands(cloud, np.ones(len(cloud)), hands, [1.0, 0.5, 0.0], "lift the box"))
    out = run("execute-plan", str(path), "--kind", "box", "--size", "0.034,0.034,0.08")
    assert out.returncode == 0, out.stdout + out.stderr
    lines = out.stdout.splitlines()
    assert "grasp   1" in lines[0] and "LIFTED" in lines[0], out.stdout
    assert "grasp   2" in lines[1] and "not lifted" in lines[1], out.stdout
    assert "grasp   3" in lines[2] and "refused by the execution check" in lines[2] and "reach" in lines[2], out.stdout
    assert "1 of 2 executed grasps lifted the box (1 refused by the execution check)" in out.stdout
    none = run("execute-plan", str(path), "--kind", "box", "--size", "0.034,0.034,0.08", "--grasps", "2",
               "--xy", "0.3,0.3")  # the box elsewhere: nothing lifts, and the exit status says so
    assert none.returncode == 1 and "0 of 2 executed grasps lifted" in none.stdout, none.stdout + none.stderr
    bad = run("execute-plan", str(tmp_path / "missing.npz"))
    assert bad.returncode == 2 and "error" in bad.stderr
