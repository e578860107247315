"""Reliability under load: 8 concurrent PlanGrasp clients for 60 s against intention + affordance +
grasp_generation at their default settings. 0 failed calls, every response checked, p50/p99 latency printed,
and the nodes' memory flat (resident size at the end within 10 % of the size once every client has had its
first answer: the first concurrent calls grow the allocator's pools once)."""

from __future__ import annotations

import threading
import time
from pathlib import Path

import numpy as np
import pytest
from test_planner_nodes import cloud_msg, mug_cloud

from afforddex_msgs.srv import PlanGrasp
from afforddex_ros.planner_msgs import affordance_from_cloud
from ros_fixtures import driver, wait_for

CLIENTS, DURATION_S, GRASPS = 8, 60.0, 8
COMMANDS = ("pick up the mug by its handle", "hold the mug from above", "hand over the mug",
            "use the mug by its body")


def _rss_mb(pid: int) -> float:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024.0
    return float("nan")


def _check(res, n_points: int, centre: np.ndarray) -> str:
    """'' when the response is a correct plan, else what is wrong with it."""
    if not res.success:
        return f"unsuccessful: {res.message}"
    if len(res.grasps) != GRASPS:
        return f"{len(res.grasps)} grasps, asked for {GRASPS}"
    if res.instruction.category != "mug":
        return f"category {res.instruction.category!r}"
    for g in res.grasps:
        vals = [g.wrist_pose.position.x, g.wrist_pose.position.y, g.wrist_pose.position.z, *g.joint_positions]
        if g.header.frame_id != "world" or len(g.joint_positions) != 16 or not np.all(np.isfinite(vals)):
            return "a malformed grasp"
        if np.linalg.norm(np.asarray(vals[:3]) - centre) > 0.3:
            return f"a grasp {vals[:3]} far from the mug"
    scores = [g.score for g in res.grasps]
    if scores != sorted(scores, reverse=True):
        return "grasps not ranked by score"
    points, affordance = affordance_from_cloud(res.affordance)
    if len(points) != min(n_points, 4096) or not (0.0 <= affordance.min() and affordance.max() <= 1.0):
        return "a malformed affordance cloud"
    return ""


@pytest.mark.timeout(900)
def test_eight_concurrent_clients_for_60_s(probe, launch):
    lp = launch([driver("intention"), driver("affordance"), driver("grasp_generation", service_timeout_s=120.0)],
                name="load")
    wait_for(lambda: all(f"{n} ready" in lp.output() for n in ("intention", "affordance", "grasp_generation")), 300,
             "the three nodes")
    wait_for(lambda: len(lp.child_pids()) == 3, 60, "the nodes' pids")
    pids = lp.child_pids()
    cloud = mug_cloud()
    request = cloud_msg(cloud)
    clients = [probe.node.create_client(PlanGrasp, "/afforddex/plan_grasp") for _ in range(CLIENTS)]
    for c in clients:
        assert c.wait_for_service(timeout_sec=60)
    time.sleep(1.0)  # every client's reply reader matched before the first request (or Fast DDS drops a reply)
    warm = probe.call(PlanGrasp, "/afforddex/plan_grasp", PlanGrasp.Request(command=COMMANDS[0], cloud=request,
                      num_grasps=GRASPS), timeout=240)
    assert warm.success, warm.message
    rss_start = {n: _rss_mb(p) for n, p in pids.items()}
    lock = threading.Lock()
    calls: list[tuple[int, float, str]] = []  # (client, latency s, problem or '')
    samples: list[dict[str, float]] = []
    steady: dict[str, float] = {}  # the sizes once every client has had an answer: the run's baseline
    end = time.monotonic() + DURATION_S

    def run(k: int) -> None:
        i = 0
        while time.monotonic() < end:
            req = PlanGrasp.Request(command=COMMANDS[(k + i) % len(COMMANDS)], cloud=request, num_grasps=GRASPS)
            start = time.monotonic()
            future = clients[k].call_async(req)
            while not future.done() and time.monotonic() - start < 180.0:
                time.sleep(0.005)
            latency = time.monotonic() - start
            problem = _check(future.result(), len(cloud), cloud.mean(0)) if future.done() else "no reply within 180 s"
            if not future.done():
                clients[k].remove_pending_request(future)
            with lock:
                calls.append((k, latency, problem))
            i += 1

    threads = [threading.Thread(target=run, args=(k,), daemon=True) for k in range(CLIENTS)]
    for t in threads:
        t.start()
    while any(t.is_alive() for t in threads):
        samples.append({n: _rss_mb(p) for n, p in pids.items()})
        with lock:
            if not steady and len({c[0] for c in calls}) == CLIENTS:
                steady = dict(samples[-1])
        time.sleep(1.0)
    lat = np.array([c[1] for c in calls])
    failed = [(k, p) for k, _, p in calls if p]
    rss_end = {n: _rss_mb(p) for n, p in pids.items()}
    peak = {n: max(s[n] for s in samples) for n in pids}
    print(f"\nload: {CLIENTS} clients for {DURATION_S:.0f} s: {len(calls)} PlanGrasp calls ({GRASPS} grasps each), "
          f"{len(failed)} failed; latency p50 {np.percentile(lat, 50):.2f} s, p99 {np.percentile(lat, 99):.2f} s, "
          f"max {lat.max():.2f} s; {len(calls) / DURATION_S * 60:.0f} calls a minute")
    for n in pids:
        print(f"  {n:<17} RSS after one call {rss_start[n]:7.1f} MB, once every client was answered {steady[n]:7.1f} MB, "
              f"peak {peak[n]:7.1f} MB, end {rss_end[n]:7.1f} MB ({100 * (rss_end[n] / steady[n] - 1):+.1f} % over the run)")
    assert len(calls) >= CLIENTS and not failed, failed[:5]
    assert all(lp.child_pids().get(n) == p for n, p in pids.items()), "a node restarted under load"
    for n in pids:
        assert rss_end[n] <= 1.10 * steady[n], f"{n} grew from {steady[n]:.0f} to {rss_end[n]:.0f} MB"
