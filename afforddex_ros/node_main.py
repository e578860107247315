"""The shared main loop of every AffordDex node: init, spin, clean shutdown."""

from __future__ import annotations

import sys
from collections.abc import Callable

import rclpy
from rclpy.executors import ExternalShutdownException, MultiThreadedExecutor
from rclpy.node import Node

from afforddex_ros.params import warn_unknown_parameters


def run_node(factory: Callable[[], Node], args: list[str] | None = None, threads: int = 1) -> int:
    """Create the node, spin until SIGINT/SIGTERM or an exit request, and shut down cleanly.
    `threads` > 1 spins a multi-threaded executor (nodes with long-running action goals). A parameter given
    to the node that it does not have (a typo) is named in a warning: ROS itself ignores it silently."""
    try:
        rclpy.init(args=sys.argv if args is None else args)
    except Exception as exc:  # rcl refuses the arguments (a parameter file it cannot parse, a bad remapping): say so
        print(f"fatal: {type(exc).__name__}: {exc}", file=sys.stderr, flush=True)
        return 2
    node = None
    code = 0
    try:
        node = factory()
        warn_unknown_parameters(node)
        if threads > 1:
            executor = MultiThreadedExecutor(num_threads=threads)
            executor.add_node(node)
            executor.spin()
        else:
            rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except SystemExit as exc:  # a node may end itself (fault injection, fatal config)
        code = int(exc.code) if isinstance(exc.code, int) else 1
    except Exception as exc:  # configuration errors: say what, exit non-zero
        print(f"fatal: {type(exc).__name__}: {exc}", file=sys.stderr, flush=True)
        code = 2
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return code
