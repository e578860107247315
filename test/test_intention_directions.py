"""Viewer-relative directions -> world axes through the camera pose."""

from __future__ import annotations

import math

import numpy as np
import pytest

from afforddex_core.intention.directions import WORLD_AXES, snap, view_to_world
from afforddex_core.intention.offline import OfflineParser
from afforddex_core.perception.camera import look_at

# 12 azimuths around the object (off the 45-degree ties) at three heights
POSES = [(math.radians(az), h) for az in range(10, 360, 30) for h in (0.1, 0.4, 0.8)]


def _expected(eye: np.ndarray, word: str) -> str:
    forward = -eye.copy()
    forward[2] = 0.0
    forward /= np.linalg.norm(forward)
    left = np.cross([0.0, 0.0, 1.0], forward)  # the viewer's left, on the table plane
    vector = {"left": left, "right": -left, "front": -forward, "back": forward}[word]
    return max(("front", "back", "left", "right"), key=lambda n: WORLD_AXES[n] @ vector)


@pytest.fixture(scope="module")
def parser():
    return OfflineParser()


@pytest.mark.parametrize("azimuth, height", POSES)
def test_from_the_left_maps_to_the_viewers_left_in_the_world(parser, azimuth, height):
    eye = np.array([0.6 * math.cos(azimuth), 0.6 * math.sin(azimuth), height])
    pose = look_at(eye, (0.0, 0.0, 0.05))
    for word in ("left", "right", "front", "back"):
        ins = parser.parse(f"pick up the mug from the {word}", world_from_camera=pose)
        assert ins.direction_view == word
        assert ins.direction == _expected(eye, word), (np.degrees(azimuth), height, word)
        assert np.allclose(ins.direction_world, WORLD_AXES[ins.direction])


def test_canonical_viewer_without_a_pose():
    assert view_to_world("left")[0] == "left" and view_to_world("front")[0] == "front"
    assert view_to_world("right")[0] == "right" and view_to_world("back")[0] == "back"


def test_up_and_down_follow_gravity_even_for_a_steep_camera():
    steep = look_at((0.05, 0.0, 0.8), (0.0, 0.0, 0.0))
    assert view_to_world("up", steep)[0] == "up" and view_to_world("down", steep)[0] == "down"


def test_camera_on_the_right_side_turns_left_into_front():
    # a camera on the world's right (-y) looking at the object: its left is the world's front (-x)
    pose = look_at((0.0, -0.6, 0.3), (0.0, 0.0, 0.0))
    assert view_to_world("left", pose)[0] == "front"


def test_bad_pose_and_word_are_rejected():
    with pytest.raises(ValueError):
        view_to_world("sideways")
    with pytest.raises(ValueError):
        view_to_world("left", np.zeros((4, 4)))
    assert snap(np.array([0.1, -0.9, 0.2])) == "right"
