"""Viewer-relative direction words -> world-frame approach directions, snapped to six axes.

World labels (the canonical viewer stands at the robot base looking along +x, z up):
front = -x (the side facing the robot), back = +x, left = +y, right = -y, up = +z, down = -z.
A direction is the unit vector from the object towards the side the hand comes from.

Viewer words are relative to the camera (optical frame: x right, y down, z forward):
left = -x_cam, right = +x_cam, front = -z_cam (towards the camera), back = +z_cam.
Up and down follow gravity, not the image, so "from above" stays world-up for a wrist
camera looking steeply down. Horizontal words are projected onto the table plane before
snapping; only when the projection vanishes (front/back seen from straight above) are all
six axes candidates.
"""

from __future__ import annotations

import numpy as np

from afforddex_core.intention.instruction import DIRECTIONS

WORLD_AXES: dict[str, np.ndarray] = {
    "front": np.array([-1.0, 0.0, 0.0]), "back": np.array([1.0, 0.0, 0.0]),
    "left": np.array([0.0, 1.0, 0.0]), "right": np.array([0.0, -1.0, 0.0]),
    "up": np.array([0.0, 0.0, 1.0]), "down": np.array([0.0, 0.0, -1.0]),
}
_CAMERA_VECTORS: dict[str, np.ndarray] = {
    "left": np.array([-1.0, 0.0, 0.0]), "right": np.array([1.0, 0.0, 0.0]),
    "front": np.array([0.0, 0.0, -1.0]), "back": np.array([0.0, 0.0, 1.0]),
}
# world_from_camera rotation of the canonical viewer: optical z along +x, image right = -y.
CANONICAL_CAMERA_ROTATION = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])
_MIN_HORIZONTAL = 0.3


def snap(vector: np.ndarray, candidates: tuple[str, ...] = DIRECTIONS) -> str:
    """The label of the candidate axis nearest in angle to `vector`."""
    v = np.asarray(vector, dtype=float)
    return max(candidates, key=lambda name: float(WORLD_AXES[name] @ v))


def view_to_world(view_word: str, world_from_camera: np.ndarray | None = None) -> tuple[str, np.ndarray]:
    """(world label, unit world vector) for a viewer-relative word; the canonical viewer if no pose."""
    if view_word not in DIRECTIONS:
        raise ValueError(f"direction {view_word!r} is not one of {DIRECTIONS}")
    if view_word in ("up", "down"):
        return view_word, WORLD_AXES[view_word].copy()
    rotation = CANONICAL_CAMERA_ROTATION if world_from_camera is None else np.asarray(world_from_camera)[:3, :3]
    if not np.all(np.isfinite(rotation)) or abs(np.linalg.det(rotation) - 1.0) > 1e-3:
        raise ValueError("camera pose rotation is not a proper rotation matrix")
    v = rotation @ _CAMERA_VECTORS[view_word]
    horizontal = v.copy()
    horizontal[2] = 0.0
    if np.linalg.norm(horizontal) >= _MIN_HORIZONTAL:
        label = snap(horizontal, ("front", "back", "left", "right"))
    else:
        label = snap(v)
    return label, WORLD_AXES[label].copy()
