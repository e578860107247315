"""Run a build: the shard's objects not yet done, over worker processes, each result written as it
arrives. A failed object is logged with its reason and the build goes on."""

from __future__ import annotations

import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from afforddex_core.data.builder.plan import MESH_PREFIX, BuildPlan, object_name, shard_objects
from afforddex_core.data.builder.pool import results
from afforddex_core.data.builder.store import ReleaseStore

_worker: dict = {}


@dataclass(frozen=True)
class BuildSummary:
    objects_done: int  # this run
    objects_skipped: int  # already there (resumed)
    objects_failed: int
    grasps: int  # this run
    seconds: float

    @property
    def grasps_per_minute(self) -> float:
        return 60.0 * self.grasps / max(self.seconds, 1e-9)


def _init(plan: BuildPlan) -> None:
    import torch

    from afforddex_core.data.synthesis.synthesize import HandModels

    torch.set_num_threads(1)
    _worker["plan"], _worker["hands"] = plan, HandModels(plan.hand)


def _make(item: tuple[str, int]) -> tuple[str, dict | None, str | None]:
    from afforddex_core.data.objects import ObjectError, sample_object
    from afforddex_core.data.objects.user_mesh import load_user_object
    from afforddex_core.data.synthesis.synthesize import synthesise_object

    plan: BuildPlan = _worker["plan"]
    category, index = item
    name = object_name(item)
    start = time.perf_counter()
    try:
        if category.startswith(MESH_PREFIX):
            obj = load_user_object(Path(category[len(MESH_PREFIX):]), index=index)
        else:
            obj = sample_object(category, index, plan.seed)
        grasps = synthesise_object(obj, _worker["hands"], plan.synthesis, plan.seed)
    except ObjectError as exc:
        return name, None, str(exc)
    except Exception as exc:  # an object must never stop the build: log it with where it failed
        where = traceback.extract_tb(exc.__traceback__)[-1]
        return name, None, f"{type(exc).__name__}: {exc} (at {Path(where.filename).name}:{where.lineno})"
    return name, {"object": obj.to_record(), "grasps": grasps, "seconds": round(time.perf_counter() - start, 2)}, None


def run_build(plan: BuildPlan, out: Path, shard: tuple[int, int] = (0, 1), workers: int = 2,
              report: Callable[[str], None] = print) -> BuildSummary:
    store = ReleaseStore(out)
    store.open_for(plan.to_dict())
    todo_all = shard_objects(plan, shard)
    done = store.done()
    todo = [o for o in todo_all if object_name(o) not in done]
    skipped = len(todo_all) - len(todo)
    report(f"build {out}: shard {shard[0]}/{shard[1]}, {len(todo_all)} objects, {skipped} already done, "
           f"{len(todo)} to make with {workers} worker(s), hand {plan.hand}, seed {plan.seed}")
    start, grasps, made, failed = time.perf_counter(), 0, 0, 0
    if todo:
        for k, (name, payload, error) in enumerate(results(_make, todo, workers, _init, (plan,)), start=1):
            elapsed = time.perf_counter() - start
            if error is not None:
                failed += 1
                store.log_failure(name, error)
                report(f"[{k}/{len(todo)}] {name}: FAILED ({error}); skipped, see failures.jsonl")
                continue
            store.write_object(name, payload)
            made, grasps = made + 1, grasps + len(payload["grasps"])
            eta = elapsed / k * (len(todo) - k)
            report(f"[{k}/{len(todo)}] {name}: {len(payload['grasps'])} grasps in {payload['seconds']:.0f} s | "
                   f"total {grasps}, {60 * grasps / elapsed:.1f} grasps/min, ETA {eta / 60:.1f} min")
    summary = BuildSummary(made, skipped, failed, grasps, time.perf_counter() - start)
    report(f"done: {made} objects made, {skipped} resumed, {failed} failed, {grasps} grasps in "
           f"{summary.seconds / 60:.1f} min ({summary.grasps_per_minute:.1f} grasps/min)")
    return summary
