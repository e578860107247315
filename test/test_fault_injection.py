"""The mock drivers break on purpose when told to: silence, freeze, noise."""

from __future__ import annotations

import time

import numpy as np
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from afforddex_core.robots.gen3 import GEN3_6DOF, GEN3_HOME
from afforddex_ros.conversions import s_to_duration
from ros_fixtures import driver, wait_for


def test_silence_stops_the_state_stream(probe, launch):
    arrivals = probe.collect(JointState, "/joint_states")  # subscribe first: discovery can take a while
    launch([driver("mock_gen3_driver", fault_silence_after_s=4.0)])
    wait_for(lambda: arrivals, 30, "first joint states")
    wait_for(lambda: time.monotonic() - arrivals[-1][0] > 1.0, 10, "the stream to go silent")
    count = len(arrivals)
    time.sleep(0.5)
    assert len(arrivals) == count, "states kept coming after the silence fault"


def test_freeze_keeps_publishing_but_stops_motion(probe, launch):
    launch([driver("mock_gen3_driver", fault_freeze_after_s=2.0)])
    probe.collect(JointState, "/joint_states")
    pub = probe.node.create_publisher(JointTrajectory, "/joint_trajectory_controller/joint_trajectory", 10)
    wait_for(lambda: probe.messages("/joint_states") and pub.get_subscription_count(), 30, "the mock arm")
    goal = np.array(GEN3_HOME) + 0.5
    pub.publish(JointTrajectory(joint_names=list(GEN3_6DOF.names), points=[
        JointTrajectoryPoint(positions=list(goal), time_from_start=s_to_duration(5.0))]))
    time.sleep(3.0)
    a = np.asarray(probe.messages("/joint_states")[-1].position)
    time.sleep(0.5)
    b = np.asarray(probe.messages("/joint_states")[-1].position)
    assert np.array_equal(a, b), "a frozen arm must not move"
    assert np.max(np.abs(a - goal)) > 0.1, "the freeze must stop it short of the goal"


def test_noise_is_added_to_published_positions(probe, launch):
    launch([driver("mock_leap_driver", fault_noise_std=0.01, fault_seed=3)])
    probe.collect(JointState, "/leap_hand/joint_states")
    wait_for(lambda: len(probe.messages("/leap_hand/joint_states")) >= 50, 30, "50 hand states")
    q = np.array([m.position for m in probe.messages("/leap_hand/joint_states")])
    assert 0.005 < q.std() < 0.02
