"""The bookkeeping of a run that makes scenes one by one (`data rebuild`, `data support-scenes`): counts, a report
line every few scenes with the time left, and each scene that could not be made appended to OUT/failures.jsonl."""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from pathlib import Path


def failed_scenes(out: Path) -> set[str]:
    """The scenes OUT/failures.jsonl names (written by SceneProgress.failure); a line that does not read as one (a
    run stopped while writing it, a hand edit) names none, so that scene is tried again."""
    path = out / "failures.jsonl"
    names: set[str] = set()
    for line in path.read_text().splitlines() if path.exists() else []:
        try:
            names.add(str(json.loads(line)["scene"]))
        except (json.JSONDecodeError, KeyError, TypeError):
            continue
    return names


class SceneProgress:
    def __init__(self, out: Path, total: int, report: Callable[[str], None], every: int) -> None:
        self.out, self.total, self.report, self.every = out, total, report, every
        self.made = self.failed = self.seen = 0
        self.start = time.perf_counter()

    def failure(self, name: str, reason: str) -> None:
        self.failed += 1
        with open(self.out / "failures.jsonl", "a") as f:
            f.write(json.dumps({"scene": name, "reason": reason}) + "\n")
        self._tick()

    def success(self) -> None:
        self.made += 1
        self._tick()

    @property
    def seconds(self) -> float:
        return time.perf_counter() - self.start

    def _tick(self) -> None:
        self.seen += 1
        if self.seen % self.every == 0 or self.seen == self.total:
            elapsed = self.seconds
            self.report(f"[{self.seen}/{self.total}] {self.made} made, {self.failed} failed, {elapsed / 60:.1f} min, "
                        f"ETA {elapsed / self.seen * (self.total - self.seen) / 60:.1f} min")
