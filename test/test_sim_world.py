"""The twin: grasps constructed and held statically lift when executed, in process and across ROS."""

from __future__ import annotations

import numpy as np
import pytest
from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import JointState
from test_grasp_dispatch import GoalRun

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


def test_sim_world_lifts_the_object_through_grasp_dispatch(probe, launch, cylinder_grasp):
    probe.collect(PoseStamped, "/afforddex/object_pose")
    probe.collect(JointState, "/leap_hand/joint_states")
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
