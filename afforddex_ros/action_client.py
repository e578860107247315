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
A result reply lost afterwards (seen once in CI: the goal ended, the client heard nothing for 10 s) is asked for
again by `result`: a server keeps a finished goal's result and answers a repeated get-result request at once.
Feedback is a topic and the result a service reply, so nothing orders the two, and rclpy's client forgets a
goal's feedback callback once it holds the result: the last feedback (ExecuteGrasp's "done") can go unheard.
The result, not the feedback, tells that a goal has ended.
"""

from __future__ import annotations

import os
import threading
import time
from typing import Any

from action_msgs.msg import GoalStatus
from rclpy.action import ActionClient
from rclpy.action.client import ClientGoalHandle
from rclpy.task import Future
from unique_identifier_msgs.msg import UUID

_TERMINAL = (GoalStatus.STATUS_SUCCEEDED, GoalStatus.STATUS_ABORTED, GoalStatus.STATUS_CANCELED)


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

    def result(self, handle: ClientGoalHandle, timeout_sec: float, ask_every_s: float = 1.0,
               fallback_s: float = 10.0) -> Any | None:
        """The goal's wrapped result (status and result), or None when none came within `timeout_sec`. While no
        reply has come the result is asked for again: `ask_every_s` after the status topic shows the goal ended,
        and every `fallback_s` in case that status went missing too. `last_result_asks` tells how many requests
        the last call sent. Needs the node spun by another thread."""
        deadline = time.monotonic() + timeout_sec
        done = threading.Event()
        answers: list[Any] = []

        def on_reply(future: Future) -> None:
            if not future.cancelled() and future.result() is not None:
                answers.append(future.result())
                done.set()

        self.last_result_asks, asked_at = 0, -float("inf")
        while time.monotonic() < deadline:
            now = time.monotonic()
            if now - asked_at >= (ask_every_s if handle.status in _TERMINAL else fallback_s):
                self.last_result_asks += 1
                asked_at = now
                self._get_result_async(handle).add_done_callback(on_reply)
            if done.wait(min(0.1, max(0.0, deadline - time.monotonic()))):
                return answers[0]
        return None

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
