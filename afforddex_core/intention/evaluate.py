"""Per-slot accuracy of an intention backend on the labelled corpus."""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable
from dataclasses import dataclass, field

from afforddex_core.intention.corpus import SLOTS, LabelledCommand
from afforddex_core.intention.instruction import UNKNOWN, Instruction
from afforddex_core.intention.validation import CommandError


@dataclass
class SlotScore:
    stated: int = 0
    correct: int = 0
    unstated: int = 0
    invented: int = 0

    @property
    def accuracy(self) -> float:
        return self.correct / self.stated if self.stated else float("nan")


@dataclass
class Report:
    backend: str
    slots: dict[str, SlotScore] = field(default_factory=lambda: {s: SlotScore() for s in SLOTS})
    errors: list[tuple[LabelledCommand, str, str, str]] = field(default_factory=list)  # (cmd, slot, want, got)
    times_ms: list[float] = field(default_factory=list)
    sources: dict[str, int] = field(default_factory=dict)

    @property
    def median_ms(self) -> float:
        return statistics.median(self.times_ms) if self.times_ms else float("nan")


def predicted(instruction: Instruction | None, slot: str) -> str:
    if instruction is None:
        return UNKNOWN
    if slot == "direction":
        return instruction.direction_view or UNKNOWN
    return instruction.slot(slot)


def evaluate(backend: str, parse: Callable[[LabelledCommand], Instruction], corpus: list[LabelledCommand],
             sees_image: bool) -> Report:
    report = Report(backend)
    for item in corpus:
        start = time.perf_counter()
        try:
            result: Instruction | None = parse(item)
        except CommandError:
            result = None
        report.times_ms.append((time.perf_counter() - start) * 1000.0)
        if result is not None:
            report.sources[result.source] = report.sources.get(result.source, 0) + 1
        for slot in SLOTS:
            want, got, score = item.expected(slot, sees_image), predicted(result, slot), report.slots[slot]
            if want == UNKNOWN:
                score.unstated += 1
                score.invented += got != UNKNOWN
            else:
                score.stated += 1
                score.correct += got == want
            if got != want:
                report.errors.append((item, slot, want, got))
    return report
