"""ROS workstation route: `ros2 launch afforddex afforddex.launch.py use_mock_hardware:=true [use_twin:=true]`."""

import os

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
    mock_only = IfCondition(PythonExpression(["'", use_mock, "' == 'true' and '", use_twin, "' != 'true'"]))
    return LaunchDescription([
        DeclareLaunchArgument(
            "use_mock_hardware", default_value="true",
            description="Start the mock Gen3 and LEAP drivers instead of talking to the real robot"),
        DeclareLaunchArgument(
            "use_twin", default_value="false",
            description="Start the MuJoCo twin (sim_world) instead of the mock drivers"),
        DeclareLaunchArgument(
            "intention_backend", default_value="rule",
            description="rule (offline parser) or mllm (OpenAI-compatible server; see params/intention.yaml)"),
        Node(package="afforddex", executable="mock_gen3_driver", name="mock_gen3_driver",
             parameters=[os.path.join(params, "mock_hardware.yaml")], output="screen", condition=mock_only),
        Node(package="afforddex", executable="mock_leap_driver", name="mock_leap_driver",
             parameters=[os.path.join(params, "mock_hardware.yaml")], output="screen", condition=mock_only),
        Node(package="afforddex", executable="sim_world", name="sim_world",
             parameters=[os.path.join(params, "twin.yaml")], output="screen", condition=IfCondition(use_twin)),
        Node(package="afforddex", executable="intention", name="intention", output="screen",
             parameters=[os.path.join(params, "intention.yaml"),
                         {"backend": LaunchConfiguration("intention_backend")}]),
        Node(package="afforddex", executable="affordance", name="affordance", output="screen",
             parameters=[os.path.join(params, "planner.yaml")]),
        Node(package="afforddex", executable="grasp_generation", name="grasp_generation", output="screen",
             parameters=[os.path.join(params, "planner.yaml")]),
        Node(package="afforddex", executable="grasp_dispatch", name="grasp_dispatch", output="screen",
             parameters=[os.path.join(params, "grasp_dispatch.yaml")]),
    ])
