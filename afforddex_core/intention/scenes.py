"""Rendered scenes for commands in which the image must decide: "mug@front" is the demo mug
(handle towards +y, world left) seen by a camera on the world's front (-x) side."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from afforddex_core.perception.camera import look_at

CAMERA_SIDES: dict[str, tuple[float, float]] = {  # side -> (x, y) direction from the object to the camera
    "front": (-1.0, 0.0), "back": (1.0, 0.0), "left": (0.0, 1.0), "right": (0.0, -1.0),
}
_DISTANCE, _HEIGHT, _TARGET_Z = 0.45, 0.30, 0.05


@dataclass(frozen=True)
class SceneImage:
    rgb: np.ndarray  # (H, W, 3) uint8
    world_from_camera: np.ndarray  # (4, 4)


def camera_pose(side: str) -> np.ndarray:
    if side not in CAMERA_SIDES:
        raise ValueError(f"camera side {side!r} is not one of {sorted(CAMERA_SIDES)}")
    dx, dy = CAMERA_SIDES[side]
    return look_at((dx * _DISTANCE, dy * _DISTANCE, _HEIGHT), (0.0, 0.0, _TARGET_Z))


def render_scene(spec: str) -> SceneImage:
    """Render "<scene>@<camera side>"; the only scene so far is the demo mug on its table."""
    name, _, side = spec.partition("@")
    if name != "mug":
        raise ValueError(f"unknown scene {name!r} in {spec!r} (known: mug)")
    from afforddex_core.perception.demo_scene import mug_scene

    pose = camera_pose(side)
    view = mug_scene().render(pose)
    return SceneImage(view.frame.rgb, pose)
