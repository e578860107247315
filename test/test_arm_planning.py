"""IK and the grasp motion planner: accuracy, limits, timing and the table, by property tests."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from afforddex_core.arm.arm_model import ArmModel
from afforddex_core.arm.benchmark import reachable_poses
from afforddex_core.arm.collision import CollisionWorld, Table
from afforddex_core.arm.grasp_plan import PHASES, GraspGoal, GraspPlanner, PlanError
from afforddex_core.arm.ik import GraspIk
from afforddex_core.geometry.rotations import matrix_to_axis_angle
from afforddex_core.robots.leap_hand import LEAP_RIGHT

ARM = ArmModel()
IK = GraspIk(ARM)
PLANNER = GraspPlanner(ARM, IK)
WORLD = CollisionWorld(ARM.description, Table())
HAND = ARM.hand


def test_ik_reaches_random_poses_within_1mm_and_1deg():
    poses = reachable_poses(60, ARM, seed=3)
    solved = 0
    for target in poses:
        r = IK.solve(target, np.asarray(ARM.home))
        reached = ARM.palm_pose(r.q)  # our own FK, not mink's
        pe = np.linalg.norm(reached[:3, 3] - target[:3, 3])
        re = np.linalg.norm(matrix_to_axis_angle(reached[:3, :3].T @ target[:3, :3]))
        assert np.all(r.q >= ARM.arm.lower) and np.all(r.q <= ARM.arm.upper)
        solved += r.solved and pe <= 1e-3 and re <= math.radians(1.0)
    assert solved >= 0.95 * len(poses)


def test_ik_prefers_the_solution_nearest_the_current_state():
    q_true = np.array([0.3, 0.6, -1.9, 0.2, 0.9, 1.2])
    target = ARM.palm_pose(q_true)
    r = IK.solve(target, q_true + 0.05)
    assert r.solved and np.max(np.abs(r.q - q_true)) < 0.05


def test_unreachable_pose_is_reported():
    far = np.eye(4)
    far[:3, 3] = (1.5, 0.0, 0.3)
    r = IK.solve(far)
    assert not r.solved and "no IK solution" in r.reason
    with pytest.raises(PlanError, match="unreachable"):
        PLANNER.plan(GraspGoal(far, np.zeros(16)), np.asarray(ARM.home), np.zeros(16))


def _lowest_point_z(geom, pose: np.ndarray) -> float:
    """Lowest z of a primitive placed at `pose` (exact, independent of fcl)."""
    r, z_axis = pose[:3, :3], pose[:3, 2]
    if geom.kind == "box":
        corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * geom.size
        return float(np.min(corners @ r.T[:, 2] + pose[2, 3]))
    if geom.kind == "sphere":
        return float(pose[2, 3] - geom.size[0])
    radius, half = geom.size
    ends = pose[2, 3] + np.array([-half, half]) * z_axis[2]
    if geom.kind == "capsule":
        return float(ends.min() - radius)
    return float(ends.min() - radius * math.sqrt(max(0.0, 1.0 - z_axis[2] ** 2)))


@st.composite
def grasp_cases(draw):
    q = np.array([draw(st.floats(float(lo), float(hi))) for lo, hi in zip(np.maximum(ARM.arm.lower, -3.0),
                                                                         np.minimum(ARM.arm.upper, 3.0), strict=False)])
    hand = np.array([draw(st.floats(float(lo), float(hi))) for lo, hi in zip(HAND.lower, HAND.upper, strict=False)])
    start_hand = np.array([draw(st.floats(float(lo), float(hi))) for lo, hi in zip(HAND.lower, HAND.upper, strict=False)])
    return ARM.palm_pose(q), hand, start_hand


@settings(max_examples=40, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.too_slow])  # the same 40 cases in CI and here
@given(grasp_cases())
def test_every_plan_stays_within_limits_and_above_the_table(case):
    palm, hand_q, start_hand = case
    try:
        motion = PLANNER.plan(GraspGoal(palm, hand_q), np.asarray(ARM.home), start_hand, WORLD)
    except PlanError as err:
        assert str(err)  # refusing is allowed, with a reason
        return
    assert [s.phase for s in motion.segments] == list(PHASES)
    times, q, v = motion.samples()
    assert np.all(np.diff(times) > 0)
    lower, upper = np.r_[ARM.arm.lower, HAND.lower], np.r_[ARM.arm.upper, HAND.upper]
    vmax = np.r_[ARM.arm.max_velocity, HAND.max_velocity]
    assert np.all(q >= lower - 1e-9) and np.all(q <= upper + 1e-9)
    assert np.all(np.abs(v) <= vmax + 1e-9)
    assert np.allclose(v[0], 0.0) and np.allclose(v[-1], 0.0)
    table = WORLD.table
    half = np.asarray(table.size_xy) / 2 - 0.05  # over the table top; past its edge the hand may go lower
    for k in range(0, len(q), 3):
        poses = ARM.link_poses(q[k, :6], q[k, 6:])
        for link in LEAP_RIGHT.links:
            for g in link.geoms:
                pose = poses[link.name] @ g.pose.matrix
                if np.all(np.abs(pose[:2, 3] - np.asarray(table.center_xy)) < half):
                    assert _lowest_point_z(g, pose) >= table.top_z - 1e-6, (link.name, times[k])


def test_collisions_name_the_segment_and_the_link():
    palm = np.eye(4)
    palm[:3, :3] = np.stack([[0, -1.0, 0], [0, 0, 1.0], [-1.0, 0, 0]], axis=1)
    palm[:3, 3] = (-0.075, 0.035, 0.01)  # too low: the fingers reach under the table top
    with pytest.raises(PlanError) as err:
        PLANNER.plan(GraspGoal(palm, np.full(16, 0.3)), np.asarray(ARM.home), np.zeros(16), WORLD)
    assert err.value.segment in PHASES and err.value.link and "hits the table" in str(err.value)
    assert err.value.kind == f"hit the table ({err.value.segment})"  # the short reason summaries count


def test_scene_cloud_blocks_the_arm_but_not_the_grasp_contact():
    palm = np.eye(4)
    palm[:3, :3] = np.stack([[0, -1.0, 0], [0, 0, 1.0], [-1.0, 0, 0]], axis=1)
    palm[:3, 3] = (-0.075, 0.035, 0.125)
    hand_q = np.array([0, 0.6, 0.6, 0.6] * 3 + [1.2, 0.6, 0.6, 0.6])
    cylinder = np.array([(0.04 * math.cos(a), 0.04 * math.sin(a), z) for a in np.linspace(0, 2 * math.pi, 40)
                         for z in np.linspace(0.005, 0.12, 12)])
    ok = PLANNER.plan(GraspGoal(palm, hand_q), np.asarray(ARM.home), np.zeros(16),
                      CollisionWorld(ARM.description, Table(), cloud=cylinder))
    assert ok.duration > 0
    wall = np.array([(-0.25, y, z) for y in np.linspace(-0.3, 0.3, 40) for z in np.linspace(0.01, 0.6, 40)])
    with pytest.raises(PlanError, match="scene cloud"):
        PLANNER.plan(GraspGoal(palm, hand_q), np.asarray(ARM.home), np.zeros(16),
                     CollisionWorld(ARM.description, Table(), cloud=wall))


def test_batched_forward_kinematics_equals_the_single_configuration_one():
    rng = np.random.default_rng(4)
    lower, upper = np.r_[ARM.arm.lower, HAND.lower], np.r_[ARM.arm.upper, HAND.upper]
    q = rng.uniform(np.maximum(lower, -3.0), np.minimum(upper, 3.0), (50, 22))
    batch = ARM.link_poses_batch(q)
    for k in range(len(q)):
        single = ARM.link_poses(q[k, :6], q[k, 6:])
        assert all(np.allclose(batch[name][k], pose, atol=1e-12) for name, pose in single.items())


def test_the_batched_collision_check_finds_what_the_single_one_finds():
    """first_collision's bounds only skip pairs that cannot touch: over random configurations near a cloud and
    the table its verdict on each equals check's, and on a run of them it names the first that check hits."""
    rng = np.random.default_rng(5)
    box = rng.uniform((-0.3, -0.3, 0.3), (0.0, 0.3, 0.5), (3000, 3))  # a block of points within the arm's reach
    world = CollisionWorld(ARM.description, Table(), cloud=box)
    lower, upper = np.r_[ARM.arm.lower, HAND.lower], np.r_[ARM.arm.upper, HAND.upper]
    q = rng.uniform(np.maximum(lower, -3.0), np.minimum(upper, 3.0), (300, 22))
    batch = ARM.link_poses_batch(q)
    verdicts = {"table": 0, "scene cloud": 0, None: 0}
    for k in range(len(q)):
        one = {name: poses[k:k + 1] for name, poses in batch.items()}
        for exempt in (frozenset(), frozenset(link.name for link in LEAP_RIGHT.links)):
            expected = world.check(ARM.link_poses(q[k, :6], q[k, 6:]), exempt)
            found = world.first_collision(one, exempt)
            assert (found[1] if found else None) == expected, k
            verdicts[expected.other if expected else None] += 1
    assert min(verdicts.values()) >= 20, verdicts  # every verdict occurs often enough to mean something
    hits = [k for k in range(len(q)) if world.check(ARM.link_poses(q[k, :6], q[k, 6:])) is not None]
    assert world.first_collision(batch)[0] == hits[0]
    clear = [k for k in range(len(q)) if k not in hits]
    assert world.first_collision({name: poses[clear] for name, poses in batch.items()}) is None


def test_a_measured_start_a_little_past_a_limit_is_planned_from_the_limit():
    """After a squeeze the twin's (or a real hand's) joint state can read a joint just past its limit; the
    next grasp must still plan from there, and a state far outside is refused with the joint named."""
    palm = np.eye(4)
    palm[:3, :3] = np.stack([[0, -1.0, 0], [0, 0, 1.0], [-1.0, 0, 0]], axis=1)
    palm[:3, 3] = (-0.075, 0.035, 0.125)
    hand_q = np.array([0, 0.6, 0.6, 0.6] * 3 + [1.2, 0.6, 0.6, 0.6])
    start = np.zeros(16)
    j = HAND.names.index("rf_mcp")
    start[j] = HAND.lower[j] - 0.01
    motion = PLANNER.plan(GraspGoal(palm, hand_q), np.asarray(ARM.home), start)
    _, q, _ = motion.samples()
    assert q[0, 6 + j] == pytest.approx(HAND.lower[j])
    start[j] = HAND.lower[j] - 0.2
    with pytest.raises(PlanError, match=r"measured hand state is past its joint limits.*rf_mcp"):
        PLANNER.plan(GraspGoal(palm, hand_q), np.asarray(ARM.home), start)


def test_reachability_of_a_grasp_and_its_pre_grasp():
    """The planner's check: a palm pose the arm reaches (with room to back off) passes; one beyond the arm's
    reach fails, as does one whose pre-grasp backs off out of reach."""
    from afforddex_core.arm.reachability import ArmReachability

    reach = ArmReachability(ARM, ik=IK)
    q = np.array([0.3, 0.6, -1.9, 0.2, 0.9, 1.2])
    assert reach(ARM.palm_pose(q))
    far = np.eye(4)
    far[:3, 3] = (1.5, 0.0, 0.3)
    assert not reach(far)
    assert not ArmReachability(ARM, approach_distance=2.0, ik=IK)(ARM.palm_pose(q))


def test_the_execution_check_plans_the_motion_and_opens_the_pre_shape_when_the_approach_hits():
    """The planner's motion check repeats the dispatcher's verdicts: an executable grasp passes with the
    half-closed pre-shape; a grasp in the table is refused with the segment and the table named, and so is any
    grasp from an arm that starts in the table (the check plans from the measured joints); and where a
    cloud blocks the half-closed hand at the pre-grasp but not an open one, a more open pre-shape passes."""
    from afforddex_core.arm.grasp_plan import pregrasp_palm
    from afforddex_core.arm.reachability import ArmReachability

    palm = np.eye(4)
    palm[:3, :3] = np.stack([[0, -1.0, 0], [0, 0, 1.0], [-1.0, 0, 0]], axis=1)
    palm[:3, 3] = (-0.075, 0.035, 0.125)
    hand_q = np.array([0, 0.6, 0.6, 0.6] * 3 + [1.2, 0.6, 0.6, 0.6])
    reach = ArmReachability(ARM, ik=IK)
    ok = reach.scene(None)(palm, hand_q)
    assert ok.note == "" and ok.kind == "" and np.allclose(ok.pregrasp_q, 0.5 * hand_q)
    low = palm.copy()
    low[2, 3] = 0.01  # the fingers reach under the table top
    refused = reach.scene(None)(low, np.full(16, 0.3))
    assert "hits the table" in refused.note and "segment" in refused.note and refused.kind.startswith("hit the table (")
    # planned from the arm's measured joints, not from home: an arm whose wrist is in the table cannot start
    sunk = low.copy()
    sunk[2, 3] = -0.01
    in_table = IK.solve(sunk, np.asarray(ARM.home)).q
    from_there = reach.scene(None, in_table)(palm, hand_q)
    assert "approach segment at 0%" in from_there.note and "hits the table" in from_there.note
    assert from_there.kind == "hit the table (approach)"
    with pytest.raises(ValueError, match="arm_q must be 6"):
        reach.scene(None, np.zeros(5))

    # points where the half-closed index fingertip is at the pre-grasp, clear of the open hand there
    q_pre = IK.solve(pregrasp_palm(palm, reach.approach_distance), np.asarray(ARM.home)).q
    tip = ARM.link_poses(q_pre, 0.5 * hand_q)["if_ds"][:3, 3]
    blob = tip + np.random.default_rng(6).normal(0.0, 0.003, (30, 3))
    world = CollisionWorld(ARM.description, Table(), cloud=blob)
    assert world.check(ARM.link_poses(q_pre, 0.5 * hand_q)) is not None
    assert world.check(ARM.link_poses(q_pre, 0.0 * hand_q)) is None
    half_only = ArmReachability(ARM, ik=IK, pregrasp_fractions=(0.5,)).scene(blob)(palm, hand_q)
    assert "at the pre-grasp pose" in half_only.note and "scene cloud" in half_only.note
    opened = reach.scene(blob)(palm, hand_q)
    assert opened.note == "" and np.max(opened.pregrasp_q / np.maximum(hand_q, 1e-9)) < 0.5
    with pytest.raises(ValueError, match="pregrasp_fractions"):
        ArmReachability(ARM, ik=IK, pregrasp_fractions=(1.5,)).scene(None)


def test_the_ik_only_check_seeds_from_the_measured_joints_and_says_why_it_refuses():
    from afforddex_core.arm.reachability import ArmReachability

    seeds = []

    class RecordingIk:  # the real IK, recording where each solve starts
        arm = ARM

        def solve(self, world_from_palm, q_current=None):
            seeds.append(None if q_current is None else np.asarray(q_current).copy())
            return IK.solve(world_from_palm, q_current)

    palm = np.eye(4)
    palm[:3, :3] = np.stack([[0, -1.0, 0], [0, 0, 1.0], [-1.0, 0, 0]], axis=1)
    palm[:3, 3] = (-0.075, 0.035, 0.125)
    measured = np.asarray(ARM.home) + 0.05
    check = ArmReachability(ARM, ik=RecordingIk(), motion=False).scene(None, measured)
    ok = check(palm, np.full(16, 0.4))
    assert ok.note == "" and ok.kind == "" and np.allclose(ok.pregrasp_q, 0.2)
    assert np.allclose(seeds[0], measured)  # the pre-grasp from where the arm is, not from home
    far = palm.copy()
    far[:3, 3] = (1.5, 0.0, 0.3)
    refused = check(far, np.full(16, 0.4))
    assert refused.note == "out of the arm's reach" and refused.kind == "out of reach"
