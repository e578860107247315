"""Fixtures: a ROS probe node in the test process, and nodes started as separate
processes through the `afforddex launch` command, always torn down."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pytest
import rclpy
import yaml
from rclpy.executors import MultiThreadedExecutor
from rclpy.node import Node

REPO = Path(__file__).resolve().parents[1]
PARAMS = REPO / "params" / "mock_hardware.yaml"


def wait_for(pred: Callable[[], Any], timeout: float, what: str, period: float = 0.01) -> Any:
    deadline = time.monotonic() + timeout
    while True:
        value = pred()
        if value:
            return value
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out after {timeout} s waiting for {what}")
        time.sleep(period)


class Probe:
    """A node in the test process with helpers to collect messages and call services."""

    def __init__(self, node: Node) -> None:
        self.node = node
        self._lock = threading.Lock()
        self.received: dict[str, list[tuple[float, Any]]] = {}

    def collect(self, msg_type: type, topic: str, qos: Any = 50) -> list[tuple[float, Any]]:
        """Subscribe; every message is stored with its arrival time (monotonic clock)."""
        store: list[tuple[float, Any]] = self.received.setdefault(topic, [])

        def on_msg(msg: Any) -> None:
            with self._lock:
                store.append((time.monotonic(), msg))

        self.node.create_subscription(msg_type, topic, on_msg, qos)
        return store

    def messages(self, topic: str) -> list[Any]:
        with self._lock:
            return [m for _, m in self.received.get(topic, [])]

    def clear(self, topic: str) -> None:
        with self._lock:
            self.received.get(topic, []).clear()

    def call(self, srv_type: type, name: str, request: Any, timeout: float = 10.0, attempts: int = 3) -> Any:
        """Call a service; a request sent before the server has matched this client's reply reader
        gets no answer (Fast DDS drops the reply), so an unanswered call is sent again."""
        client = self.node.create_client(srv_type, name)
        try:
            assert client.wait_for_service(timeout_sec=timeout), f"service {name} not available"
            for _ in range(attempts):
                future = client.call_async(request)
                deadline = time.monotonic() + timeout / attempts
                while not future.done() and time.monotonic() < deadline:
                    time.sleep(0.01)
                if future.done():
                    return future.result()
                client.remove_pending_request(future)
            raise AssertionError(f"timed out after {timeout} s waiting for a reply from {name} ({attempts} attempts)")
        finally:
            self.node.destroy_client(client)

    def now_s(self) -> float:
        return self.node.get_clock().now().nanoseconds * 1e-9


@pytest.fixture(scope="session")
def ros_context() -> Iterator[None]:
    rclpy.init()
    yield
    rclpy.try_shutdown()


@pytest.fixture
def probe(ros_context: None) -> Iterator[Probe]:
    node = rclpy.create_node(f"test_probe_{os.getpid()}_{time.monotonic_ns()}")
    executor = MultiThreadedExecutor(num_threads=4)
    executor.add_node(node)
    thread = threading.Thread(target=executor.spin, daemon=True)
    thread.start()
    yield Probe(node)
    executor.shutdown(timeout_sec=5.0)
    thread.join(timeout=5.0)  # join before any rclpy.shutdown, or the process aborts
    node.destroy_node()


@dataclass
class LaunchedProcess:
    """An `afforddex launch` process and its prefixed output."""

    proc: subprocess.Popen
    log_path: Path
    lines: list[str] = field(default_factory=list)

    def output(self) -> str:
        return self.log_path.read_text(errors="replace")

    def child_pids(self) -> dict[str, int]:
        pids: dict[str, int] = {}
        for line in self.output().splitlines():
            if line.startswith("[launch] started ") and "(pid " in line:
                name = line.split()[2]
                pids[name] = int(line.rsplit("(pid ", 1)[1].rstrip(")"))
        return pids

    def stop(self, sig: int = signal.SIGTERM, timeout: float = 20.0) -> int:
        if self.proc.poll() is None:
            self.proc.send_signal(sig)
        try:
            return self.proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            return self.proc.wait()


def write_launch(path: Path, nodes: list[dict[str, Any]]) -> Path:
    path.write_text(yaml.safe_dump({"nodes": nodes}))
    return path


def start_launch(launch_file: Path, log_path: Path, env: dict[str, str] | None = None) -> LaunchedProcess:
    log = open(log_path, "w")
    proc = subprocess.Popen(
        [sys.executable, "-m", "afforddex_ros.cli", "launch", str(launch_file), "--grace-s", "3"],
        stdout=log, stderr=subprocess.STDOUT, env={**os.environ, **(env or {})}, cwd=REPO,
    )
    log.close()
    return LaunchedProcess(proc=proc, log_path=log_path)


@pytest.fixture
def launch(tmp_path: Path) -> Iterator[Callable[..., LaunchedProcess]]:
    """Factory: launch(nodes) starts them through `afforddex launch`; all are stopped after the test."""
    started: list[LaunchedProcess] = []

    def _launch(nodes: list[dict[str, Any]], name: str = "launch") -> LaunchedProcess:
        lp = start_launch(write_launch(tmp_path / f"{name}.yaml", nodes), tmp_path / f"{name}.log")
        started.append(lp)
        return lp

    yield _launch
    for lp in started:
        code = lp.stop()
        print(f"--- {lp.log_path.name} (exit {code}) ---\n{lp.output()[-4000:]}")


def driver(executable: str, **params: Any) -> dict[str, Any]:
    """A launch entry for one of our nodes with the mock-hardware parameters plus overrides."""
    entry: dict[str, Any] = {"name": executable, "executable": executable, "parameters": [str(PARAMS)]}
    if params:
        entry["parameters"].append(params)
    return entry
