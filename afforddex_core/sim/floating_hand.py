"""A hand on a kinematic root (a mocap body) with position-controlled joints: the MuJoCo model that the
grasp construction and the dataset's hold test both start from."""

from __future__ import annotations

from collections.abc import Sequence

import mujoco
import numpy as np

from afforddex_core.robots.description import RobotDescription
from afforddex_core.robots.mjcf import to_mjcf
from afforddex_core.sim.twin_scene import HAND_DAMPING, HAND_FRICTION, HAND_KP, TIMESTEP


def floating_hand_spec(desc: RobotDescription, root: str, joints: Sequence[str],
                       noslip_iterations: int = 0) -> mujoco.MjSpec:
    """The hand's spec: root a mocap body, links gravity-compensated, the twin's damping, friction and
    position gains, one actuator per joint in `joints` limited to the joint's effort."""
    spec = mujoco.MjSpec.from_string(to_mjcf(desc, actuators=False))
    spec.option.timestep = TIMESTEP
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    spec.option.noslip_iterations = noslip_iterations
    spec.option.impratio = 10.0
    spec.body(root).mocap = True
    for body in spec.bodies:
        if body.name and body.name != "world":
            body.gravcomp = 1.0
    for joint in spec.joints:
        joint.damping = [HAND_DAMPING, 0.0, 0.0] if np.ndim(joint.damping) else HAND_DAMPING
    for geom in spec.geoms:
        geom.condim, geom.friction = 4, [HAND_FRICTION, 0.02, 0.001]
    efforts = {j.name: j.effort for j in desc.joints}
    for name in joints:
        act = spec.add_actuator(name=f"{name}_act", target=name, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        act.set_to_position(kp=HAND_KP)
        act.forcerange = [-efforts[name], efforts[name]]
        act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
    return spec
