"""The category's name masked in an AFM sentence: "use the kettle by contacting the handle" -> "use the
object by contacting the handle". An AFM trained on masked sentences never sees a category's name, so an
unseen category brings no new word to the text encoder: its map comes from the shape, the part and the
direction (docs/models.md: unseen-category Point IoU 0.445 against 0.419 with the names)."""

from __future__ import annotations

import re

from afforddex_core.intention.instruction import UNKNOWN

MASK = "the object"


def mask_category(sentence: str, category: str | None) -> str:
    """Every "the <category>" in the sentence (whole words, any case) as "the object"; a sentence without
    the name, or an unknown category, is returned as it is."""
    if not category or category == UNKNOWN:
        return sentence
    return re.sub(rf"\bthe {re.escape(category)}\b", MASK, sentence, flags=re.IGNORECASE)
