"""Train the benchmark's missing models of a split: `jobs` trainings at a time, each one resumable.

Each model trains with `afforddex train` into benchmark/<split>/<key>/ (model.pt, card.md, metrics.csv;
last.pt after every epoch, which a re-run resumes from), its output in train.log there."""

from __future__ import annotations

import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

from afforddex_core.benchmark.methods import MODELS, model_path


def pending(keys: list[str], split: str, root: Path) -> list[str]:
    return [k for k in keys if model_path(k, split, root) is None]


def train_missing(keys: list[str], split: str, root: Path, jobs: int, threads: int, data: Path,
                  log: Callable[[str], None] = print, poll_s: float = 5.0) -> dict[str, int]:
    """Exit codes of the trainings run (models already trained are skipped)."""
    todo = pending(keys, split, root)
    for k in keys:
        if k not in todo:
            log(f"{k}: trained ({model_path(k, split, root)})")
    running: dict[str, tuple[subprocess.Popen, float]] = {}
    codes: dict[str, int] = {}
    while todo or running:
        while todo and len(running) < jobs:
            key = todo.pop(0)
            out = root / split / key
            out.mkdir(parents=True, exist_ok=True)
            cmd = [sys.executable, "-m", "afforddex_ros.cli", *MODELS[key].command(split, out), "--data", str(data),
                   "--threads", str(threads)]
            if (out / "last.pt").is_file():
                cmd.append("--resume")
            log(f"{key}: training ({' '.join(['afforddex', *cmd[3:]])}), log {out / 'train.log'}")
            with (out / "train.log").open("a") as f:
                running[key] = (subprocess.Popen(cmd, stdout=f, stderr=subprocess.STDOUT), time.monotonic())
        time.sleep(poll_s)
        for key, (proc, started) in list(running.items()):
            if proc.poll() is not None:
                codes[key] = proc.returncode
                del running[key]
                state = "done" if proc.returncode == 0 else f"FAILED (exit {proc.returncode}, see its train.log)"
                log(f"{key}: {state} after {(time.monotonic() - started) / 60:.1f} min")
    return codes
