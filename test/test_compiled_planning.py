"""The compiled planner (PlannerConfig.compiled: the GFM's network and the optimisation's steps run as
torch.compile graphs) plans what the eager one plans. Compiling takes about a minute here, once per test run."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import torch

from afforddex_core.grasp import optimize
from afforddex_core.planner import GraspPlanner, PlannerConfig
from afforddex_core.planner_benchmark import mug_cloud


@pytest.fixture(scope="module")
def planners() -> tuple[GraspPlanner, GraspPlanner]:
    cfg = PlannerConfig(num_grasps=2)
    cfg = dataclasses.replace(cfg, optimize=dataclasses.replace(cfg.optimize, iterations=10))
    return GraspPlanner(config=cfg), GraspPlanner(config=dataclasses.replace(cfg, compiled=True))


def test_the_compiled_planner_gives_the_eager_planners_grasps(planners):
    eager, compiled = planners
    assert compiled.config.optimize.compiled and not eager.config.optimize.compiled
    cloud = mug_cloud(4096, 1)
    a = eager.plan(cloud, command="use the mug by its handle")
    b = compiled.plan(cloud, command="use the mug by its handle")
    assert a.success and b.success, (a.message, b.message)
    assert len(a.grasps) == len(b.grasps) == 2
    # in 10 steps the two float paths stay together; over 200 a choice of nearest points can flip
    for ga in a.grasps:
        gb = min(b.grasps, key=lambda g: np.abs(g.grasp.translation - ga.grasp.translation).max())
        assert np.abs(gb.grasp.translation - ga.grasp.translation).max() < 2e-4
        assert np.abs(gb.grasp.joints - ga.grasp.joints).max() < 2e-3
        assert abs(gb.max_penetration - ga.max_penetration) < 2e-4


def test_the_compiled_step_has_the_eager_steps_loss_and_gradient(planners):
    """At two poses (the batch size the planners compiled for): the dense terms that the compiled graph fuses
    against the eager path's sparse backward."""
    eager, _ = planners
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
    for name, step, dense in (("eager", optimize._step_total, False),
                              ("compiled", optimize._compiled_step_total, True)):
        total = step(hand, r6, t, q, near, coarse, cfg, dense)
        values[name] = (total.detach(), *torch.autograd.grad(total, [t, r6, q]))
    assert float(values["eager"][0]) > 0.0  # the poses penetrate the mug: the terms are live
    # float32 sums in another order: the gradients (hundreds) agree to about 1e-4 of their size
    for name, x, y in zip(("loss", "d/dt", "d/dr6", "d/dq"), values["eager"], values["compiled"], strict=False):
        assert float((y - x).norm()) <= 1e-3 * float(x.norm()), (name, x, y)
