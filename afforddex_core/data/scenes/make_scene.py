"""One scene from the release: place and settle the object, move its grasps in, drop those whose hand or
wrist hits the support, render and fuse the five views, label the points, and compute the affordance
ground truth, per-grasp contact maps and part masks."""

from __future__ import annotations

import json

import numpy as np
import torch

from afforddex_core.data.objects.instance import ObjectInstance
from afforddex_core.data.scenes.affordance import contact_maps, group_affordance, hand_distances, smoothing_matrix
from afforddex_core.data.scenes.clearance import SupportClearance
from afforddex_core.data.scenes.cloud import render_scene
from afforddex_core.data.scenes.placement import place
from afforddex_core.data.synthesis.groups import SYNTH_DIRECTIONS
from afforddex_core.data.synthesis.hand_frames import grasp_frame
from afforddex_core.geometry.rotations import quat_to_matrix
from afforddex_core.hand.model import HandModel
from afforddex_core.intention.directions import WORLD_AXES, snap
from afforddex_core.intention.sentence import compose_sentence


class SceneError(ValueError):
    """A scene that cannot be made (the object falls off its support, no grasp is left)."""


TURN_ORDER = (0, 2, 1, 3)  # scene k of an object: opposite sides first, then the two between
MAX_SCENES_PER_OBJECT = len(TURN_ORDER)


def quarter_turns(obj: ObjectInstance, scene_index: int) -> int:
    """The object's quarter turns in its scene `scene_index`: four scenes show four different sides."""
    if not 0 <= scene_index < MAX_SCENES_PER_OBJECT:
        raise ValueError(f"scene index {scene_index}: an object has {MAX_SCENES_PER_OBJECT} scenes (quarter turns)")
    return (obj.index + TURN_ORDER[scene_index]) % 4


def make_scene(obj: ObjectInstance, grasps: list[dict], model: HandModel, scene_index: int, seed: int) -> dict:
    """Arrays and metadata of one scene (see docs/dataset.md for each field)."""
    if not grasps:
        raise SceneError(f"{obj.name} has no grasps to place")
    placement = place(obj, quarter_turns(obj, scene_index))
    to_scene = placement.scene_from_object
    hand_in_object = np.stack([_pose(g) for g in grasps])
    hand_in_scene = to_scene @ hand_in_object
    joints = torch.tensor([g["joints"] for g in grasps], dtype=model.dtype)
    pose = model.forward(torch.as_tensor(hand_in_scene[:, :3, :3], dtype=model.dtype),
                         torch.as_tensor(hand_in_scene[:, :3, 3], dtype=model.dtype), joints)
    links = pose.links.detach().numpy().astype(float)
    clearance = SupportClearance(placement.support, model.shapes, model.link_names, grasp_frame(model.name))
    keep = np.array([clearance.hits(links[i]) is None for i in range(len(grasps))])
    if not keep.any():
        raise SceneError(f"{obj.name}: every grasp hits the support in scene {scene_index}")
    try:
        cloud = render_scene(obj, to_scene, placement.support, seed)
    except ValueError as exc:  # the views see too little of a small object for the cloud's points, even at 1 mm
        raise SceneError(f"{obj.name}, scene {scene_index}: {exc}") from exc
    surfaces = model.surface_points(pose)[0].detach().numpy()[keep]
    kept = [g for g, k in zip(grasps, keep, strict=True) if k]
    # each kept grasp's group in the scene: its part and the world direction its object-frame direction turned to
    of = [(g["part"], snap(to_scene[:3, :3] @ WORLD_AXES[g["direction"]], SYNTH_DIRECTIONS + ("down",))) for g in kept]
    keys = sorted(set(of))
    group_of = np.array([keys.index(k) for k in of], np.int16)
    members = [np.flatnonzero(group_of == k) for k in range(len(keys))]
    distances = hand_distances(cloud.points, surfaces)
    smooth = smoothing_matrix(cloud.points)
    groups = []
    for k, (part, direction) in enumerate(keys):
        intentions = kept[int(members[k][0])]["intentions"]
        groups.append({"part": part, "direction": direction, "intentions": intentions,
                       "sentences": [compose_sentence(obj.category, i, part, direction) for i in intentions]})
    viewer = cloud.viewer.frame
    return {
        "points": cloud.points.astype(np.float32), "normals": cloud.normals.astype(np.float32),
        "object_label": cloud.object_label, "part_label": cloud.part_label,
        "scene_from_object": to_scene.astype(np.float32),
        "hand_pose": hand_in_scene[keep].astype(np.float32), "joints": joints.numpy()[keep].astype(np.float32),
        "grasp_group": group_of,
        "grasp_index": np.flatnonzero(keep).astype(np.int16),
        "affordance": group_affordance(distances, members, smooth).astype(np.float16),
        "contact": contact_maps(distances, smooth).astype(np.float16),
        "part_mask": np.stack([cloud.part_label == obj.parts.index(p) for p, _ in keys]),
        "viewer_rgb": viewer.rgb, "viewer_pose": viewer.pose.astype(np.float32),
        "meta": json.dumps({"object": obj.name, "category": obj.category, "hand": model.config.name, "parts": list(obj.parts),
                            "support": obj.support, "scene": scene_index,
                            "quarter_turns": placement.quarter_turns, "groups": groups,
                            "dropped_grasps": int((~keep).sum())}),
    }


def _pose(g: dict) -> np.ndarray:
    m = np.eye(4)
    m[:3, :3], m[:3, 3] = quat_to_matrix(g["quat_wxyz"]), g["translation"]
    return m
