"""ROS workstation route: `ros2 launch afforddex afforddex.launch.py use_mock_hardware:=true`."""

import os

from ament_index_python.packages import get_package_share_directory
from launch.actions import DeclareLaunchArgument
from launch.conditions import IfCondition
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from launch import LaunchDescription


def generate_launch_description() -> LaunchDescription:
    share = get_package_share_directory("afforddex")
    mock_params = os.path.join(share, "params", "mock_hardware.yaml")
    intention_params = os.path.join(share, "params", "intention.yaml")
    use_mock = LaunchConfiguration("use_mock_hardware")
    return LaunchDescription([
        DeclareLaunchArgument(
            "use_mock_hardware", default_value="true",
            description="Start the mock Gen3 and LEAP drivers instead of talking to the real robot"),
        Node(package="afforddex", executable="mock_gen3_driver", name="mock_gen3_driver",
             parameters=[mock_params], output="screen", condition=IfCondition(use_mock)),
        Node(package="afforddex", executable="mock_leap_driver", name="mock_leap_driver",
             parameters=[mock_params], output="screen", condition=IfCondition(use_mock)),
        DeclareLaunchArgument(
            "intention_backend", default_value="rule",
            description="rule (offline parser) or mllm (OpenAI-compatible server; see params/intention.yaml)"),
        Node(package="afforddex", executable="intention", name="intention", output="screen",
             parameters=[intention_params, {"backend": LaunchConfiguration("intention_backend")}]),
    ])
