"""ThreadSafeActionClient: a reply that comes back while the send is still returning is kept, and the handshake
answers once the server can reply, and a result request that went missing is asked again. The server is a real rclpy ActionServer in this process."""

from __future__ import annotations

import threading
import time
from typing import Any

import pytest
import rclpy
from rclpy.action import ActionClient, ActionServer
from rclpy.executors import MultiThreadedExecutor

from afforddex_msgs.action import ExecuteGrasp
from afforddex_ros.action_client import ThreadSafeActionClient
from ros_fixtures import wait_for


class _WrappedHandle:
    """The client's C handle, passed through but for what a subclass changes."""

    def __init__(self, handle: Any) -> None:
        self._handle = handle

    def __getattr__(self, name: str) -> Any:
        return getattr(self._handle, name)

    def __enter__(self) -> Any:
        return self._handle.__enter__()

    def __exit__(self, *exc: Any) -> None:
        self._handle.__exit__(*exc)


class SlowReturningHandle(_WrappedHandle):
    """Each goal send returns only 0.3 s after the request went out: time for the executor to take the reply
    before the client has recorded the request."""

    def send_goal_request(self, request: Any) -> int:
        sequence = self._handle.send_goal_request(request)
        time.sleep(0.3)
        return sequence


class FirstResultRequestLost(_WrappedHandle):
    """The first get-result request never leaves: as if it or its reply were lost."""

    lost = 0

    def send_result_request(self, request: Any) -> int:
        if not self.lost:
            self.lost = 1
            return -12345  # a sequence number no reply will carry
        return self._handle.send_result_request(request)


@pytest.fixture
def spun(ros_context):
    server_node = rclpy.create_node(f"action_server_{time.monotonic_ns()}")
    client_node = rclpy.create_node(f"action_client_{time.monotonic_ns()}")

    def succeed(goal_handle):
        goal_handle.succeed()
        return ExecuteGrasp.Result(success=True, message=goal_handle.request.grasp.hand_name)

    server = ActionServer(server_node, ExecuteGrasp, "/race/execute_grasp", succeed)
    executor = MultiThreadedExecutor(num_threads=4)
    executor.add_node(server_node)
    executor.add_node(client_node)
    thread = threading.Thread(target=executor.spin, daemon=True)
    thread.start()
    yield client_node
    executor.shutdown(timeout_sec=5.0)
    thread.join(timeout=5.0)
    server.destroy()
    server_node.destroy_node()
    client_node.destroy_node()


def _accepted_within(client: ActionClient, seconds: float) -> bool:
    future = client.send_goal_async(ExecuteGrasp.Goal())
    deadline = time.monotonic() + seconds
    while not future.done() and time.monotonic() < deadline:
        time.sleep(0.01)
    return future.done() and future.result().accepted


def test_a_reply_taken_while_the_send_returns_is_kept(spun):
    plain = ActionClient(spun, ExecuteGrasp, "/race/execute_grasp")
    safe = ThreadSafeActionClient(spun, ExecuteGrasp, "/race/execute_grasp")
    for client in (plain, safe):
        assert client.wait_for_server(timeout_sec=10)
        client._client_handle = SlowReturningHandle(client._client_handle)
    # the plain client shows that the slow send does open the window: its goal's reply is dropped
    assert not _accepted_within(plain, 3.0)
    assert _accepted_within(safe, 3.0)
    assert _accepted_within(safe, 3.0)  # and again: nothing was left behind


def test_the_handshake_answers_and_starts_no_goal(spun):
    client = ThreadSafeActionClient(spun, ExecuteGrasp, "/race/execute_grasp")
    assert client.wait_until_answered(timeout_sec=10)
    assert not client._pending_result_requests and not client._goal_handles
    future = client.send_goal_async(ExecuteGrasp.Goal())
    handle = wait_for(lambda: future.done() and future.result(), 10, "goal acceptance")
    assert handle.accepted
    result = handle.get_result_async()
    assert wait_for(lambda: result.done() and result.result(), 10, "the result").result.success


def test_the_handshake_says_false_when_no_server_is_there(spun):
    client = ThreadSafeActionClient(spun, ExecuteGrasp, "/race/nobody_serves_this")
    started = time.monotonic()
    assert not client.wait_until_answered(timeout_sec=1.0)
    assert time.monotonic() - started < 3.0


def test_a_lost_result_request_is_asked_again(spun):
    client = ThreadSafeActionClient(spun, ExecuteGrasp, "/race/execute_grasp")
    assert client.wait_until_answered(timeout_sec=10)
    lossy = client._client_handle = FirstResultRequestLost(client._client_handle)
    goal = ExecuteGrasp.Goal()
    goal.grasp.hand_name = "leap_right"
    future = client.send_goal_async(goal)
    handle = wait_for(lambda: future.done() and future.result(), 10, "goal acceptance")
    started = time.monotonic()
    wrapped = client.result(handle, timeout_sec=10)
    assert lossy.lost == 1 and client.last_result_asks >= 2
    assert wrapped is not None and wrapped.result.success and wrapped.result.message == "leap_right"
    assert time.monotonic() - started < 4.0  # the goal had ended: asked again 1 s after its status said so
    assert client.result(handle, timeout_sec=5).result.message == "leap_right"  # a finished goal answers again
