"""Import DexGYS-format records (Grasp as You Say) so users with that data can train here.

A record: cate_id, obj_id, action_id (1 use, 2 hold, 3 lift, 4 hand over), guidence (the guidance text,
DexGYS's spelling), seq_id, dex_grasp (28 numbers: translation 3, normalised to [-1, 1] for +-0.22 m;
axis-angle 3; the 22 Shadow joints in DexGraspNet's order, which is our Shadow config's order).
Input: a JSON list or JSON-lines file of such records. Output: grasps in our record form (hand root
quaternion wxyz, translation in metres, joints), with the guidance and intention kept.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from afforddex_core.geometry.rotations import axis_angle_to_matrix, matrix_to_quat

TRANSLATION_SCALE = 0.22  # m for a normalised 1.0
ACTIONS = {1: "use", 2: "hold", 3: "lift", 4: "handover"}
SHADOW_JOINTS = 22


class DexGysError(ValueError):
    """A record that is not DexGYS-format: the message names it and what is wrong."""


@dataclass(frozen=True)
class ImportedGrasp:
    category: str
    object_id: str
    intention: str
    guidance: str
    quat_wxyz: tuple[float, ...]
    translation: tuple[float, ...]
    joints: tuple[float, ...]

    def to_record(self) -> dict:
        return {"object": self.object_id, "category": self.category, "intentions": [self.intention],
                "guidance": self.guidance, "hand": "shadow", "quat_wxyz": list(self.quat_wxyz),
                "translation": list(self.translation), "joints": list(self.joints)}


def convert(record: dict, where: str = "record") -> ImportedGrasp:
    missing = [k for k in ("cate_id", "obj_id", "action_id", "guidence", "dex_grasp") if k not in record]
    if missing:
        raise DexGysError(f"{where}: missing fields {missing}")
    g = np.asarray(record["dex_grasp"], dtype=float).ravel()
    if g.shape != (6 + SHADOW_JOINTS,) or not np.all(np.isfinite(g)):
        raise DexGysError(f"{where}: dex_grasp must be 28 finite numbers, got {g.size}")
    action = int(record["action_id"])
    if action not in ACTIONS:
        raise DexGysError(f"{where}: action_id {action} is not one of {sorted(ACTIONS)}")
    quat = matrix_to_quat(axis_angle_to_matrix(g[3:6]))
    return ImportedGrasp(str(record["cate_id"]), str(record["obj_id"]), ACTIONS[action], str(record["guidence"]),
                         tuple(float(x) for x in quat), tuple(float(x) for x in g[:3] * TRANSLATION_SCALE),
                         tuple(float(x) for x in g[6:]))


def read_records(path: Path) -> list[dict]:
    text = Path(path).read_text()
    try:
        data = json.loads(text)
        return data if isinstance(data, list) else [data]
    except json.JSONDecodeError:
        return [json.loads(line) for line in text.splitlines() if line.strip()]


def import_dexgys(path: Path) -> tuple[list[ImportedGrasp], list[str]]:
    """(grasps, problems): every record converted, or named in `problems` with why it was skipped."""
    grasps, problems = [], []
    for k, record in enumerate(read_records(path)):
        try:
            grasps.append(convert(record, f"{Path(path).name} record {k}"))
        except (DexGysError, TypeError, ValueError) as exc:
            problems.append(str(exc))
    return grasps, problems
