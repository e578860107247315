"""The dataset build: deterministic, resumable after a kill, sharded, and clear about bad input."""

from __future__ import annotations

import dataclasses
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import torch

from afforddex_core.data.builder import store as store_module
from afforddex_core.data.builder.plan import BuildError, BuildPlan, parse_shard, preset, shard_objects
from afforddex_core.data.builder.pool import results
from afforddex_core.data.builder.runner import run_build
from afforddex_core.data.builder.stats import release_stats
from afforddex_core.data.builder.store import ReleaseStore
from afforddex_core.data.objects import ObjectError, catalog
from afforddex_core.data.synthesis.optimise import OptimiserConfig
from afforddex_core.data.synthesis.synthesize import SynthesisConfig

FAST = SynthesisConfig(groups_per_object=1, candidates_per_group=6, optimiser=OptimiserConfig(steps=30))
PLAN = BuildPlan(("cylinder", "bottle"), 1, synthesis=FAST)


def _objects(root: Path) -> dict[str, dict]:
    out = {}
    for p in sorted((root / "objects").glob("*.json")):
        d = json.loads(p.read_text())
        d.pop("seconds")
        out[p.stem] = d
    return out


def test_same_seed_same_data_and_resume_skips_done_objects(tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    first = run_build(PLAN, a, workers=0, report=lambda _: None)
    assert first.objects_done == 2 and first.grasps > 0
    run_build(PLAN, b, workers=0, report=lambda _: None)
    assert _objects(a) == _objects(b)
    again = run_build(PLAN, a, workers=0, report=lambda _: None)
    assert again.objects_skipped == 2 and again.objects_done == 0
    stats = release_stats(a)
    assert stats["objects"] == 2 and stats["grasps"] == first.grasps


def test_an_in_process_build_gives_the_caller_its_thread_count_back(tmp_path):
    """workers=0 runs the workers' set-up (one torch thread each) in the caller's process: afterwards the caller's
    torch thread count is what it was, also when the build stops with an error."""
    before = torch.get_num_threads()
    torch.set_num_threads(2)

    def fails(x: int) -> int:
        raise RuntimeError(f"task {x}")

    try:
        run_build(PLAN, tmp_path / "a", workers=0, report=lambda _: None)
        assert torch.get_num_threads() == 2
        with pytest.raises(RuntimeError, match="task 1"):
            list(results(fails, [1, 2], 0, torch.set_num_threads, (1,)))
        assert torch.get_num_threads() == 2
    finally:
        torch.set_num_threads(before)


def test_a_killed_build_resumes_without_duplicates_or_losses(tmp_path):
    out = tmp_path / "killed"
    cmd = [sys.executable, "-m", "afforddex_ros.cli", "data", "build", "--preset", "tiny", "--out", str(out),
           "--workers", "1"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, start_new_session=True)
    deadline = time.monotonic() + 240
    while time.monotonic() < deadline and len(list((out / "objects").glob("*.json"))) < 1:
        time.sleep(0.2)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    partial = set(_objects(out))
    assert 1 <= len(partial) < 4, partial
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stdout + done.stderr
    assert f"{len(partial)} already done" in done.stdout
    assert set(_objects(out)) == {"cylinder_000", "mug_000", "bottle_000", "knife_000"}


def test_shards_split_the_objects():
    plan = preset("default")
    parts = [shard_objects(plan, (i, 3)) for i in range(3)]
    assert sorted(sum(parts, [])) == sorted(plan.objects())
    assert not set(parts[0]) & set(parts[1])
    assert parse_shard("2/4") == (2, 4)
    for bad in ("4/4", "x", "1/0"):
        with pytest.raises(BuildError):
            parse_shard(bad)


def test_default_preset_is_at_least_24_categories_by_20():
    plan = preset("default")
    assert len(plan.categories) >= 24 and plan.objects_per_category >= 20 and plan.hand == "leap"


def test_bad_inputs_are_clear(tmp_path, monkeypatch):
    with pytest.raises(ObjectError, match="unknown object category 'rocket'"):
        BuildPlan(("rocket",))
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o500)
    if os.geteuid() != 0:  # root writes anywhere: the check is then shown on a file in the way
        with pytest.raises(BuildError, match="not writable"):
            run_build(PLAN, locked / "out", workers=0, report=lambda _: None)
    blocker = tmp_path / "file"
    blocker.write_text("x")
    with pytest.raises(BuildError, match="not writable"):
        run_build(PLAN, blocker / "out", workers=0, report=lambda _: None)
    run_build(dataclasses.replace(PLAN, categories=("cylinder",)), tmp_path / "other", workers=0,
              report=lambda _: None)
    with pytest.raises(BuildError, match="other settings"):
        run_build(PLAN, tmp_path / "other", workers=0, report=lambda _: None)
    monkeypatch.setattr(store_module.shutil, "disk_usage", lambda _: type("U", (), {"free": 1024})())
    with pytest.raises(BuildError, match="MiB free"):
        run_build(PLAN, tmp_path / "full", workers=0, report=lambda _: None)


def test_a_full_disk_while_writing_says_so(tmp_path, monkeypatch):
    store = ReleaseStore(tmp_path)
    store.open_for(PLAN.to_dict())

    def no_space(*_a, **_k):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(store_module.os, "fsync", no_space)
    with pytest.raises(BuildError, match="disk .* is full"):
        store.write_object("cylinder_000", {"grasps": []})
    assert not list((tmp_path / "objects").iterdir()), "nothing half-written is left"


def test_a_failing_object_is_logged_and_the_build_goes_on(tmp_path, monkeypatch):
    def broken(_params):
        raise ObjectError("broken_000: its pieces do not fit together")

    monkeypatch.setitem(catalog.CATEGORIES, "broken", catalog.Category("broken", ("body",), "table", {}, broken))
    plan = BuildPlan(("broken", "cylinder"), 1, synthesis=FAST)
    summary = run_build(plan, tmp_path, workers=0, report=lambda _: None)
    assert summary.objects_failed == 1 and summary.objects_done == 1
    assert ReleaseStore(tmp_path).failures() == [{"object": "broken_000",
                                                  "reason": "broken_000: its pieces do not fit together"}]


def test_a_build_from_a_first_index_adds_the_objects_a_larger_build_would_make(tmp_path):
    one = dataclasses.replace(PLAN, categories=("cylinder",))
    more = dataclasses.replace(one, first_index=1)
    assert more.objects() == [("cylinder", 1)] and "first_index" not in one.to_dict()
    run_build(dataclasses.replace(one, objects_per_category=2), tmp_path / "both", workers=0, report=lambda _: None)
    run_build(more, tmp_path / "more", workers=0, report=lambda _: None)
    assert set(_objects(tmp_path / "more")) == {"cylinder_001"}
    assert _objects(tmp_path / "more")["cylinder_001"] == _objects(tmp_path / "both")["cylinder_001"]
    assert json.loads((tmp_path / "more" / "manifest.json").read_text())["first_index"] == 1
    with pytest.raises(BuildError, match="other settings"):  # resuming it needs the same first index
        run_build(one, tmp_path / "more", workers=0, report=lambda _: None)
    with pytest.raises(BuildError, match="first object index"):
        dataclasses.replace(one, first_index=-1)
