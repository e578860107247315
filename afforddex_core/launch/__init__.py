"""The pip-route launcher: YAML launch descriptions, one process per node."""

from afforddex_core.launch.description import LaunchDescription, LaunchFileError, NodeSpec, load_launch_file
from afforddex_core.launch.process_group import Launcher

__all__ = ["LaunchDescription", "LaunchFileError", "Launcher", "NodeSpec", "load_launch_file"]
