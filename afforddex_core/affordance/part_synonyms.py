"""Other words for the training parts, read by an AFM in training in place of the part's name.

With the category masked (category_mask), the part's name is the one word of an AFM sentence that tells
which part to touch, and thirteen names in training leave the text encoder's features of a new name
ungrounded: on Open Set A's unseen categories the AFM scores 0.424 on parts whose names it never read,
against 0.446 on known ones (docs/models.md). Reading several words for each training part teaches a
region of the text space per part rather than one point. The list was fixed by one rule: no entry is the
name of any part in the object catalogue (so neither the dev split's nor the test's held-out names are taught).
"""

from __future__ import annotations

import re

import numpy as np

PART_SYNONYMS: dict[str, tuple[str, ...]] = {
    "body": ("main part", "middle", "outer surface"),
    "handle": ("grip", "handgrip", "holding part"),
    "head": ("end", "working end", "front end"),
    "rim": ("edge", "lip", "border"),
    "cap": ("cover", "closure", "stopper"),
    "blade": ("cutting part", "sharp part", "cutting side"),
    "headband": ("band", "arch", "strap"),
    "frame": ("outline", "structure", "surround"),
    "earcup": ("ear pad", "earpiece", "cushion"),
    "neck": ("narrow part", "throat", "collar"),
    "lens": ("glass", "window", "pane"),
    "lid": ("cover", "covering", "hatch"),
    "temple": ("arm", "side arm", "side piece"),
}


def synonym_sentences(sentence: str, part: str) -> list[str]:
    """The sentence with its last "the <part>" read as each synonym of the part (none for a part not in the
    list or a sentence without it)."""
    pattern = re.compile(rf"\bthe {re.escape(part)}\b(?!.*\bthe {re.escape(part)}\b)", flags=re.IGNORECASE)
    if not pattern.search(sentence):
        return []
    return [pattern.sub(f"the {s}", sentence) for s in PART_SYNONYMS.get(part, ())]


def with_synonym(sentence: str, part: str, rng: np.random.Generator, p: float = 0.5) -> str:
    """With probability p, the sentence with a synonym of its part drawn at random; else unchanged."""
    options = synonym_sentences(sentence, part)
    if not options or rng.random() >= p:
        return sentence
    return options[int(rng.integers(len(options)))]
