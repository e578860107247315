"""The compiled planner (PlannerConfig.compiled: the GFM's network and the optimisation's steps run as
torch.compile graphs): its dense terms are the eager path's, and grasp_generation with compile: true compiles
before its service comes up and then plans what the eager planner plans. Compiling takes about a minute."""

from __future__ import annotations

import dataclasses
import time

import numpy as np
import torch

from afforddex_core.grasp import optimize
from afforddex_core.planner import GraspPlanner, PlannerConfig
from afforddex_core.planner_benchmark import mug_cloud
from afforddex_msgs.srv import PlanGrasp
from afforddex_ros.pointcloud import to_pointcloud2
from ros_fixtures import driver


def _eager_planner(grasps: int, iterations: int) -> GraspPlanner:
    cfg = PlannerConfig(num_grasps=grasps)
    return GraspPlanner(config=dataclasses.replace(cfg, optimize=dataclasses.replace(cfg.optimize,
                                                                                     iterations=iterations)))


def test_the_dense_terms_are_the_sparse_ones():
    """At two poses: the terms traced for torch.compile (plain autograd over every pair) against the eager
    path's backward passes that visit penetrating pairs only: the same loss and gradient."""
    eager = _eager_planner(2, 10)
    hand, cfg = eager.hand, eager.config.optimize
    cloud = torch.from_numpy(mug_cloud(2048, 2))
    affordance = (cloud[:, 2] > 0.05).float()  # the mug's upper part
    gen = torch.Generator().manual_seed(0)
    rotation = torch.linalg.qr(torch.randn(2, 3, 3, generator=gen))[0]
    rotation = rotation * torch.linalg.det(rotation)[:, None, None]  # proper rotations
    translation = cloud.mean(0) + 0.05 * torch.randn(2, 3, generator=gen)
    joints = (hand.lower + hand.upper) / 2 + 0.1 * torch.randn(2, hand.n_dofs, generator=gen)
    area = optimize._thin(cloud[affordance > cfg.tau2], cfg.area_points)
    with torch.no_grad():
        start = hand.forward(rotation, translation, joints)
        tips = hand.fingertips(start)
        coarse = optimize._Coarse(tips, optimize._area_distance(hand.contact_candidates(start)[0], area) < cfg.tau1,
                                  optimize._area_distance(tips, area) < cfg.tau3)
    r6 = optimize.matrix_to_rot6d(rotation).requires_grad_(True)
    t, q = translation.clone().requires_grad_(True), joints.clone().requires_grad_(True)
    near = optimize._NearCloud(hand, cloud, area, cfg)
    near.refresh(r6, t, q)
    values = {}
    for dense in (False, True):
        total = optimize._step_total(hand, r6, t, q, near, coarse, cfg, dense)
        values[dense] = (total.detach(), *torch.autograd.grad(total, [t, r6, q]))
    assert float(values[False][0]) > 10.0  # the poses penetrate the mug: the penetration terms are live
    # float32 sums in another order: the gradients (hundreds) agree to far better than 1e-4 of their size
    for name, x, y in zip(("loss", "d/dt", "d/dr6", "d/dq"), values[False], values[True], strict=True):
        assert float((y - x).norm()) <= 1e-4 * float(x.norm()), (name, x, y)


def test_the_compiled_node_plans_what_the_eager_planner_plans(probe, launch):
    node = launch([driver("grasp_generation", compile=True, num_grasps=2, optimize_iterations=10,
                          check_reachability=False)], name="compiled_node")
    cloud = mug_cloud(4096, 1)
    request = PlanGrasp.Request(command="use the mug by its handle", num_grasps=0)
    request.cloud = to_pointcloud2({"xyz": cloud}, "world")
    reply = probe.call(PlanGrasp, "/afforddex/plan_grasp", request, timeout=300, attempts=1)
    assert reply.success, reply.message
    assert all(g.execution == g.EXECUTION_UNCHECKED and not g.execution_note for g in reply.grasps)  # no check ran
    other = PlanGrasp.Request(command="use the mug by its handle", num_grasps=3, cloud=request.cloud)
    started = time.monotonic()
    three = probe.call(PlanGrasp, "/afforddex/plan_grasp", other, timeout=300, attempts=1)
    assert three.success and len(three.grasps) == 3, three.message  # two batches of the compiled 2
    print(f"a 3-grasp request after compiling for 2: {time.monotonic() - started:.1f} s")
    log = node.output()
    assert log.index("compiling the planner for 2 grasps") < log.index("compiled in") < log.index("grasp_generation ready")
    optimize_s = reply.stage_seconds[list(reply.stage_names).index("optimize")]
    print(f"node: {log[log.index('compiled in'):].splitlines()[0]}; its first request's optimisation {optimize_s:.2f} s")
    eager = _eager_planner(2, 10).plan(cloud, command="use the mug by its handle")
    assert eager.success and len(reply.grasps) == len(eager.grasps) == 2
    # in 10 steps the two float paths stay together (over 200 a choice of nearest points can flip)
    for g in reply.grasps:
        p = g.wrist_pose.position
        joints = np.asarray(g.joint_positions)
        nearest = min(eager.grasps, key=lambda e: np.abs(e.grasp.translation - [p.x, p.y, p.z]).max())
        assert np.abs(nearest.grasp.translation - [p.x, p.y, p.z]).max() < 2e-4
        assert np.abs(nearest.grasp.joints - joints).max() < 2e-3


def test_a_compiled_planner_serves_any_grasp_count_in_batches_of_its_compiled_one(monkeypatch):
    """The batching alone (graphs are compiled per batch size): an eager planner told it is compiled, so that
    nothing compiles here. Every optimisation call gets the first request's count; the padding is dropped."""
    import afforddex_core.planner as planner_module

    planner = _eager_planner(2, 3)
    planner.config = dataclasses.replace(planner.config, compiled=True)
    batches = []
    real = planner_module.optimize_grasps
    monkeypatch.setattr(planner_module, "optimize_grasps",
                        lambda hand, r, *rest: batches.append(len(r)) or real(hand, r, *rest))
    cloud, command = mug_cloud(4096, 1), "use the mug by its handle"
    first = planner.plan(cloud, command=command, num_grasps=2)
    five = planner.plan(cloud, command=command, num_grasps=5)
    one = planner.plan(cloud, command=command, num_grasps=1)
    assert planner.compiled_batch == 2 and batches == [2, 2, 2, 2, 2]
    assert (len(first.grasps), len(five.grasps), len(one.grasps)) == (2, 5, 1)
    # the batches draw from one generator: the 5-grasp request's first batch is the 2-grasp request's grasps
    for g in first.grasps:
        assert any(np.allclose(g.grasp.translation, h.grasp.translation) for h in five.grasps)
