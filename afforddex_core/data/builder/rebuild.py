"""`afforddex data rebuild`: scenes, clouds and labels from a release, deterministically, resumable.

    OUT/scenes/NAME_sK.npz   one scene's arrays (docs/dataset.md)
    OUT/scenes/NAME_sK.jpg   its viewer-camera RGB image (for the MLLM)
    OUT/index.json           every scene: object, category, groups, grasps (written at the end)
    OUT/failures.jsonl       scenes that could not be made, with the reason
"""

from __future__ import annotations

import io
import json
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from PIL import Image

from afforddex_core.data.builder.plan import BuildError
from afforddex_core.data.builder.pool import results
from afforddex_core.data.builder.progress import SceneProgress, failed_scenes
from afforddex_core.data.builder.store import ReleaseStore, atomic_write, check_writable
from afforddex_core.data.objects import ObjectError, build_object
from afforddex_core.data.objects.user_mesh import load_user_object
from afforddex_core.data.scenes.make_scene import MAX_SCENES_PER_OBJECT, SceneError, make_scene
from afforddex_core.data.scenes.placement import UnstableObject

_worker: dict = {}


@dataclass(frozen=True)
class RebuildSummary:
    scenes_made: int
    scenes_skipped: int  # already there
    scenes_failed: int
    seconds: float
    scenes_failed_before: int = 0  # named in OUT/failures.jsonl by an earlier run: not tried again


def _init(hand: str) -> None:
    import torch

    from afforddex_core.hand.model import HandModel

    torch.set_num_threads(1)
    _worker["model"] = HandModel(hand)


def _scene(task: tuple[dict, int, int, str]) -> tuple[str, bytes | None, bytes | None, str | None]:
    record, scene_index, seed, name = task
    try:
        obj = object_from_record(record["object"])
        arrays = make_scene(obj, record["grasps"], _worker["model"], scene_index, seed)
    except (ObjectError, SceneError, UnstableObject) as exc:  # the scene is skipped, named in failures.jsonl
        return name, None, None, str(exc)
    rgb = arrays.pop("viewer_rgb")
    buf, jpg = io.BytesIO(), io.BytesIO()
    np.savez_compressed(buf, **arrays)
    Image.fromarray(rgb).save(jpg, format="JPEG", quality=90)
    return name, buf.getvalue(), jpg.getvalue(), None


def record_name(o: dict) -> str:
    return o.get("name") or f"{o['category']}_{o['index']:03d}"


def object_from_record(o: dict):
    """The object of a release record: rebuilt from its parameters, or its user mesh read again."""
    if "mesh" in o:
        return load_user_object(Path(o["mesh"]), index=o["index"])
    return build_object(o["category"], o["index"], o["params"])


def rebuild(release: Path, out: Path, scenes_per_object: int = 2, workers: int = 2,
            report: Callable[[str], None] = print) -> RebuildSummary:
    if not 1 <= scenes_per_object <= MAX_SCENES_PER_OBJECT:
        raise BuildError(f"scenes per object: {scenes_per_object}; 1 to {MAX_SCENES_PER_OBJECT} "
                         "(each scene shows the object turned by another quarter turn)")
    store = ReleaseStore(release)
    manifest = store.manifest()
    check_writable(out)
    scenes_dir = out / "scenes"
    scenes_dir.mkdir(exist_ok=True)
    records = store.read_objects()
    tasks = [(r, s, int(manifest["seed"]), f"{record_name(r['object'])}_s{s}")
             for r in records for s in range(scenes_per_object)]
    missing = [t for t in tasks if not (scenes_dir / f"{t[3]}.npz").exists()]
    failed_before = failed_scenes(out)  # a scene is made from fixed seeds: it would fail again
    todo = [t for t in missing if t[3] not in failed_before]
    report(f"rebuild {release} -> {out}: {len(records)} objects, {len(tasks)} scenes, {len(tasks) - len(missing)} "
           f"already there, {len(missing) - len(todo)} failed before (not tried again; remove "
           f"{out / 'failures.jsonl'} to try them), {len(todo)} to make with {workers} worker(s)")
    progress = SceneProgress(out, len(todo), report, every=20)
    for name, npz, jpg, error in results(_scene, todo, workers, _init, (manifest["hand"],)):
        if error is not None:
            progress.failure(name, error)
        else:
            atomic_write(scenes_dir / f"{name}.jpg", jpg)
            atomic_write(scenes_dir / f"{name}.npz", npz)  # last: its presence marks the scene done
            progress.success()
    write_index(out)
    summary = RebuildSummary(progress.made, len(tasks) - len(missing), progress.failed, progress.seconds,
                             len(missing) - len(todo))
    report(f"done: {summary.scenes_made} scenes made, {summary.scenes_skipped} already there, "
           f"{summary.scenes_failed} failed, {summary.scenes_failed_before} failed before, "
           f"{summary.seconds / 60:.1f} min")
    return summary


def write_index(out: Path) -> list[dict]:
    return write_scene_index(out, lambda name, meta, z: {
        "scene": name, "object": meta["object"], "category": meta["category"], "groups": len(meta["groups"]),
        "grasps": int(len(z["hand_pose"])), "sentences": [len(g["sentences"]) for g in meta["groups"]]})


def write_scene_index(out: Path, entry: Callable[[str, dict, np.lib.npyio.NpzFile], dict]) -> list[dict]:
    """out/index.json: `entry(name, meta, npz)` of every scene file in out/scenes, in name order."""
    index = []
    for path in sorted((out / "scenes").glob("*.npz")):
        with np.load(path) as z:
            index.append(entry(path.stem, json.loads(str(z["meta"])), z))
    atomic_write(out / "index.json", json.dumps(index, indent=0).encode())
    return index
