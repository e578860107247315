"""The demo bag: a mug on a table seen by the Gen3's wrist camera along a path, made deterministically."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from afforddex_core.perception.bags import FrameBagWriter
from afforddex_core.perception.camera import Intrinsics
from afforddex_core.perception.demo_command import DEMO_COMMAND
from afforddex_core.perception.demo_scene import mug_scene
from afforddex_core.perception.wrist_path import WristCamera, circle_views, solve_camera_pose
from afforddex_core.robots.description import Pose
from afforddex_core.robots.gen3 import GEN3_6DOF, GEN3_HOME

DEMO_BASE = Pose.from_rpy((-0.55, 0.0, 0.0), (0.0, 0.0, 0.0))  # world_from_base of the arm
START = 1_800_000_000.0  # s, first stamp (fixed, so the bag's content is reproducible)
JOINT_RATE = 20.0  # Hz


def demo_path(views: int = 6) -> tuple[WristCamera, list[np.ndarray]]:
    camera = WristCamera(base=DEMO_BASE.matrix)
    targets = circle_views((0.0, 0.0, 0.05), 0.32, 0.28, np.linspace(130.0, 230.0, views))
    qs: list[np.ndarray] = []
    for target in targets:
        qs.append(solve_camera_pose(camera, target, seed=qs[-1] if qs else GEN3_HOME))
    return camera, qs


def make_demo_bag(path: str | Path, views: int = 6, noise_std: float = 0.0015, seed: int = 0) -> Path:
    """Write the demo bag: the arm moves between `views` stops; one depth frame at each stop."""
    path = Path(path)
    scene = mug_scene()
    camera, qs = demo_path(views)
    names = GEN3_6DOF.names
    move, hold = 0.6, 0.4  # s between stops, s at each stop
    with FrameBagWriter(path) as bag:
        bag.command(DEMO_COMMAND, START)
        t, q_prev = START, qs[0]
        for k, q in enumerate(qs):
            steps = int(move * JOINT_RATE) if k else 1
            for s in range(1, steps + 1):  # move from the previous stop, publishing the arm state
                qi = q_prev + (q - q_prev) * s / steps
                t += 1.0 / JOINT_RATE
                bag.joints(names, qi, t)
                bag.pose(camera.pose(qi), t)
            for s in range(int(hold * JOINT_RATE)):
                t += 1.0 / JOINT_RATE
                bag.joints(names, q, t)
                bag.pose(camera.pose(q), t)
                if s == int(hold * JOINT_RATE) // 2:
                    view = scene.render(camera.pose(q), Intrinsics.default(), noise_std, seed + k, stamp=t)
                    bag.depth(view.frame)
                    if k == 0:
                        bag.rgb(view.frame.rgb, t)
            q_prev = q
    return path
