"""The standard launch file for ROS workstations (needs launch_ros, which has no PyPI wheel)."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

LAUNCH_FILE = Path(__file__).resolve().parents[1] / "launch" / "afforddex.launch.py"

ALWAYS = {"intention", "affordance", "grasp_generation", "grasp_dispatch", "cloud_fusion", "robot_description",
          "robot_state_publisher"}
SKIP_REASON = "launch_ros is not importable here (no PyPI wheel); this test runs on a ROS 2 Jazzy workstation"


def test_launch_description_declares_use_mock_hardware_and_both_drivers():
    pytest.importorskip("launch_ros", reason=SKIP_REASON)
    from launch.actions import DeclareLaunchArgument
    from launch_ros.actions import Node

    from launch import LaunchContext

    spec = importlib.util.spec_from_file_location("afforddex_launch", LAUNCH_FILE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    desc = module.generate_launch_description()
    args = [e for e in desc.entities if isinstance(e, DeclareLaunchArgument)]
    assert [a.name for a in args] == ["use_mock_hardware", "use_twin", "rviz", "twin_params", "intention_backend"]
    nodes = [e for e in desc.entities if isinstance(e, Node)]
    assert {n.node_executable for n in nodes} == {"mock_gen3_driver", "mock_leap_driver", "sim_world", *ALWAYS, "rviz2"}

    def started(**launch_args) -> set[str]:
        context = LaunchContext()
        context.launch_configurations.update({"use_mock_hardware": "true", "use_twin": "false", "rviz": "false",
                                              **launch_args})
        return {n.node_executable for n in nodes if n.condition is None or n.condition.evaluate(context)}

    assert started() == {"mock_gen3_driver", "mock_leap_driver", *ALWAYS}
    assert started(use_twin="true") == {"sim_world", *ALWAYS}
    assert started(use_mock_hardware="false") == ALWAYS
    assert started(rviz="true") == {"mock_gen3_driver", "mock_leap_driver", *ALWAYS, "rviz2"}


def test_launch_file_is_valid_python():
    compile(LAUNCH_FILE.read_text(), str(LAUNCH_FILE), "exec")
