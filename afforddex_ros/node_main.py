"""The shared main loop of every AffordDex node: init, spin, clean shutdown."""

from __future__ import annotations

import sys
import threading
from collections.abc import Callable

import rclpy
from rclpy.executors import ExternalShutdownException, MultiThreadedExecutor, SingleThreadedExecutor
from rclpy.node import Node

from afforddex_ros.params import warn_unknown_parameters
from afforddex_ros.stop_signals import rclpy_init_without_signals, stop_signals

SPIN_PERIOD_S = 0.1  # how soon a stop signal is seen while the node spins


def run_node(factory: Callable[[], Node], args: list[str] | None = None, threads: int = 1) -> int:
    """Create the node, spin until SIGINT/SIGTERM or an exit request, and shut down cleanly.

    `threads` > 1 spins a multi-threaded executor (nodes with long-running action goals). A parameter given to the
    node that it does not have (a typo) is named in a warning: ROS itself ignores it silently. On a stop signal the
    node's `on_stop_signal()`, if it has one, runs while the node can still publish (grasp_dispatch holds a moving
    arm there); rclpy's own handlers would shut the context down first. A signal while the node is being made
    (a model loading, a graph compiling) interrupts that at once."""
    try:
        rclpy_init_without_signals(sys.argv if args is None else args)
    except Exception as exc:  # rcl refuses the arguments (a parameter file it cannot parse, a bad remapping): say so
        print(f"fatal: {type(exc).__name__}: {exc}", file=sys.stderr, flush=True)
        return 2
    stopping = threading.Event()
    spinning = threading.Event()

    def on_signal(_signum: int) -> None:
        if not spinning.is_set():
            raise KeyboardInterrupt  # still starting: nothing to hand over, stop now
        stopping.set()

    node = None
    code = 0
    with stop_signals(on_signal):
        try:
            node = factory()
            warn_unknown_parameters(node)
            executor = MultiThreadedExecutor(num_threads=threads) if threads > 1 else SingleThreadedExecutor()
            executor.add_node(node)
            spinning.set()
            while rclpy.ok() and not stopping.is_set():
                executor.spin_once(timeout_sec=SPIN_PERIOD_S)
            if stopping.is_set() and hasattr(node, "on_stop_signal"):
                node.on_stop_signal()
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
