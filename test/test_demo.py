"""The README's demo command: the end-to-end run (recorded frames -> PlanGrasp -> ExecuteGrasp on the twin)
lifts the mug and leaves its outputs; the drivers-only demo reports its tracking figures."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time
from pathlib import Path

from rosbags.rosbag2 import Reader

REPO = Path(__file__).resolve().parents[1]


def test_end_to_end_demo_lifts_the_mug(tmp_path):
    res = subprocess.run([sys.executable, "-m", "afforddex_ros.cli", "demo", "--out", str(tmp_path)], cwd=REPO,
                         capture_output=True, text=True, timeout=540)
    out = res.stdout + res.stderr
    runs = sorted(tmp_path.glob("run_*"))
    log = (runs[0] / "nodes.log").read_text()[-4000:] if runs and (runs[0] / "nodes.log").exists() else ""
    assert res.returncode == 0, out[-5000:] + "\n--- nodes.log ---\n" + log
    assert "object lifted: demo passed" in out and "instruction: 'lift the mug by contacting the handle'" in out
    report = json.loads((runs[0] / "report.json").read_text())
    print(json.dumps(report, indent=1))
    assert report["lifted"] and not report["error"] and report["instruction"]["part"] == "handle"
    assert {"afm", "gfm", "optimize"} <= set(report["planner_stages_s"])
    lifted = [a for a in report["attempts"] if a["lifted"]]
    assert len(lifted) == 1 and lifted[0]["executed"] and "object rose" in lifted[0]["message"]
    for png in ("affordance.png", "chosen_grasp.png"):
        assert (runs[0] / png).stat().st_size > 10_000
    with Reader(runs[0] / "run_mcap") as bag:  # the run's topics, readable as a rosbag2 MCAP bag
        counts = {c.topic: c.msgcount for c in bag.connections}
    for topic in ("/camera/depth/image_raw", "/afforddex/scene_cloud", "/afforddex/affordance",
                  "/afforddex/object_pose", "/joint_states", "/cmd_leap"):
        assert counts.get(topic, 0) > 0, counts


def test_drivers_demo_runs_and_passes():
    res = subprocess.run([sys.executable, "-m", "afforddex_ros.cli", "demo", "--drivers-only"], cwd=REPO,
                         capture_output=True, text=True, timeout=180)
    out = res.stdout + res.stderr
    assert res.returncode == 0, out[-5000:]
    assert "demo passed" in out and "max tracking error during motion" in out
    assert "[mock_gen3_driver]" in out and "[mock_leap_driver]" in out
    assert "all nodes stopped" in out


def test_a_demo_stopped_by_sigterm_stops_its_nodes_and_writes_its_report(tmp_path):
    """A stopped demo (Ctrl-C, SIGTERM from a process manager) ends with the shell's code for the signal, its nodes
    stopped and its report written (before: rclpy shut its context under the running steps, a traceback ended it and
    the report was lost)."""
    demo = subprocess.Popen([sys.executable, "-m", "afforddex_ros.cli", "demo", "--out", str(tmp_path)], cwd=REPO,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    def children() -> list[int]:
        ps = subprocess.run(["ps", "-o", "pid=", "--ppid", str(demo.pid)], capture_output=True, text=True).stdout
        return [int(p) for p in ps.split()]

    deadline = time.monotonic() + 120
    while len(children()) < 6 and time.monotonic() < deadline and demo.poll() is None:  # the suite's nodes started
        time.sleep(0.2)
    pids = children()
    assert len(pids) >= 6, pids
    time.sleep(2.0)  # the nodes are loading their models: a stop must reach them there too
    demo.send_signal(signal.SIGTERM)
    out = demo.communicate(timeout=120)[0]
    assert demo.returncode == 128 + signal.SIGTERM, out[-5000:]
    assert "demo failed: stopped by SIGTERM" in out, out[-5000:]
    report = json.loads((next(tmp_path.glob("run_*")) / "report.json").read_text())
    assert report["error"] == "stopped by SIGTERM" and not report["lifted"]
    alive = [p for p in pids if Path(f"/proc/{p}").exists()]
    assert not alive, f"nodes left running: {alive}"
