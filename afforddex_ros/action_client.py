"""An action client that can be used from any thread, and a handshake that tells when its server can answer.

Two ways a goal's reply goes missing, both seen on a loaded 2-core machine:
1. rclpy 7.1 (Jazzy) records a request's sequence number only after the send returns; an executor thread that
   takes the reply in between drops it ("Ignoring unexpected goal response") and the future never completes.
   `ThreadSafeActionClient` holds a lock over each send and makes the reply's handling wait for it.
2. Fast DDS drops a reply that the server sends before it has matched this client's reply reader (the server
   waits 100 ms, then logs "client will not receive response"); `wait_for_server` only says that this side has
   matched. `wait_until_answered` asks for the result of an unknown goal, which a server answers at once without
   starting anything, until one reply arrives: by then the server has matched the client's endpoints (the goal
   endpoints are announced before the result endpoints).
"""

from __future__ import annotations

import os
import threading
import time
from typing import Any

from rclpy.action import ActionClient
from rclpy.action.client import ClientGoalHandle
from rclpy.task import Future
from unique_identifier_msgs.msg import UUID


class ThreadSafeActionClient(ActionClient):
    """rclpy's ActionClient whose send-goal, cancel and get-result requests may come from any thread."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        self._send_lock = threading.RLock()
        super().__init__(*args, **kwargs)

    def send_goal_async(self, goal: Any, feedback_callback: Any = None, goal_uuid: Any = None) -> Future:
        with self._send_lock:
            return super().send_goal_async(goal, feedback_callback=feedback_callback, goal_uuid=goal_uuid)

    def _cancel_goal_async(self, goal_handle: ClientGoalHandle) -> Future:
        with self._send_lock:
            return super()._cancel_goal_async(goal_handle)

    def _get_result_async(self, goal_handle: ClientGoalHandle) -> Future:
        with self._send_lock:
            return super()._get_result_async(goal_handle)

    async def execute(self, taken_data: Any) -> None:
        with self._send_lock:  # a send under way has recorded its sequence number once this lock is free
            pass
        await super().execute(taken_data)

    def wait_until_answered(self, timeout_sec: float, attempt_s: float = 0.5) -> bool:
        """True once the server has answered one get-result request for an unknown goal (it answers STATUS_UNKNOWN
        and starts nothing), False when none came within `timeout_sec`. Needs the node spun by another thread."""
        deadline = time.monotonic() + timeout_sec
        if not self.wait_for_server(timeout_sec=timeout_sec):
            return False
        while time.monotonic() < deadline:
            unknown = ClientGoalHandle(self, UUID(uuid=list(os.urandom(16))), _NOT_ACCEPTED)
            done = threading.Event()
            future = self._get_result_async(unknown)
            future.add_done_callback(lambda _, answered=done: answered.set())
            if done.wait(min(attempt_s, max(0.0, deadline - time.monotonic()))):
                return True
            future.cancel()  # its done callback forgets the request; a late reply is then only logged
        return False


class _NotAccepted:
    """The goal response a handshake's unknown goal stands on: never accepted, stamped at zero."""

    accepted = False
    stamp = None


_NOT_ACCEPTED = _NotAccepted()
