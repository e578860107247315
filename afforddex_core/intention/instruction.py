"""The Instruction: what the intention stage hands to the models."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

import numpy as np

UNKNOWN = "unknown"
INTENTIONS: tuple[str, ...] = ("use", "hold", "lift", "handover")
DIRECTIONS: tuple[str, ...] = ("front", "back", "left", "right", "up", "down")
SOURCES: tuple[str, ...] = ("rule", "mllm")


@dataclass
class Instruction:
    """A parsed command. Unknown fields are "unknown" (direction: "") and carry zero confidence.

    `direction` is the world-frame label of the approach side (see directions.py for the
    axes); `direction_view` is the viewer-relative word the command or image gave;
    `direction_world` is the unit vector from the object towards the side the hand comes
    from (zero when unknown).
    """

    category: str = UNKNOWN
    intention: str = UNKNOWN
    part: str = UNKNOWN
    direction: str = ""
    direction_view: str = ""
    direction_world: tuple[float, float, float] = (0.0, 0.0, 0.0)
    sentence: str = ""
    confidence: float = 0.0
    source: str = "rule"
    slot_confidence: dict[str, float] = field(default_factory=dict)
    note: str = ""  # why a backend fell back, what was inferred rather than said

    def __post_init__(self) -> None:
        if self.intention not in INTENTIONS + (UNKNOWN,):
            raise ValueError(f"intention {self.intention!r} is not one of {INTENTIONS + (UNKNOWN,)}")
        for name in ("direction", "direction_view"):
            value = getattr(self, name)
            if value not in DIRECTIONS + ("",):
                raise ValueError(f"{name} {value!r} is not one of {DIRECTIONS} or empty")
        if self.source not in SOURCES:
            raise ValueError(f"source {self.source!r} is not one of {SOURCES}")

    @property
    def direction_one_hot(self) -> np.ndarray:
        """Six-way one-hot of the world direction in DIRECTIONS order; zeros when unknown."""
        out = np.zeros(len(DIRECTIONS), dtype=np.float32)
        if self.direction:
            out[DIRECTIONS.index(self.direction)] = 1.0
        return out

    def slot(self, name: str) -> str:
        """A slot's value with "" mapped to UNKNOWN, for comparisons."""
        value = getattr(self, name)
        return value if value else UNKNOWN

    def to_dict(self) -> dict:
        return asdict(self)
