"""Training items for AFM and GFM from a rebuilt scene directory, split by objects.

AFM items: a random subset of `points` scene points (fixed per item for validation), the sentence, the
direction one-hot and the group's affordance there. GFM items: `points` evenly strided points of the
whole scene cloud (object and support, as the planner sees a fused cloud), the group's affordance on
them, the sentence, the direction and the grasp. The validation set is the split's test objects of
seen categories; the unseen categories' objects are never loaded in training.
"""

from __future__ import annotations

import hashlib
from collections import defaultdict
from pathlib import Path

import numpy as np
import torch
from torch.utils.data import Dataset

from afforddex_core.affordance.category_mask import mask_category
from afforddex_core.data.datasets import direction_one_hot, load_scene
from afforddex_core.data.scene_index import read_scene_index
from afforddex_core.data.splits import Split, make_split
from afforddex_core.training.fixture_crop import FixtureCrop
from afforddex_core.training.scene_normals import EstimatedNormals
from afforddex_core.training.shape_augment import ShapeAugment


def dataset_split(root: Path, split: str) -> tuple[Split, list[dict]]:
    index = read_scene_index(root)
    return make_split(split, split_entries(index)), index


def split_entries(index: list[dict]) -> list[tuple[str, int, str]]:
    """(category, index, name) of every object of a scene index. A built object's name is `<category>_<NNN>`; a
    user mesh's (`user_<file>`, or any other) gets its place among its category's such objects, by name, so that
    the split's every-n-th rule holds out some of the user's objects too."""
    categories = {s["object"]: s["category"] for s in index}
    entries, others = [], defaultdict(list)
    for name, category in categories.items():
        head, _, number = name.rpartition("_")
        if head == category and number.isdigit():
            entries.append((category, int(number), name))
        else:
            others[category].append(name)
    return entries + [(category, k, name) for category, names in others.items() for k, name in enumerate(sorted(names))]


def data_hash(root: Path) -> str:
    """sha1 over the scene index and every scene file: a checkpoint names the exact data it was trained on
    (the index alone would not change when labels are recomputed)."""
    h = hashlib.sha1(Path(root, "index.json").read_bytes())
    for path in sorted(Path(root, "scenes").glob("*.npz")):
        h.update(path.name.encode())
        h.update(path.read_bytes())
    return h.hexdigest()


def split_objects(root: Path, split: str) -> tuple[set[str], set[str], set[str]]:
    """(train, validation = seen test objects, unseen test objects) object names."""
    sp, index = dataset_split(root, split)
    categories = {s["object"]: s["category"] for s in index}
    unseen = set(sp.unseen)
    val = {o for o in sp.test if categories.get(o) not in unseen}
    return set(sp.train), val, {o for o in sp.test if categories.get(o) in unseen}


def target_map(z: dict, target: str, group: int, grasp: int | None) -> np.ndarray:
    """(N,) float32 map of a scene: the group's affordance, grasp `grasp`'s contact map, or the part mask."""
    if target == "affordance" or (target == "contact" and grasp is None):
        return z["affordance"][group].astype(np.float32)
    if target == "contact":
        return z["contact"][grasp].astype(np.float32)
    if target == "part":
        return z["part_mask"][group].astype(np.float32)
    raise ValueError(f"unknown target map {target!r}")


class _Scenes(Dataset):
    def __init__(self, root: Path, objects: set[str], points: int, seed: int = 0, fixed: bool = False,
                 target: str = "affordance", masked: bool = False) -> None:
        self.root, self.points, self.seed, self.fixed, self.target = Path(root), points, seed, fixed, target
        self.masked = masked  # the category's name masked in every sentence (category_mask)
        index = read_scene_index(self.root)
        self.scenes = [s for s in index if s["object"] in objects]
        self.items = [item for s in self.scenes for item in self._items(s)]
        self.epoch = 0

    def _items(self, scene: dict) -> list[tuple]:
        raise NotImplementedError

    def _scene(self, name: str) -> dict:
        return load_scene(str(self.root / "scenes" / f"{name}.npz"))

    def _rng(self, i: int) -> np.random.Generator:
        return np.random.default_rng([self.seed, i] if self.fixed else [self.seed, self.epoch, i])

    def group_sentences(self, z: dict, group: int) -> list[str]:
        """The sentences of a scene's group, as the model reads them."""
        meta = z["meta"]
        sentences = meta["groups"][group]["sentences"]
        return [mask_category(s, meta["category"]) for s in sentences] if self.masked else list(sentences)

    def sentences(self) -> list[str]:
        out = []
        for s in self.scenes:
            z = self._scene(s["scene"])
            for g in range(len(z["meta"]["groups"])):
                out += self.group_sentences(z, g)
        return out

    def __len__(self) -> int:
        return len(self.items)


class AffordanceItems(_Scenes):
    """AFM items; `augment` (training only) turns and stretches each item's cloud (shape_augment.py); with
    `estimated_normals` each item's normals are those estimated on its scene's whole cloud, as the planner
    estimates them (scene_normals.py), instead of the dataset's mesh normals; with `crop_fixtures` each item's
    points are drawn from those the known-fixture gate keeps (fixture_crop.py); with `fixture_flags` each item's normals
    are followed by the gate's flag, 1 on a fixture point ((N, 4) an item)."""

    def __init__(self, *args, augment: ShapeAugment | None = None, estimated_normals: bool = False,
                 crop_fixtures: bool = False, fixture_flags: bool = False, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.augment = augment
        self.estimated = EstimatedNormals() if estimated_normals else None
        gate = FixtureCrop(normals=self.estimated) if crop_fixtures or fixture_flags else None
        self.crop = gate if crop_fixtures else None
        self.flags = gate if fixture_flags else None

    def _items(self, scene: dict) -> list[tuple]:
        return [(scene["scene"], g, k) for g, n in enumerate(scene["sentences"]) for k in range(n)]

    def __getitem__(self, i: int) -> dict:
        name, g, k = self.items[i]
        z = self._scene(name)
        pool = None if self.crop is None else self.crop(name, z["points"])
        n = len(z["points"]) if pool is None else len(pool)
        rng = self._rng(i)
        pick = rng.choice(n, size=self.points, replace=n < self.points)
        if pool is not None:
            pick = pool[pick]
        group = z["meta"]["groups"][g]
        members = np.flatnonzero(z["grasp_group"] == g)
        grasp = int(rng.choice(members)) if self.target == "contact" and len(members) else None
        normals = z["normals"] if self.estimated is None else self.estimated(name, z["points"])
        points, normals = z["points"][pick], normals[pick]
        if self.augment is not None:
            points, normals = self.augment(points, normals, rng)
        if self.flags is not None:
            flag = self.flags.flags(name, z["points"])[pick].astype(normals.dtype)
            normals = np.concatenate([normals, flag[:, None]], axis=1)
        return {"points": torch.from_numpy(points), "normals": torch.from_numpy(normals),
                "affordance": torch.from_numpy(target_map(z, self.target, g, grasp)[pick]),
                "text": self.group_sentences(z, g)[k], "direction": direction_one_hot(group["direction"])}


class SupportItems(_Scenes):
    """Support segmenter items: one per scene, a random subset of `points` scene points (fixed per item for
    validation), their normals and labels, 1 on the support (shelf or table), 0 on the object. With
    `support_scenes` (data/scenes/support_scenes.py) the swapped scenes of these objects and any shelf-alone scenes
    there are items too (marked "extra": read from that directory)."""

    def __init__(self, *args, support_scenes: Path | None = None, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.extra = Path(support_scenes) if support_scenes else None
        if self.extra is not None:
            objects = {s["object"] for s in self.scenes}
            index = read_scene_index(self.extra)
            self.items += [(s["scene"], "extra") for s in index if s["object"] is None or s["object"] in objects]

    def _items(self, scene: dict) -> list[tuple]:
        return [(scene["scene"],)]

    def sentences(self) -> list[str]:
        return []  # the segmenter reads no text

    def __getitem__(self, i: int) -> dict:
        item = self.items[i]
        z = self._scene(item[0]) if len(item) == 1 else load_scene(str(self.extra / "scenes" / f"{item[0]}.npz"))
        n = len(z["points"])
        pick = self._rng(i).choice(n, size=self.points, replace=n < self.points)
        return {"points": torch.from_numpy(z["points"][pick]), "normals": torch.from_numpy(z["normals"][pick]),
                "support": torch.from_numpy((z["object_label"][pick] != 0).astype(np.float32))}


class GraspItems(_Scenes):
    def _items(self, scene: dict) -> list[tuple]:
        return [(scene["scene"], k) for k in range(scene["grasps"])]

    def __getitem__(self, i: int) -> dict:
        name, k = self.items[i]
        z = self._scene(name)
        n = len(z["points"])
        offset = int(self._rng(i).integers(max(n // self.points, 1)))
        pick = (np.arange(self.points) * max(n // self.points, 1) + offset) % n
        g = int(z["grasp_group"][k])
        group = z["meta"]["groups"][g]
        sentences = self.group_sentences(z, g)
        pose = torch.from_numpy(z["hand_pose"][k])
        return {"points": torch.from_numpy(z["points"][pick]),
                "affordance": torch.from_numpy(target_map(z, self.target, g, k)[pick]),
                "text": sentences[int(self._rng(i).integers(len(sentences)))],
                "direction": direction_one_hot(group["direction"]),
                "rotation": pose[:3, :3], "translation": pose[:3, 3], "joints": torch.from_numpy(z["joints"][k])}


class EvaluatorItems(GraspItems):
    """GraspItems with what the evaluator's contrast needs: a match key (category, part, direction: the
    grasp group) and the category of every item, for batches drawn from a few categories at a time."""

    def __getitem__(self, i: int) -> dict:
        item = super().__getitem__(i)
        name, k = self.items[i]
        z = self._scene(name)
        group = z["meta"]["groups"][int(z["grasp_group"][k])]
        item["match"] = f"{z['meta']['category']}/{group['part']}/{group['direction']}"
        return item

    def item_categories(self) -> list[str]:
        category = {s["scene"]: s["category"] for s in self.scenes}
        return [category[name] for name, _ in self.items]


def collate(items: list[dict]) -> dict:
    out = {}
    for key in items[0]:
        values = [it[key] for it in items]
        out[key] = values if isinstance(values[0], str) else torch.stack(values)
    return out
