"""Reliability: malformed input to every service, action and subscribed topic of the suite (fuzz_cases.py, and
malformed MLLM replies here): 0 crashed nodes and a clear error for every case. Prints the figures."""

from __future__ import annotations

import json
import os
import threading
import time
from collections import Counter, defaultdict

import pytest
from fuzz_cases import Case, all_cases
from openai_server import ChatServer, Scripted
from rcl_interfaces.msg import Log
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from std_srvs.srv import Trigger

from afforddex_msgs.action import ExecuteGrasp
from afforddex_msgs.msg import TrajectoryControllerStatus
from afforddex_msgs.srv import GenerateAffordance, ParseIntention, PlanGrasp
from afforddex_ros.action_client import ThreadSafeActionClient
from ros_fixtures import driver, wait_for

LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
SERVICES = {"/afforddex/parse_intention": ParseIntention, "/afforddex/generate_affordance": GenerateAffordance,
            "/afforddex/plan_grasp": PlanGrasp}
MLLM_SERVICE = "/fuzz/mllm_intention/parse"
MLLM_REPLIES = {  # what a broken or hostile MLLM server may answer
    "not_json": Scripted("the mug, by the handle I think"),
    "json_array": Scripted("[1, 2, 3]"),
    "missing_fields": Scripted(json.dumps({"category": "mug"})),
    "wrong_types": Scripted(json.dumps({"category": 5, "intention": ["use"], "part": None, "direction": {}})),
    "category_with_digits": Scripted(json.dumps({"category": "mug2000", "intention": "use", "part": "handle",
                                                 "direction": ""})),
    "bad_direction": Scripted(json.dumps({"category": "mug", "intention": "use", "part": "handle",
                                          "direction": "diagonally upward"})),
    "injection_in_field": Scripted(json.dumps({"category": "mug; rm -rf /", "intention": "use", "part": "handle",
                                               "direction": ""})),
    "huge_reply": Scripted("x" * 2_000_000),
    "empty_content": Scripted(""),
    "html_body": Scripted(raw_body="<html><body>502 Bad Gateway</body></html>"),
    "truncated_body": Scripted(raw_body='{"choices": [{"message": {"content": "{\\"cat'),
    "no_choices": Scripted(raw_body=json.dumps({"choices": []})),
    "null_message": Scripted(raw_body=json.dumps({"choices": [{"message": None}]})),
    "http_500": Scripted(status=500), "http_429": Scripted(status=429), "http_401": Scripted(status=401),
    "too_slow": Scripted(json.dumps({"category": "mug", "intention": "use", "part": "handle"}), delay_s=4.0),
    "nested_json_string": Scripted(json.dumps(json.dumps({"category": "mug"}))),
    "markdown_fenced_garbage": Scripted("```json\n{not json}\n```"),
    "deep_nesting": Scripted("[" * 5000 + "]" * 5000),
}


@pytest.fixture(scope="module")
def suite(tmp_path_factory):
    """Every node but the twin (the mock drivers stand in), and an MLLM-backed intention node on a scripted server."""
    from ros_fixtures import start_launch, write_launch

    server = ChatServer()
    tmp = tmp_path_factory.mktemp("fuzz")
    # requests without a cloud wait cloud_wait_s for the first scene cloud: short here, many such requests come
    nodes = [driver("intention"), driver("affordance", cloud_wait_s=0.5),
             driver("grasp_generation", optimize_iterations=5, service_timeout_s=60.0, cloud_wait_s=0.5),
             driver("cloud_fusion"), driver("mock_gen3_driver"), driver("mock_leap_driver"), driver("grasp_dispatch"),
             {**driver("intention", backend="mllm", service_name=MLLM_SERVICE,
                       **{"mllm.base_url": server.base_url, "mllm.model": "scripted", "mllm.timeout_s": 2.0,
                          "mllm.api_key_env": "AFFORDDEX_FUZZ_KEY"}, instruction_topic="/fuzz/instruction"),
              "name": "mllm_intention"}]
    lp = start_launch(write_launch(tmp / "fuzz.yaml", nodes), tmp / "fuzz.log",
                      env={"AFFORDDEX_FUZZ_KEY": "fuzz-secret-key-0123456789"})
    yield lp, server
    code = lp.stop()
    server.close()
    print(f"--- fuzz.log (exit {code}) ---\n{lp.output()[-3000:]}")


class Answers:
    """What the nodes said: /rosout warnings and errors by node, the Gen3 controller's statuses."""

    def __init__(self, probe) -> None:
        self.lock = threading.Lock()
        self.logs: list[tuple[float, str, int, str]] = []
        self.status: list[tuple[float, TrajectoryControllerStatus]] = []
        probe.node.create_subscription(Log, "/rosout", self._on_log, 500)
        probe.node.create_subscription(TrajectoryControllerStatus, "/joint_trajectory_controller/status",
                                       self._on_status, QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE,
                                                                   durability=DurabilityPolicy.TRANSIENT_LOCAL))

    def _on_log(self, msg: Log) -> None:
        with self.lock:
            self.logs.append((time.monotonic(), msg.name, msg.level, msg.msg))

    def _on_status(self, msg: TrajectoryControllerStatus) -> None:
        with self.lock:
            self.status.append((time.monotonic(), msg))

    def warning_since(self, node: str, since: float) -> str | None:
        with self.lock:
            hits = [m for t, n, lvl, m in self.logs if t >= since and n.endswith(node) and lvl >= Log.WARN]
        return hits[0] if hits else None

    def rejection_since(self, since: float) -> str | None:
        with self.lock:
            hits = [s.reason for t, s in self.status if t >= since and s.state == TrajectoryControllerStatus.REJECTED]
        return hits[0] if hits else None


def _answer(case: Case, probe, answers: Answers, publishers: dict, action: ThreadSafeActionClient) -> tuple[bool, str]:
    """(clear, what was answered) for one case."""
    since = time.monotonic()
    if case.via == "service":
        res = probe.call(SERVICES[case.target], case.target, case.make(), timeout=120, attempts=1)
        return (not res.success and len(res.message.strip()) > 5), f"success={res.success}: {res.message[:160]}"
    if case.via == "latest_cloud":
        publishers[case.target].publish(case.make())
        time.sleep(0.5)
        res = probe.call(PlanGrasp, "/afforddex/plan_grasp", PlanGrasp.Request(command="pick up the mug", num_grasps=2),
                         timeout=120, attempts=1)
        return (not res.success and len(res.message.strip()) > 5), f"success={res.success}: {res.message[:160]}"
    if case.via == "action":
        goal = action.send_goal_async(case.make())
        handle = wait_for(lambda: goal.result() if goal.done() else None, 30, "goal acceptance")
        if not handle.accepted:
            return False, "goal rejected without a reason"
        future = handle.get_result_async()
        result = wait_for(lambda: future.result() if future.done() else None, 60, "the goal's result").result
        return (not result.success and len(result.message.strip()) > 5), f"success={result.success}: {result.message[:160]}"
    publishers[case.target].publish(case.make())
    if case.via == "trajectory":
        reason = _poll(lambda: answers.rejection_since(since), 5.0)
        return bool(reason), f"REJECTED: {reason}" if reason else "no REJECTED status"
    text = _poll(lambda: answers.warning_since(case.node, since), 5.0)
    return bool(text), f"log: {text[:160]}" if text else f"no warning from {case.node}"


def _poll(get, timeout: float):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        got = get()
        if got:
            return got
        time.sleep(0.02)
    return None


@pytest.mark.timeout(1500)
def test_malformed_inputs_crash_nothing_and_get_clear_errors(probe, suite):
    lp, server = suite
    answers = Answers(probe)
    cases = all_cases()
    topics = {c.target: c for c in cases if c.via in ("topic", "trajectory", "latest_cloud")}
    publishers = {}
    for topic, c in topics.items():
        msg_type = type(c.make())
        qos = LATCHED if c.via == "latest_cloud" else 10
        publishers[topic] = probe.node.create_publisher(msg_type, topic, qos)
    action = ThreadSafeActionClient(probe.node, ExecuteGrasp, "/afforddex/execute_grasp")
    for srv, kind in SERVICES.items():
        wait_for(lambda s=srv, k=kind: probe.node.create_client(k, s).wait_for_service(timeout_sec=1.0), 240,
                 f"service {srv}")
    assert action.wait_until_answered(timeout_sec=120)
    wait_for(lambda: all(p.get_subscription_count() for p in publishers.values()), 120, "every node's subscriptions")
    started = lp.child_pids()
    assert len(started) == 8, lp.output()[-3000:]
    res = probe.call(Trigger, "/cloud_fusion/start_capture", Trigger.Request(), timeout=30)
    assert res.success  # depth frames are only looked at during a capture
    time.sleep(1.0)

    results: list[tuple[Case, bool, str]] = []
    for case in cases:
        t0 = time.monotonic()
        try:
            clear, said = _answer(case, probe, answers, publishers, action)
        except (AssertionError, TimeoutError) as exc:
            clear, said = False, f"no answer: {exc}"
        results.append((case, clear, said))
        print(f"  {time.monotonic() - t0:6.2f} s {'ok ' if clear else 'BAD'} {case.name}: {said[:100]}", flush=True)

    # malformed MLLM replies: the intention node must fall back to the offline parser and say why, or refuse
    mllm = ParseIntention.Request(command="pick up the mug by its handle")
    for name, reply in MLLM_REPLIES.items():
        server.replies.append(reply)
        case = Case(f"mllm_{name}", "mllm_intention", "service", MLLM_SERVICE, lambda: mllm)
        try:
            res = probe.call(ParseIntention, MLLM_SERVICE, mllm, timeout=60, attempts=1)
            fell_back = res.success and res.instruction.source == "rule" and "mllm" in res.message.lower()
            clear = fell_back or (not res.success and len(res.message) > 5)
            said = f"success={res.success} source={res.instruction.source}: {res.message[:160]}"
        except (AssertionError, TimeoutError) as exc:
            clear, said = False, f"no answer: {exc}"
        results.append((case, clear, said))
        server.replies.clear()

    alive = {name: _alive(pid) for name, pid in started.items()}
    restarted = lp.child_pids() != started or "died" in lp.output()
    by_node: dict[str, Counter] = defaultdict(Counter)
    for case, clear, _ in results:
        by_node[case.node]["cases"] += 1
        by_node[case.node]["clear"] += clear
    print(f"\nfuzz: {len(results)} malformed inputs to {len(by_node)} nodes")
    for node, c in sorted(by_node.items()):
        print(f"  {node:<18} {c['cases']:>4} cases, clear error {c['clear']:>4}")
    unclear = [(c.name, said) for c, clear, said in results if not clear]
    crashed = [n for n, ok in alive.items() if not ok]
    print(f"crashed nodes: {len(crashed)} {crashed}; clear errors {len(results) - len(unclear)}/{len(results)} "
          f"({100 * (len(results) - len(unclear)) / len(results):.1f} %)")
    for name, said in unclear:
        print(f"  NOT CLEAR {name}: {said}")
    for case, _, said in results[:: max(len(results) // 25, 1)]:
        print(f"  e.g. {case.name}: {said}")
    assert "fuzz-secret-key-0123456789" not in lp.output()
    assert len(results) >= 200
    assert not crashed and not restarted, lp.output()[-3000:]
    assert not unclear, unclear


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except OSError:
        return False
    return True
