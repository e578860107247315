"""grasp_dispatch's stop: a stop the controller refuses (the arm keeps moving) is sent again, longer."""

from __future__ import annotations

import threading
import time

import pytest
from sensor_msgs.msg import JointState

from afforddex_ros.grasp_dispatch import GraspDispatch

NAMES = [f"joint_{i}" for i in range(1, 7)]


@pytest.fixture
def dispatch(ros_context):
    node = GraspDispatch()
    yield node
    node.destroy_node()


class FakeArm:
    """Feeds the node's latest arm state at 100 Hz: moving until `rest_after` stops were sent."""

    def __init__(self, node: GraspDispatch, rest_after: int | None, publish: bool = True) -> None:
        self.node, self.rest_after, self.publish = node, rest_after, publish
        self.stops: list[float] = []
        node._hold_arm = self._hold  # what the controller gets is all this test looks at
        self.running = True
        self.thread = threading.Thread(target=self._feed, daemon=True)
        self.thread.start()

    def _hold(self, stop_s: float = 0.08) -> float:
        self.stops.append(stop_s)
        return stop_s

    def _feed(self) -> None:
        while self.running:
            if self.publish:
                moving = self.rest_after is None or len(self.stops) < self.rest_after
                msg = JointState(name=NAMES, position=[0.0] * 6, velocity=[0.5 if moving else 0.0] * 6)
                msg.header.stamp = self.node.get_clock().now().to_msg()
                self.node.arm_state.set(msg, self.node._now())
            time.sleep(0.01)

    def close(self) -> None:
        self.running = False
        self.thread.join()


def _stop(node: GraspDispatch, arm: FakeArm) -> tuple[bool, list[float], float]:
    t0 = time.monotonic()
    try:
        rested = node._see_arm_to_rest(node._now(), node._hold_arm())
    finally:
        arm.close()
    return rested, arm.stops, time.monotonic() - t0


def test_a_stop_that_works_is_sent_once(dispatch):
    rested, stops, _ = _stop(dispatch, FakeArm(dispatch, rest_after=1))
    assert rested and stops == [0.08]


def test_a_refused_stop_is_sent_again_with_twice_the_time(dispatch):
    rested, stops, _ = _stop(dispatch, FakeArm(dispatch, rest_after=2))
    assert rested and stops == [0.08, 0.16]


def test_an_arm_that_never_stops_is_reported_after_three_stops(dispatch):
    rested, stops, seconds = _stop(dispatch, FakeArm(dispatch, rest_after=None))
    assert not rested and stops == [0.08, 0.16, 0.32]
    assert seconds < 0.08 + 0.16 + 0.32 + 3 * 0.3 + 1.0


def test_a_silent_arm_is_not_sent_more_stops(dispatch):
    rested, stops, seconds = _stop(dispatch, FakeArm(dispatch, rest_after=None, publish=False))
    assert not rested and stops == [0.08] and seconds < 2.0
