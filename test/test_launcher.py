"""`afforddex launch`: separate processes, prefixed output, signals, deaths, respawn."""

from __future__ import annotations

import signal
from pathlib import Path

import numpy as np
import pytest
import yaml

from afforddex_core.launch import LaunchFileError, load_launch_file
from afforddex_core.launch.description import parse_launch
from ros_fixtures import PARAMS, driver, start_launch, wait_for


def alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().split(") ", 1)[1][0] != "Z"
    except FileNotFoundError:
        return False


def both_drivers():
    return [driver("mock_gen3_driver"), driver("mock_leap_driver")]


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
def test_signal_stops_every_child_and_leaves_none_behind(launch, sig):
    lp = launch(both_drivers())
    pids = wait_for(lambda: len(p := lp.child_pids()) == 2 and p, 20, "two children")
    wait_for(lambda: "mock LEAP hand ready" in lp.output() and "mock Gen3 ready" in lp.output(), 30, "nodes ready")
    assert len(set(pids.values()) | {lp.proc.pid}) == 3, "each node runs in its own process"
    assert lp.stop(sig) == 0
    for name, pid in pids.items():
        assert not alive(pid), f"{name} (pid {pid}) is still running after {sig.name}"
    out = lp.output()
    assert "[mock_gen3_driver] " in out and "[mock_leap_driver] " in out, "output is prefixed with node names"
    assert "all nodes stopped" in out


def test_children_die_with_a_killed_launcher(launch):
    lp = launch(both_drivers())
    pids = wait_for(lambda: len(p := lp.child_pids()) == 2 and p, 20, "two children")
    lp.stop(signal.SIGKILL)
    wait_for(lambda: not any(alive(p) for p in pids.values()), 15, "orphaned nodes to exit")


def test_an_unexpected_death_stops_the_launch_with_non_zero_status(launch):
    lp = launch([driver("mock_gen3_driver", fault_crash_after_s=1.0), driver("mock_leap_driver")])
    pids = wait_for(lambda: len(p := lp.child_pids()) == 2 and p, 20, "two children")
    code = lp.proc.wait(timeout=30)
    assert code != 0
    assert "mock_gen3_driver died unexpectedly with status 1" in lp.output()
    assert not any(alive(p) for p in pids.values())


def test_respawn_restarts_a_dying_node_up_to_its_limit(launch):
    node = driver("mock_leap_driver", fault_crash_after_s=0.5)
    node.update(respawn=True, respawn_delay_s=0.2, max_respawns=2)
    lp = launch([node])
    code = lp.proc.wait(timeout=60)
    out = lp.output()
    assert out.count("[launch] started mock_leap_driver") == 3, out
    assert "respawn 2" in out and code != 0


def test_exit_ends_launch_returns_that_nodes_status(launch):
    node = driver("mock_gen3_driver", fault_crash_after_s=0.5)
    node["exit_ends_launch"] = True
    lp = launch([node, driver("mock_leap_driver")])
    assert lp.proc.wait(timeout=30) == 1
    assert "mock_gen3_driver exited with status 1" in lp.output()


def test_remappings_and_inline_parameters_reach_the_node(launch, probe):
    from sensor_msgs.msg import JointState

    node = driver("mock_leap_driver", rate_hz=20.0)
    node["remappings"] = {"/leap_hand/joint_states": "/remapped/hand_states"}
    launch([node])
    probe.collect(JointState, "/remapped/hand_states")
    wait_for(lambda: len(probe.messages("/remapped/hand_states")) >= 10, 20, "states on the remapped topic")
    stamps = [m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec for m in probe.messages("/remapped/hand_states")]
    period = float(np.median(np.diff(stamps)))  # the median: one stalled tick on a loaded machine does not count
    assert abs(period - 0.05) < 0.01, f"inline rate_hz=20 should give 50 ms, got {period * 1e3:.1f} ms"


@pytest.mark.parametrize(
    "data, message",
    [
        ({}, "non-empty 'nodes' list"),
        ({"nodes": [{"name": "a"}]}, "'executable' must be a non-empty string"),
        ({"nodes": [{"name": "a", "executable": "x", "colour": 1}]}, "unknown keys"),
        ({"nodes": [{"name": "a", "executable": "x", "parameters": "missing.yaml"}]}, "does not exist"),
        ({"nodes": [{"name": "a", "executable": "x"}, {"name": "a", "executable": "y"}]}, "unique"),
        ({"nodes": [{"name": "a", "executable": "x", "remappings": ["a"]}]}, "'remappings'"),
        ({"nodes": [{"name": "a", "executable": "x", "max_respawns": -1}]}, "max_respawns"),
    ],
)
def test_malformed_launch_descriptions_are_refused_clearly(tmp_path: Path, data, message):
    with pytest.raises(LaunchFileError, match=message):
        parse_launch(data, tmp_path)


@pytest.mark.parametrize("text, message", [
    ("drv: [\n", "is not valid YAML"),
    ("drv:\n  rate_hz: 50.0\n", "section 'drv' needs a ros__parameters mapping"),
    ("- 1\n", "must map node names to sections"),
])
def test_a_parameter_file_rcl_could_not_read_is_refused_before_any_node_starts(tmp_path: Path, text, message):
    (tmp_path / "p.yaml").write_text(text)
    with pytest.raises(LaunchFileError, match=message):
        parse_launch({"nodes": [{"name": "drv", "executable": "x", "parameters": "p.yaml"}]}, tmp_path)


@pytest.mark.parametrize("sections, namespace, warned", [
    ({"drv": {}}, "", False), ({"/drv": {}}, "", False), ({"/**": {}}, "", False),
    ({"/arm": {"drv": {}}}, "arm", False),  # nested namespaces, as rcl reads them
    ({"/arm/drv": {}}, "arm", False),
    ({"drvv": {}}, "", True),  # a mistyped section: ROS would start the node without these values
    ({"/arm": {"drv": {}}}, "", True),
])
def test_a_parameter_file_without_the_nodes_section_is_named_at_launch(tmp_path: Path, sections, namespace, warned):
    def with_parameters(tree: dict) -> dict:
        return {k: (with_parameters(v) if v else {"ros__parameters": {"rate_hz": 50.0}}) for k, v in tree.items()}

    (tmp_path / "p.yaml").write_text(yaml.safe_dump(with_parameters(sections)))
    node = parse_launch({"nodes": [{"name": "drv", "executable": "x", "namespace": namespace,
                                    "parameters": "p.yaml"}]}, tmp_path).nodes[0]
    assert bool(node.warnings) == warned, node.warnings
    if warned:
        assert "has no section for this node" in node.warnings[0] and "'drv'" in node.warnings[0]


def test_the_launcher_says_which_parameter_file_misses_its_node(launch, tmp_path: Path):
    (tmp_path / "typo.yaml").write_text(yaml.safe_dump({"mock_leap_drivr": {"ros__parameters": {"rate_hz": 50.0}}}))
    entry = driver("mock_leap_driver")
    entry["parameters"] = [str(tmp_path / "typo.yaml")]
    lp = launch([entry])
    wait_for(lambda: "started mock_leap_driver" in lp.output(), 30, "the node's start")
    assert "[launch] warning: mock_leap_driver: parameter file" in lp.output()


def test_the_shipped_launch_file_parses():
    desc = load_launch_file(PARAMS.parents[1] / "launch" / "mock_hardware.yaml")
    assert [n.name for n in desc.nodes] == ["mock_gen3_driver", "mock_leap_driver"]
    assert all(n.parameter_files == (PARAMS.resolve(),) for n in desc.nodes)
    suite = load_launch_file(PARAMS.parents[1] / "launch" / "afforddex.yaml")
    assert [n.name for n in suite.nodes] == ["mock_gen3_driver", "mock_leap_driver", "intention", "affordance",
                                             "grasp_generation", "grasp_dispatch", "cloud_fusion",
                                             "robot_description"]
    assert suite.nodes[2].parameter_files == ((PARAMS.parent / "intention.yaml").resolve(),)
    twin = load_launch_file(PARAMS.parents[1] / "launch" / "afforddex.yaml", {"hardware": "twin"})
    assert [n.name for n in twin.nodes] == ["sim_world", "intention", "affordance", "grasp_generation",
                                            "grasp_dispatch", "cloud_fusion", "robot_description"]
    for arguments in ({}, {"hardware": "twin"}, {"hardware": "real"}):  # the shipped files reach every node
        assert not [n.warnings for n in load_launch_file(PARAMS.parents[1] / "launch" / "afforddex.yaml",
                                                         arguments).nodes if n.warnings]
    assert not [n.warnings for n in load_launch_file(PARAMS.parents[1] / "launch" / "demo.yaml").nodes if n.warnings]
    with pytest.raises(LaunchFileError, match="unknown launch arguments"):
        load_launch_file(PARAMS.parents[1] / "launch" / "afforddex.yaml", {"hardwar": "twin"})


def test_cli_reports_a_bad_launch_file(tmp_path: Path):
    import subprocess
    import sys

    bad = tmp_path / "bad.yaml"
    bad.write_text("nodes: [1, 2")
    res = subprocess.run([sys.executable, "-m", "afforddex_ros.cli", "launch", str(bad)], capture_output=True,
                         text=True, timeout=60)
    assert res.returncode == 2 and "not valid YAML" in res.stderr


ROBOT_KEYS = ("base_pose", "table_top_z", "approach_distance")  # where the arm and the table stand
READS_ROBOT = {"sim_world", "cloud_fusion", "affordance", "grasp_generation", "grasp_dispatch", "robot_description"}


def test_robot_placement_has_one_source_given_first_to_every_node_that_reads_it():
    root = PARAMS.parents[1]
    robot = (root / "params" / "robot.yaml").resolve()
    assert set(yaml.safe_load(robot.read_text())["/**"]["ros__parameters"]) == set(ROBOT_KEYS)
    for other in sorted((root / "params").glob("*.yaml")):
        if other.name != "robot.yaml":
            for node in (yaml.safe_load(other.read_text()) or {}).values():
                assert not set(ROBOT_KEYS) & set(node.get("ros__parameters", {})), f"{other.name} sets a robot key"
    for name, args in (("afforddex.yaml", {"hardware": "mock"}), ("afforddex.yaml", {"hardware": "twin"}),
                       ("demo.yaml", {})):
        desc = load_launch_file(root / "launch" / name, args)
        for node in desc.nodes:
            if node.executable in READS_ROBOT:
                assert node.parameter_files[:1] == (robot,), f"{name}: {node.name} lacks robot.yaml first"
    text = (root / "launch" / "afforddex.launch.py").read_text()
    for executable in READS_ROBOT:  # the ROS 2 launch file: each of these nodes has `robot` first
        block = text.split(f'executable="{executable}"', 1)[1].split("Node(", 1)[0]
        assert "parameters=[robot" in block, executable


def test_the_shipped_pip_suite_starts_every_node_and_stops_cleanly(probe, tmp_path):
    suite = load_launch_file(PARAMS.parents[1] / "launch" / "afforddex.yaml")
    lp = start_launch(PARAMS.parents[1] / "launch" / "afforddex.yaml", tmp_path / "suite.log")
    try:
        names = {n.name for n in suite.nodes}
        wait_for(lambda: names <= set(probe.node.get_node_names()) or lp.proc.poll() is not None, 120,
                 "every node of the suite in the ROS graph")
        assert lp.proc.poll() is None, lp.output()[-4000:]
        assert names <= set(probe.node.get_node_names()), lp.output()[-4000:]
    finally:
        code = lp.stop()
    assert code == 0, lp.output()[-4000:]
