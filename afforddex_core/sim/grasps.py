"""Constructed grasps of primitive objects and the static hold test that keeps them.

A top grasp: the palm above the object facing down, fingers pointing away from the robot
(+x turned by `yaw`), closing down the far side while the thumb closes on the near side.
The grasp joints are found by closing the hand on the object in MuJoCo (a floating hand
moved kinematically); the hold test then squeezes, lifts 10 cm and holds for 2 s.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from afforddex_core.arm.grasp_plan import GraspGoal, PlanOptions, squeeze_target
from afforddex_core.geometry.rotations import matrix_to_quat
from afforddex_core.robots.leap_hand import LEAP_HAND, LEAP_RIGHT
from afforddex_core.sim.floating_hand import floating_hand_spec
from afforddex_core.sim.objects import SimObject
from afforddex_core.sim.twin_scene import TABLE_FRICTION, TIMESTEP

# Top grasp (model convention): the palm just above the object, the fingers curling down its
# far side, the thumb swinging under the palm onto its near side.
PRESHAPE = np.array([0.0, 0.1, 0.2, 0.1] * 3 + [1.2, 0.5, 0.0, 0.0])
CLOSE_TARGETS = (
    np.array([0.0, 0.9, 1.2, 1.0] * 3 + [1.8, 1.0, 0.6, 0.8]),
    np.array([0.0, 1.0, 1.0, 0.8] * 3 + [1.2, 1.6, 0.8, 0.6]),
)
CLOSE_TARGET = CLOSE_TARGETS[0]
# Object axis in the palm frame (x, y): under the palm, between the thumb and the finger bases.
OFFSETS = ((-0.03, -0.03), (-0.045, -0.03), (-0.03, -0.015), (-0.045, -0.015), (-0.06, -0.03), (-0.06, -0.015))
PALM_GAP = 0.008  # m between the palm's palmar face and the object's top
PALMAR_FACE_Z = -0.0346  # the palm boxes' lowest z in the palm frame
LIFT_HEIGHT, HOLD_S, MIN_RISE = 0.10, 2.0, 0.03
SQUEEZE = PlanOptions().squeeze


@dataclass(frozen=True)
class ConstructedGrasp:
    obj: SimObject
    goal: GraspGoal


@dataclass(frozen=True)
class HoldResult:
    held: bool
    min_rise: float  # m, lowest object rise over the hold
    grasp_q: np.ndarray  # hand joints when closed on the object


def top_grasp_pose(obj: SimObject, offset: tuple[float, float] = OFFSETS[0], yaw: float = 0.0) -> np.ndarray:
    """world_from_palm just above the object: palm z up, palm x = (cos yaw, sin yaw, 0), the object's
    axis through `offset` of the palm frame."""
    x = np.array([np.cos(yaw), np.sin(yaw), 0.0])
    z = np.array([0.0, 0.0, 1.0])
    r = np.stack([x, np.cross(z, x), z], axis=1)
    pose = np.eye(4)
    pose[:3, :3] = r
    centre = np.array([obj.xy[0], obj.xy[1], 0.0])
    pose[:3, 3] = centre - r @ np.array([offset[0], offset[1], 0.0])
    pose[2, 3] = obj.top_z + PALM_GAP - PALMAR_FACE_Z
    return pose


def _floating_hand_model(obj: SimObject) -> mujoco.MjModel:
    spec = floating_hand_spec(LEAP_RIGHT, LEAP_RIGHT.root, LEAP_HAND.names, noslip_iterations=3)
    spec.worldbody.add_geom(name="table", type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.5, 0.5, 0.02],
                            pos=[0.0, 0.0, -0.02], condim=4, friction=[TABLE_FRICTION, 0.02, 0.001])
    obj.add_to(spec)
    return spec.compile()


class _FloatingHand:
    """The LEAP hand on a kinematic palm (a mocap body) with the object on a table."""

    def __init__(self, obj: SimObject) -> None:
        self.model = _floating_hand_model(obj)
        self.data = mujoco.MjData(self.model)
        self.obj_body = self.model.body(obj.name).id
        self.adr = [self.model.joint(n).qposadr[0] for n in LEAP_HAND.names]

    def move(self, seconds: float, palm_from: np.ndarray, palm_to: np.ndarray, ctrl_from: np.ndarray,
             ctrl_to: np.ndarray, on_step=None) -> None:
        steps = max(1, int(seconds / TIMESTEP))
        quat = matrix_to_quat(palm_to[:3, :3])
        for k in range(steps):
            f = (k + 1) / steps
            self.data.ctrl[:] = ctrl_from + f * (ctrl_to - ctrl_from)
            self.data.mocap_pos[0] = palm_from[:3, 3] + f * (palm_to[:3, 3] - palm_from[:3, 3])
            self.data.mocap_quat[0] = quat
            mujoco.mj_step(self.model, self.data)
            if on_step:
                on_step()

    def start(self, palm: np.ndarray, hand_q: np.ndarray) -> float:
        self.data.mocap_pos[0], self.data.mocap_quat[0] = palm[:3, 3], matrix_to_quat(palm[:3, :3])
        self.data.qpos[self.adr] = hand_q
        self.data.ctrl[:] = hand_q
        mujoco.mj_forward(self.model, self.data)
        return float(self.data.xpos[self.obj_body][2])

    @property
    def hand_q(self) -> np.ndarray:
        return self.data.qpos[self.adr].copy()


def _backed_off(palm: np.ndarray, distance: float) -> np.ndarray:
    out = palm.copy()
    out[:3, 3] = palm[:3, 3] + distance * palm[:3, 2]
    return out


def contact_joints(obj: SimObject, palm: np.ndarray, close_target: np.ndarray = CLOSE_TARGET,
                   preshape: np.ndarray = PRESHAPE) -> np.ndarray:
    """Hand joints when the hand, at the grasp pose, has closed on the object (fingers stall there)."""
    sim = _FloatingHand(obj)
    pre = _backed_off(palm, PlanOptions().approach_distance)
    sim.start(pre, preshape)
    sim.move(0.8, pre, palm, preshape, preshape)
    sim.move(0.8, palm, palm, preshape, close_target)
    sim.move(0.3, palm, palm, close_target, close_target)
    return np.clip(sim.hand_q, LEAP_HAND.lower, LEAP_HAND.upper)


def hold_test(obj: SimObject, palm: np.ndarray, grasp_q: np.ndarray, preshape: np.ndarray = PRESHAPE,
              squeeze: float = SQUEEZE) -> HoldResult:
    """Replay the executed plan with a kinematic palm: approach while shaping the hand from the pre-shape
    to the grasp joints, squeeze, lift 10 cm, hold 2 s; held if the object stayed 3 cm up throughout."""
    sim = _FloatingHand(obj)
    pre = _backed_off(palm, PlanOptions().approach_distance)
    z0 = sim.start(pre, preshape)
    sim.move(0.3, pre, pre, preshape, preshape)
    s = PlanOptions().close_start
    mid = pre.copy()
    mid[:3, 3] = pre[:3, 3] + s * (palm[:3, 3] - pre[:3, 3])
    sim.move(1.0 * s, pre, mid, preshape, preshape)
    sim.move(1.0 * (1.0 - s), mid, palm, preshape, grasp_q)
    mask = np.array([not n.endswith("_abd") for n in LEAP_HAND.names])
    squeezed = squeeze_target(grasp_q, preshape, squeeze, mask, LEAP_HAND)
    sim.move(0.5, palm, palm, grasp_q, squeezed)
    up = palm.copy()
    up[2, 3] += LIFT_HEIGHT
    sim.move(1.0, palm, up, squeezed, squeezed)
    rises: list[float] = []
    sim.move(HOLD_S, up, up, squeezed, squeezed, on_step=lambda: rises.append(float(sim.data.xpos[sim.obj_body][2]) - z0))
    min_rise = float(min(rises))
    return HoldResult(min_rise >= MIN_RISE, min_rise, grasp_q)


def candidate_poses(obj: SimObject) -> list[np.ndarray]:
    """Top grasps at the palm offsets, in order."""
    return [top_grasp_pose(obj, offset) for offset in OFFSETS]


def construct_grasp(obj: SimObject) -> tuple[ConstructedGrasp, HoldResult] | None:
    """The first candidate grasp that passes the hold test, or None."""
    for palm in candidate_poses(obj):
        for target in CLOSE_TARGETS:
            grasp_q = contact_joints(obj, palm, target)
            result = hold_test(obj, palm, grasp_q)
            if result.held:
                return ConstructedGrasp(obj, GraspGoal(palm, grasp_q, PRESHAPE)), result
    return None
