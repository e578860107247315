"""Perception commands: make-demo-bag, replay, record, bench-fusion."""

from __future__ import annotations

import signal
import subprocess
import sys
import time

from afforddex_core.perception.bags import read_messages
from ros_fixtures import wait_for


def cli(*args: str, timeout: float = 300) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "afforddex_ros.cli", *args], capture_output=True, text=True,
                          timeout=timeout)


def test_make_demo_bag_refuses_to_overwrite(tmp_path):
    assert cli("make-demo-bag", str(tmp_path / "demo")).returncode == 0
    res = cli("make-demo-bag", str(tmp_path / "demo"))
    assert res.returncode == 2 and "exists" in res.stderr


def test_replay_of_a_non_bag_is_a_clear_error(tmp_path):
    (tmp_path / "x.mcap").write_bytes(b"garbage")
    res = cli("replay", str(tmp_path / "x.mcap"))
    assert res.returncode == 2 and "not a readable rosbag2 bag" in res.stderr


def test_record_what_replay_publishes(tmp_path):
    demo = tmp_path / "demo"
    assert cli("make-demo-bag", str(demo)).returncode == 0
    rec = subprocess.Popen([sys.executable, "-m", "afforddex_ros.cli", "record", str(tmp_path / "rec"), "--topic",
                            "/afforddex/command", "--topic", "/joint_states", "--duration", "9"],
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    time.sleep(3.0)  # the recorder discovers topics as they appear
    play = subprocess.Popen([sys.executable, "-m", "afforddex_ros.cli", "replay", str(demo), "--rate", "2.0"],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    assert play.wait(timeout=60) == 0, play.stdout.read()
    out, _ = rec.communicate(timeout=60)
    assert rec.returncode == 0, out
    msgs = wait_for(lambda: list(read_messages(tmp_path / "rec")), 5, "recorded messages")
    joints = [m for m in msgs if m[0] == "/joint_states"]
    assert len(joints) > 50, out  # the first few may pass while the recorder discovers the topic
    originals = {raw for topic, _, _, raw in read_messages(demo) if topic == "/joint_states"}
    assert all(raw in originals for _, _, _, raw in joints), "recorded messages must be the replayed bytes"


def _recording_of_a_replay(tmp_path, rate: float) -> subprocess.Popen:
    """`afforddex record` of /joint_states, still running, after the demo bag was replayed into it."""
    demo = tmp_path / "demo"
    assert cli("make-demo-bag", str(demo)).returncode == 0
    rec = subprocess.Popen([sys.executable, "-m", "afforddex_ros.cli", "record", str(tmp_path / "rec"), "--topic",
                            "/joint_states"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    time.sleep(3.0)  # the recorder discovers the topic as it appears
    play = cli("replay", str(demo), "--rate", str(rate), timeout=60)
    assert play.returncode == 0, play.stderr
    return rec


def test_a_recording_stopped_by_sigterm_is_closed_and_replays(tmp_path):
    """A process manager or `timeout` stops with SIGTERM: the bag must still get its metadata (it hung before)."""
    rec = _recording_of_a_replay(tmp_path, 4.0)
    rec.send_signal(signal.SIGTERM)
    out, _ = rec.communicate(timeout=30)
    assert rec.returncode == 0, out
    assert (tmp_path / "rec" / "metadata.yaml").is_file(), out
    assert len([m for m in read_messages(tmp_path / "rec") if m[0] == "/joint_states"]) > 10, out


def test_a_killed_recording_is_recovered_by_recover_bag(tmp_path):
    """SIGKILL (or a power cut) leaves no metadata.yaml and the open chunk unwritten. The recorder puts its messages
    on disk every second, so even small ones (joint states: 1 MB would be half a minute of them) survive, and
    recover-bag saves them."""
    rec = _recording_of_a_replay(tmp_path, 2.0)
    time.sleep(2.0)  # past the next flush
    rec.kill()
    rec.communicate(timeout=30)
    assert not (tmp_path / "rec" / "metadata.yaml").exists()
    refused = cli("replay", str(tmp_path / "rec"))
    assert refused.returncode == 2 and "afforddex recover-bag" in refused.stderr, refused.stderr
    res = cli("recover-bag", str(tmp_path / "rec"))
    assert res.returncode == 0 and "recovered" in res.stdout, res.stdout + res.stderr
    joints = [m for m in read_messages(tmp_path / "rec_recovered") if m[0] == "/joint_states"]
    assert len(joints) > 50, res.stdout  # the demo bag has 109; the first may pass during discovery


def test_bench_fusion_prints_its_figures():
    res = cli("bench-fusion", "--repeats", "3")
    assert res.returncode == 0, res.stderr
    assert "fused 5 frames (640x480) into 4096 points" in res.stdout and "median" in res.stdout
