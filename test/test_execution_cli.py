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


def test_bench_ik_prints_the_rate_and_time():
    out = run("bench-ik", "--poses", "20")
    assert out.returncode == 0, out.stderr
    assert "solved within 1 mm and 1 deg" in out.stdout and "median" in out.stdout
