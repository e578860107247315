"""Node `cloud_replay`: republish a rosbag2 bag with its original timing (times `rate`), optionally looping.

Messages go out as their recorded CDR bytes, so subscribers see exactly what was recorded.
"""

from __future__ import annotations

import time

from rclpy.duration import Duration
from rclpy.node import Node

from afforddex_core.perception.bags import BagError, read_messages
from afforddex_ros.msg_types import message_class
from afforddex_ros.node_main import run_node
from afforddex_ros.params import declare


class CloudReplay(Node):
    def __init__(self) -> None:
        super().__init__("cloud_replay")
        bag = declare(self, "bag", "", "Path of the rosbag2 bag (folder or .mcap) to replay")
        self.rate = declare(self, "rate", 1.0, "Playback speed factor", low=0.01, high=100.0)
        self.loop = declare(self, "loop", False, "Start over at the end")
        self.exit_when_done = declare(self, "exit_when_done", True, "End the node after the last message")
        wait_topics = declare(self, "wait_for_subscribers", [""],
                              "Hold playback until each of these topics has its subscribers", element=str)
        self.min_subscribers = declare(self, "min_subscribers", 1,
                                       "Subscribers each of those topics must have matched (the recorder counts)",
                                       low=1, high=1000)
        self.wait_timeout = declare(self, "wait_timeout_s", 30.0, "Longest wait for those subscribers (s)",
                                    low=0.0, high=3600.0)
        self.start_delay = declare(self, "start_delay_s", 1.0,
                                   "Pause before the first message, so subscribers finish matching (s)",
                                   low=0.0, high=60.0)
        topics = declare(self, "topics", [""], "Topics to replay (empty: all)", element=str)
        if not bag:
            raise ValueError("parameter 'bag' is required")
        wanted = [t for t in topics if t] or None
        try:
            self.messages = list(read_messages(bag, wanted))
        except BagError as exc:
            raise ValueError(str(exc)) from exc
        if not self.messages:
            raise ValueError(f"{bag} has no messages to replay")
        self.pubs = {}
        for topic, msgtype, _, _ in self.messages:
            if topic not in self.pubs:
                self.pubs[topic] = self.create_publisher(message_class(msgtype), topic, 50)
        self.wait_topics = [t for t in wait_topics if t]
        unknown = [t for t in self.wait_topics if t not in self.pubs]
        if unknown:
            raise ValueError(f"wait_for_subscribers names topics the bag does not have: {unknown}")
        self.waited_since = time.monotonic()
        self.index, self.start, self.finished = 0, None, False
        self.create_timer(0.002, self.on_tick)
        span = (self.messages[-1][2] - self.messages[0][2]) * 1e-9
        self.get_logger().info(f"replaying {len(self.messages)} messages on {len(self.pubs)} topics, "
                               f"{span:.1f} s at x{self.rate}")

    def on_tick(self) -> None:
        if self.start is None:
            ready = all(self.pubs[t].get_subscription_count() >= self.min_subscribers for t in self.wait_topics)
            if not ready and time.monotonic() - self.waited_since < self.wait_timeout:
                return
            self.start = time.monotonic() + self.start_delay
        if time.monotonic() < self.start:
            return
        t0 = self.messages[0][2]
        elapsed = (time.monotonic() - self.start) * self.rate
        while self.index < len(self.messages) and (self.messages[self.index][2] - t0) * 1e-9 <= elapsed:
            topic, _, _, raw = self.messages[self.index]
            self.pubs[topic].publish(raw)
            self.index += 1
        if self.index >= len(self.messages):
            if self.loop:
                self.index, self.start = 0, time.monotonic()
                return
            if not self.finished:
                self.finished = True
                self.get_logger().info(f"replay finished: {len(self.messages)} messages")
            if self.exit_when_done:
                # reliable writers resend what a reader missed; one destroyed at once loses it (a message
                # held back to the writer's next heartbeat never arrives): wait until every reader has all
                for topic, pub in self.pubs.items():
                    if pub.get_subscription_count() and not pub.wait_for_all_acked(Duration(seconds=5.0)):
                        self.get_logger().warning(f"{topic}: not every subscriber acknowledged every message")
                raise SystemExit(0)


def main(args: list[str] | None = None) -> int:
    return run_node(CloudReplay, args)


if __name__ == "__main__":
    raise SystemExit(main())
