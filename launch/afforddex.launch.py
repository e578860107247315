"""ROS workstation route: `ros2 launch afforddex afforddex.launch.py use_mock_hardware:=true [use_twin:=true]
[rviz:=true]`. robot_state_publisher (from the ROS installation) turns the robot_description node's merged
joint states into TF; rviz2 opens the package's configuration."""

import os

import yaml
from ament_index_python.packages import get_package_share_directory
from launch.actions import DeclareLaunchArgument
from launch.conditions import IfCondition
from launch.substitutions import LaunchConfiguration, PythonExpression
from launch_ros.actions import Node

from launch import LaunchDescription


def generate_launch_description() -> LaunchDescription:
    share = get_package_share_directory("afforddex")
    params = os.path.join(share, "params")
    use_mock = LaunchConfiguration("use_mock_hardware")
    use_twin = LaunchConfiguration("use_twin")
    rviz = LaunchConfiguration("rviz")
    robot = os.path.join(params, "robot.yaml")  # where the arm and the table stand: first for every node
    with open(robot) as f:  # robot_state_publisher's URDF needs the base pose at launch
        base = yaml.safe_load(f)["/**"]["ros__parameters"]["base_pose"]
    from afforddex_ros.robot_description_node import robot_urdf

    mock_only = IfCondition(PythonExpression(["'", use_mock, "' == 'true' and '", use_twin, "' != 'true'"]))
    return LaunchDescription([
        DeclareLaunchArgument(
            "use_mock_hardware", default_value="true",
            description="Start the mock Gen3 and LEAP drivers instead of talking to the real robot"),
        DeclareLaunchArgument(
            "use_twin", default_value="false",
            description="Start the MuJoCo twin (sim_world) instead of the mock drivers"),
        DeclareLaunchArgument("rviz", default_value="false", description="Start rviz2 with the AffordDex view"),
        DeclareLaunchArgument("twin_params", default_value=os.path.join(params, "twin.yaml"),
                              description="The twin's parameter file (params/twin_demo.yaml: the demo bag's mug)"),
        DeclareLaunchArgument(
            "intention_backend", default_value="rule",
            description="rule (offline parser) or mllm (OpenAI-compatible server; see params/intention.yaml)"),
        Node(package="afforddex", executable="mock_gen3_driver", name="mock_gen3_driver",
             parameters=[os.path.join(params, "mock_hardware.yaml")], output="screen", condition=mock_only),
        Node(package="afforddex", executable="mock_leap_driver", name="mock_leap_driver",
             parameters=[os.path.join(params, "mock_hardware.yaml")], output="screen", condition=mock_only),
        Node(package="afforddex", executable="sim_world", name="sim_world",
             parameters=[robot, LaunchConfiguration("twin_params")], output="screen", condition=IfCondition(use_twin)),
        Node(package="afforddex", executable="intention", name="intention", output="screen",
             parameters=[os.path.join(params, "intention.yaml"),
                         {"backend": LaunchConfiguration("intention_backend")}]),
        Node(package="afforddex", executable="affordance", name="affordance", output="screen",
             parameters=[robot, os.path.join(params, "planner.yaml")]),
        Node(package="afforddex", executable="grasp_generation", name="grasp_generation", output="screen",
             parameters=[robot, os.path.join(params, "planner.yaml")]),
        Node(package="afforddex", executable="grasp_dispatch", name="grasp_dispatch", output="screen",
             parameters=[robot, os.path.join(params, "grasp_dispatch.yaml")]),
        Node(package="afforddex", executable="cloud_fusion", name="cloud_fusion", output="screen",
             parameters=[robot]),
        Node(package="afforddex", executable="robot_description", name="robot_description", output="screen",
             parameters=[robot]),
        Node(package="robot_state_publisher", executable="robot_state_publisher", name="robot_state_publisher",
             output="screen", parameters=[{"robot_description": robot_urdf(base)}],
             remappings=[("joint_states", "/afforddex/robot_joint_states")]),
        Node(package="rviz2", executable="rviz2", name="rviz2", output="screen", condition=IfCondition(rviz),
             arguments=["-d", os.path.join(share, "rviz", "afforddex.rviz")]),
    ])
