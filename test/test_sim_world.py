"""The twin: grasps constructed and held statically lift when executed, in process and across ROS; its reset
sets the scene again."""

from __future__ import annotations

import numpy as np
import pytest
from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import JointState
from std_srvs.srv import Trigger
from test_grasp_dispatch import GoalRun

from afforddex_core.robots.gen3 import GEN3_HOME
from afforddex_core.sim.benchmark import random_objects
from afforddex_core.sim.execute import execute_grasp
from afforddex_core.sim.grasps import construct_grasp, hold_test
from afforddex_core.sim.objects import SimObject
from afforddex_core.sim.twin import Twin
from afforddex_core.sim.twin_scene import TwinScene
from ros_fixtures import driver, wait_for

OBJECT = SimObject("cylinder", (0.04, 0.08))


@pytest.fixture(scope="module")
def cylinder_grasp():
    found = construct_grasp(OBJECT)
    assert found is not None, "no constructed grasp holds the default cylinder"
    return found[0]


@pytest.mark.parametrize("obj", random_objects(3, seed=7), ids=lambda o: o.kind)
def test_constructed_grasps_lift_on_the_twin(obj):
    found = construct_grasp(obj)
    assert found is not None
    result = execute_grasp(Twin(TwinScene(obj)), found[0].goal)
    assert result.lifted and result.min_rise >= 0.03, result
    assert [p for p, _ in result.phases][:5] == ["approach", "pregrasp", "grasp", "squeeze", "lift"]
    assert result.real_time_factor > 1.0


def test_an_empty_hand_lifts_nothing(cylinder_grasp):
    open_hand = np.zeros(16)
    assert not hold_test(OBJECT, cylinder_grasp.goal.world_from_palm, open_hand).held


def test_scene_reset_puts_the_object_back_and_keeps_the_clock(cylinder_grasp):
    twin = Twin(TwinScene(OBJECT))
    start = twin.state()
    assert execute_grasp(twin, cylinder_grasp.goal).lifted
    before = twin.state()
    twin.reset_scene(np.asarray(GEN3_HOME), np.zeros(16))
    after = twin.state()
    assert after.time == before.time > 0.0
    np.testing.assert_allclose(after.object_pose, start.object_pose, atol=1e-9)
    np.testing.assert_allclose(after.arm_q, GEN3_HOME)
    assert not after.hand_q.any() and not after.arm_qd.any()


def test_sim_world_lifts_the_object_through_grasp_dispatch(probe, launch, cylinder_grasp):
    probe.collect(PoseStamped, "/afforddex/object_pose")
    probe.collect(JointState, "/leap_hand/joint_states")
    probe.collect(JointState, "/joint_states")
    launch([driver("sim_world", object_kind="cylinder", object_size=list(OBJECT.size)),
            driver("grasp_dispatch", silence_timeout_s=2.0)], name="twin")
    wait_for(lambda: probe.messages("/afforddex/object_pose") and probe.messages("/leap_hand/joint_states"), 60,
             "the twin's states")
    z0 = probe.messages("/afforddex/object_pose")[-1].pose.position.z
    run = GoalRun(probe, cylinder_grasp.goal)
    wrapped = run.wait(120)
    assert wrapped.result.success, wrapped.result.message
    assert wrapped.result.lifted, wrapped.result.message
    z = probe.messages("/afforddex/object_pose")[-1].pose.position.z
    assert z - z0 >= 0.03
    reply = probe.call(Trigger, "/sim_world/reset", Trigger.Request())  # the scene set again: the object back
    assert reply.success and "object at its start pose" in reply.message, reply.message
    # states published before the reset may still arrive after its reply: wait for the reset ones
    wait_for(lambda: abs(probe.messages("/afforddex/object_pose")[-1].pose.position.z - z0) < 1e-3, 10,
             "the object back at its start height")
    wait_for(lambda: np.allclose(probe.messages("/joint_states")[-1].position, GEN3_HOME, atol=1e-3), 10,
             "the arm back at home")
