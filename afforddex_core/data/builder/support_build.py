"""`afforddex data support-scenes`: the support segmenter's extra scenes (data/scenes/support_scenes.py) from a
release, deterministically, resumable.

    OUT/scenes/NAME.npz      points, normals, object_label, meta (swapped_NAME: a release object on the other
                             support; shelf_KIND_K: a shelf alone)
    OUT/index.json           every scene: scene, kind, object (none for a shelf), category, support
    OUT/failures.jsonl       scenes that could not be made (an object that falls off the base), with the reason
"""

from __future__ import annotations

import io
from collections.abc import Callable
from pathlib import Path

import numpy as np

from afforddex_core.data.builder.plan import BuildError
from afforddex_core.data.builder.pool import results
from afforddex_core.data.builder.progress import SceneProgress, failed_scenes
from afforddex_core.data.builder.rebuild import object_from_record, record_name, write_scene_index
from afforddex_core.data.builder.store import ReleaseStore, atomic_write, check_writable
from afforddex_core.data.objects import ObjectError, get_category
from afforddex_core.data.scenes.placement import UnstableObject
from afforddex_core.data.scenes.support_scenes import SHELVES, SWAPPED_SUPPORT, shelf_scene, swapped_scene


def _init() -> None:
    import torch

    torch.set_num_threads(1)


def _make(task: tuple[str, object, int]) -> tuple[str, bytes | None, str | None]:
    name, what, seed = task
    try:
        arrays = shelf_scene(*what, seed) if isinstance(what, tuple) else swapped_scene(object_from_record(what), seed)
    except (ObjectError, UnstableObject, ValueError) as exc:  # skipped, named in failures.jsonl
        return name, None, str(exc)
    buf = io.BytesIO()
    np.savez_compressed(buf, **arrays)
    return name, buf.getvalue(), None


def build_support_scenes(release: Path, out: Path, shelves_per_kind: int = 0, workers: int = 2,
                         report: Callable[[str], None] = print) -> int:
    """Make every missing scene; returns how many the index lists."""
    if shelves_per_kind < 0:
        raise BuildError(f"shelves per kind must be >= 0, got {shelves_per_kind}")
    store = ReleaseStore(release)
    seed = int(store.manifest()["seed"])
    check_writable(out)
    scenes_dir = out / "scenes"
    scenes_dir.mkdir(exist_ok=True)
    objects = [r["object"] for r in store.read_objects()]
    swappable = [o for o in objects if SWAPPED_SUPPORT.get(_support(o)) is not None]
    tasks = [(f"swapped_{record_name(o)}", o, seed) for o in swappable]
    tasks += [(f"shelf_{kind}_{k:02d}", (kind, k), seed) for kind in SHELVES for k in range(shelves_per_kind)]
    failed_before = failed_scenes(out)
    todo = [t for t in tasks if not (scenes_dir / f"{t[0]}.npz").exists() and t[0] not in failed_before]
    report(f"support scenes {release} -> {out}: {len(tasks)} scenes ({len(objects) - len(swappable)} objects keep "
           f"their support: holder, stand, user meshes), {len(tasks) - len(todo)} done or failed before, {len(todo)} "
           f"to make with {workers} worker(s)")
    progress = SceneProgress(out, len(todo), report, every=50)
    for name, npz, error in results(_make, todo, workers, _init, ()):
        if error is not None:
            progress.failure(name, error)
        else:
            atomic_write(scenes_dir / f"{name}.npz", npz)
            progress.success()
    index = write_support_index(out)
    report(f"done: {progress.made} made, {progress.failed} failed; {len(index)} scenes in {out / 'index.json'}")
    return len(index)


def _support(o: dict) -> str | None:
    """A catalogue object's support; None for a user mesh or a category the catalogue does not know."""
    if "mesh" in o:
        return None
    try:
        return get_category(o["category"]).support
    except ObjectError:
        return None


def write_support_index(out: Path) -> list[dict]:
    return write_scene_index(out, lambda name, meta, _: {
        "scene": name, **{k: meta[k] for k in ("kind", "object", "category", "support")}})
