"""The labelled command corpus (data/commands.tsv) and its scenes for image-dependent commands."""

from __future__ import annotations

from dataclasses import dataclass
from importlib import resources
from pathlib import Path

from afforddex_core.intention.instruction import UNKNOWN

SLOTS: tuple[str, ...] = ("category", "intention", "part", "direction")
IMAGE_PREFIX = "img:"


@dataclass(frozen=True)
class LabelledCommand:
    line: int
    command: str
    gold: dict[str, str]  # slot -> value or UNKNOWN
    image_only: frozenset[str]  # slots that only the image tells
    scene: str = ""  # "mug@front": the demo mug seen from that side (see scenes.py)

    def expected(self, slot: str, sees_image: bool) -> str:
        """What a backend should answer: image-only slots are unknown to a text-only backend."""
        if slot in self.image_only and not sees_image:
            return UNKNOWN
        return self.gold[slot]


def load_corpus(path: str | Path | None = None) -> list[LabelledCommand]:
    if path is None:
        text = resources.files("afforddex_core.intention").joinpath("data/commands.tsv").read_text()
    else:
        text = Path(path).read_text()
    out: list[LabelledCommand] = []
    for n, raw in enumerate(text.splitlines(), start=1):
        if not raw.strip() or raw.lstrip().startswith("#"):
            continue
        fields = [f.strip() for f in raw.split("|")]
        if len(fields) not in (5, 6):
            raise ValueError(f"commands.tsv line {n}: expected 5 or 6 '|'-separated fields, got {len(fields)}")
        gold, image_only = {}, set()
        for slot, value in zip(SLOTS, fields[1:5], strict=False):
            if value.startswith(IMAGE_PREFIX):
                image_only.add(slot)
                value = value[len(IMAGE_PREFIX):]
            gold[slot] = UNKNOWN if value == "-" else value
        scene = fields[5] if len(fields) == 6 else ""
        if image_only and not scene:
            raise ValueError(f"commands.tsv line {n}: image-only slots need a scene")
        out.append(LabelledCommand(n, fields[0], gold, frozenset(image_only), scene))
    return out
