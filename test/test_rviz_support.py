"""What RViz users get: the robot_description node (URDF in the world, merged joint states for
robot_state_publisher), the affordance cloud's RGB8 colours, and the package's RViz configuration."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import yaml
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from afforddex_core.robots.gen3_leap import GEN3_LEAP
from afforddex_core.viewer.colours import affordance_colours
from afforddex_ros.planner_msgs import affordance_cloud, affordance_from_cloud
from afforddex_ros.pointcloud import from_pointcloud2
from ros_fixtures import driver, wait_for

REPO = Path(__file__).resolve().parents[1]
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)


def test_robot_description_node_publishes_the_urdf_and_merged_states(probe, launch):
    probe.collect(String, "/robot_description", LATCHED)
    probe.collect(JointState, "/afforddex/robot_joint_states")
    launch([driver("mock_gen3_driver"), driver("mock_leap_driver"),
            driver("robot_description", base_pose=[-0.55, 0.1, 0.0, 0.0, 0.0, 0.3])], name="rviz")
    wait_for(lambda: probe.messages("/robot_description") and len(probe.messages("/afforddex/robot_joint_states")) > 5,
             90, "the URDF and merged joint states")
    urdf = ET.fromstring(probe.messages("/robot_description")[-1].data)
    root = urdf.find("joint[@name='world_to_base']")
    assert root.find("parent").get("link") == "world" and root.find("child").get("link") == "base_link"
    assert root.find("origin").get("xyz").split()[:2] == ["-0.55", "0.1"]
    moving = {j.get("name") for j in urdf.findall("joint") if j.get("type") != "fixed"}
    names = [j.name for j in GEN3_LEAP.actuated_joints]
    assert moving == set(names) and len(names) == 22
    state = probe.messages("/afforddex/robot_joint_states")[-1]
    assert list(state.name) == names and np.all(np.isfinite(state.position))


def test_affordance_cloud_carries_rviz_rgb8_colours():
    a = np.linspace(0.0, 1.0, 50, dtype=np.float32)
    msg = affordance_cloud(np.random.default_rng(0).normal(size=(50, 3)).astype(np.float32), a, "world")
    assert [f.name for f in msg.fields] == ["x", "y", "z", "affordance", "rgb"]
    packed = from_pointcloud2(msg, ["rgb"])[:, 0].view(np.uint32)
    rgb = np.stack([(packed >> 16) & 255, (packed >> 8) & 255, packed & 255], 1)
    assert np.array_equal(rgb, affordance_colours(a))
    assert np.allclose(affordance_from_cloud(msg)[1], a)


def test_rviz_config_shows_robot_cloud_affordance_and_grasps():
    cfg = yaml.safe_load((REPO / "rviz" / "afforddex.rviz").read_text())
    manager = cfg["Visualization Manager"]
    assert manager["Global Options"]["Fixed Frame"] == "world"
    topics = {d["Class"].split("/")[-1]: d.get("Topic", d.get("Description Topic", {})).get("Value")
              for d in manager["Displays"] if "Topic" in d or "Description Topic" in d}
    assert topics["RobotModel"] == "/robot_description" and topics["MarkerArray"] == "/afforddex/grasp_markers"
    clouds = [d for d in manager["Displays"] if d["Class"].endswith("PointCloud2")]
    assert {d["Topic"]["Value"] for d in clouds} == {"/afforddex/scene_cloud", "/afforddex/affordance"}
    assert next(d for d in clouds if d["Topic"]["Value"] == "/afforddex/affordance")["Color Transformer"] == "RGB8"
