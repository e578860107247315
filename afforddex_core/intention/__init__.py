"""Intention pre-understanding: command (+ image, camera pose) -> Instruction."""

from afforddex_core.intention.instruction import DIRECTIONS, INTENTIONS, UNKNOWN, Instruction
from afforddex_core.intention.validation import CommandError

__all__ = ["DIRECTIONS", "INTENTIONS", "UNKNOWN", "CommandError", "Instruction"]
