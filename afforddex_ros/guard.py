"""Subscription callbacks that survive bad messages: rclpy ends the whole node when a callback raises, so an
unexpected error in one message is logged as an error naming it, and the node goes on with the next."""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import Any

from rclpy.node import Node


def guarded(node: Node, topic: str, callback: Callable[[Any], None]) -> Callable[[Any], None]:
    @functools.wraps(callback)
    def run(msg: Any) -> None:
        try:
            callback(msg)
        except Exception as exc:  # one bad message must not take the node down
            node.get_logger().error(f"{topic}: message dropped: {type(exc).__name__}: {exc}")

    return run
