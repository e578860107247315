"""The compact instruction sentence in the paper's form:
"use the mug from the left by contacting the handle"."""

from __future__ import annotations

from afforddex_core.intention.instruction import UNKNOWN

_VERB = {"use": "use", "hold": "hold", "lift": "lift", "handover": "hand over", UNKNOWN: "grasp"}
_FROM = {"front": "from the front", "back": "from the back", "left": "from the left",
         "right": "from the right", "up": "from above", "down": "from below"}


def compose_sentence(category: str, intention: str, part: str, direction: str) -> str:
    """Unknown slots are left out: ("mug", "hold", "unknown", "") -> "hold the mug"."""
    words = [_VERB.get(intention, "grasp"), "the", category if category and category != UNKNOWN else "object"]
    if direction:
        words.append(_FROM[direction])
    if part and part != UNKNOWN:
        words += ["by contacting the", part]
    return " ".join(words)
