"""The twin's MuJoCo model: Gen3 + LEAP on the table, a shelf, one object."""

from __future__ import annotations

from dataclasses import dataclass, field

import mujoco
import numpy as np

from afforddex_core.arm.arm_model import ArmModel
from afforddex_core.perception.camera import Intrinsics
from afforddex_core.robots.gen3 import GEN3
from afforddex_core.robots.leap_hand import LEAP_EFFORT
from afforddex_core.robots.mjcf import to_mjcf
from afforddex_core.sim.objects import SimObject

ARM_KP, ARM_DAMPING = 400.0, 40.0  # stiff like the Gen3's own joint controllers
HAND_KP, HAND_DAMPING = 4.0, 0.1  # LEAP's Dynamixels under current limit
TIMESTEP = 0.002
HAND_FRICTION = 1.5  # LEAP's silicone finger pads
TABLE_FRICTION = 0.5  # a laminated table top


@dataclass(frozen=True)
class TwinScene:
    obj: SimObject | None = field(default_factory=lambda: SimObject("cylinder", (0.035, 0.06)))
    arm: ArmModel = field(default_factory=ArmModel)
    shelf: bool = True
    wrist_camera: Intrinsics | None = None  # add the Gen3's wrist depth camera (see wrist_camera.py)

    def build(self) -> mujoco.MjModel:
        return self.spec().compile()

    def spec(self) -> mujoco.MjSpec:
        spec = mujoco.MjSpec.from_string(to_mjcf(self.arm.description, actuators=False))
        spec.option.timestep = TIMESTEP
        spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
        spec.option.noslip_iterations = 3
        spec.option.impratio = 10.0  # stiff friction: grasped objects do not creep
        base = spec.body(GEN3.root)
        base.pos = self.arm.base[:3, 3]
        for body in spec.bodies:
            if body.name and body.name != "world":
                body.gravcomp = 1.0
        for joint in spec.joints:
            is_arm = any(joint.name == j.name for j in GEN3.joints)
            damping = ARM_DAMPING if is_arm else HAND_DAMPING
            joint.damping = [damping, 0.0, 0.0] if np.ndim(joint.damping) else damping  # a 3-vector in mujoco 4
            joint.armature = 0.05 if is_arm else 0.001
        for geom in spec.geoms:  # the robot's geoms; the hand's are rubber-padded
            geom.condim = 4
            geom.friction = [HAND_FRICTION, 0.02, 0.001]
        for j in self.arm.arm.joints:
            act = spec.add_actuator(name=f"{j.name}_act", target=j.name, trntype=mujoco.mjtTrn.mjTRN_JOINT)
            act.set_to_position(kp=ARM_KP)
            act.forcerange = [-80.0, 80.0]
            act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
        for j in self.arm.hand.joints:
            act = spec.add_actuator(name=f"{j.name}_act", target=j.name, trntype=mujoco.mjtTrn.mjTRN_JOINT)
            act.set_to_position(kp=HAND_KP)
            act.forcerange = [-LEAP_EFFORT, LEAP_EFFORT]
            act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
        world = spec.worldbody
        world.add_geom(name="table", type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.9, 0.7, 0.02], pos=[-0.2, 0.0, -0.02],
                       rgba=[0.55, 0.45, 0.35, 1.0], condim=4, friction=[TABLE_FRICTION, 0.02, 0.001])
        if self.shelf:  # a board on two legs, behind the object
            world.add_geom(name="shelf", type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.12, 0.3, 0.01],
                           pos=[0.42, 0.0, 0.3], rgba=[0.6, 0.5, 0.4, 1.0])
            for y in (-0.28, 0.28):
                world.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.1, 0.01, 0.15], pos=[0.42, y, 0.15],
                               rgba=[0.6, 0.5, 0.4, 1.0])
        world.add_light(pos=[0.0, 0.0, 1.5], dir=[0.0, 0.0, -1.0])
        if self.obj is not None:
            self.obj.add_to(spec)
        if self.wrist_camera is not None:
            from afforddex_core.sim.wrist_camera import add_wrist_camera

            add_wrist_camera(spec, self.wrist_camera)
            spec.visual.global_.offwidth = max(spec.visual.global_.offwidth, self.wrist_camera.width)
            spec.visual.global_.offheight = max(spec.visual.global_.offheight, self.wrist_camera.height)
        return spec
