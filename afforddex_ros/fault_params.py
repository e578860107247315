"""The fault-injection parameters shared by the mock drivers."""

from __future__ import annotations

from rclpy.node import Node

from afforddex_core.control.faults import FaultClock, FaultConfig
from afforddex_ros.params import declare


def declare_faults(node: Node) -> FaultConfig:
    big = 1e6
    return FaultConfig(
        silence_after_s=declare(node, "fault_silence_after_s", -1.0,
                                "Stop publishing states this many seconds after start (-1 = never)", low=-1.0, high=big),
        freeze_after_s=declare(node, "fault_freeze_after_s", -1.0,
                               "Stop moving (keep publishing) after this many seconds (-1 = never)", low=-1.0, high=big),
        crash_after_s=declare(node, "fault_crash_after_s", -1.0,
                              "Exit with status 1 after this many seconds (-1 = never)", low=-1.0, high=big),
        noise_std=declare(node, "fault_noise_std", 0.0, "Gaussian noise on published positions (rad)", low=0.0, high=1.0),
        seed=declare(node, "fault_seed", 0, "Seed of the noise generator", low=0, high=2**31 - 1),
    )


def crash_if_due(node: Node, faults: FaultClock, elapsed: float) -> None:
    """End the node with status 1 once the crash fault is due (run_node turns this into the exit code)."""
    if faults.crashed(elapsed):
        node.get_logger().error("fault injection: crashing")
        raise SystemExit(1)
