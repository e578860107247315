"""torch Datasets over rebuilt scenes, one per model.

AffordanceSamples (AFM): one item per (scene, group, intention): the scene cloud, the instruction
sentence, the direction one-hot, and the group's affordance map.
GraspSamples (GFM): one item per (scene, grasp): the object's points and the grasp's group affordance
on them, the sentence, the direction, and the grasp (hand root rotation, translation, joints) in the
scene frame.
"""

from __future__ import annotations

import json
from functools import lru_cache
from pathlib import Path

import numpy as np
import torch
from torch.utils.data import Dataset

from afforddex_core.data.scene_index import read_scene_index
from afforddex_core.intention.instruction import DIRECTIONS


def direction_one_hot(direction: str | None) -> torch.Tensor:
    """Six entries in DIRECTIONS order; all zero when the direction is unknown."""
    v = torch.zeros(len(DIRECTIONS))
    if direction in DIRECTIONS:
        v[DIRECTIONS.index(direction)] = 1.0
    return v


@lru_cache(maxsize=64)
def load_scene(path: str) -> dict:
    with np.load(path) as z:
        out = {k: z[k] for k in z.files if k != "meta"}
        out["meta"] = json.loads(str(z["meta"]))
    return out


class _SceneDataset(Dataset):
    def __init__(self, root: Path, objects: set[str] | None = None) -> None:
        self.root = Path(root)
        self.scenes = [s for s in read_scene_index(self.root) if objects is None or s["object"] in objects]
        self.items = [item for s in self.scenes for item in self._items(s)]

    def _path(self, scene: str) -> str:
        return str(self.root / "scenes" / f"{scene}.npz")

    def _items(self, scene: dict) -> list[tuple]:
        raise NotImplementedError

    def __len__(self) -> int:
        return len(self.items)


class AffordanceSamples(_SceneDataset):
    def _items(self, scene: dict) -> list[tuple]:
        return [(scene["scene"], g, k) for g, n in enumerate(scene["sentences"]) for k in range(n)]

    def __getitem__(self, i: int) -> dict:
        scene, g, k = self.items[i]
        z = load_scene(self._path(scene))
        group = z["meta"]["groups"][g]
        return {"points": torch.from_numpy(z["points"]), "normals": torch.from_numpy(z["normals"]),
                "text": group["sentences"][k], "intention": group["intentions"][k], "part": group["part"],
                "direction": direction_one_hot(group["direction"]),
                "affordance": torch.from_numpy(z["affordance"][g].astype(np.float32))}


class GraspSamples(_SceneDataset):
    """object_points: `object_points` of the object's cloud points, evenly strided (repeats when fewer)."""

    def __init__(self, root: Path, objects: set[str] | None = None, object_points: int = 2048) -> None:
        self.object_points = object_points
        super().__init__(root, objects)

    def _items(self, scene: dict) -> list[tuple]:
        return [(scene["scene"], k) for k in range(scene["grasps"])]

    def __getitem__(self, i: int) -> dict:
        scene, k = self.items[i]
        z = load_scene(self._path(scene))
        g = int(z["grasp_group"][k])
        group = z["meta"]["groups"][g]
        on_object = np.flatnonzero(z["object_label"] == 0)
        on_object = on_object[np.round(np.linspace(0, len(on_object) - 1, self.object_points)).astype(int)]
        pose = torch.from_numpy(z["hand_pose"][k])
        return {"object_points": torch.from_numpy(z["points"][on_object]),
                "affordance": torch.from_numpy(z["affordance"][g][on_object].astype(np.float32)),
                "text": group["sentences"][0], "direction": direction_one_hot(group["direction"]),
                "rotation": pose[:3, :3], "translation": pose[:3, 3], "joints": torch.from_numpy(z["joints"][k])}
