"""A part the AFM never read, named by the nearest part it did: "use the object by contacting the shaft" ->
"... by contacting the blade" for an AFM whose training sentences never named a shaft. With the category
masked (category_mask), the part name is the one word of a new category's sentence that can be new to the
AFM; the text encoder's features of an unread name carry little the AFM learned to follow, those of the
nearest read one (by cosine of the sentence features of "the <part>") carry what it learned for that part.
"""

from __future__ import annotations

import re
from collections.abc import Iterable

import torch

PART_CLAUSE = re.compile(r"\bby contacting the (?P<part>[^,.;]+?)\s*$")


def named_part(sentence: str) -> str | None:
    """The part a sentence of the intention's template names ("... by contacting the handle"), or None."""
    match = PART_CLAUSE.search(sentence)
    return match.group("part").lower() if match else None


def nearest_part(part: str, known: Iterable[str], encoder) -> str:
    """The name in `known` whose sentence features ("the <name>") lie nearest to those of "the <part>"."""
    names = sorted(set(known))
    if not names:
        raise ValueError("no known part names to choose from")
    feats = torch.nn.functional.normalize(encoder.encode([f"the {n}" for n in names + [part]]), dim=-1)
    return names[int(torch.argmax(feats[:-1] @ feats[-1]))]


def rename_unknown_part(sentence: str, known: Iterable[str], encoder) -> str:
    """The sentence with its named part replaced by the nearest known one when the part is not known; a
    sentence naming a known part, or none, is returned as it is."""
    known = set(known)
    part = named_part(sentence)
    if not known or part is None or part in known:
        return sentence
    match = PART_CLAUSE.search(sentence)
    return sentence[:match.start("part")] + nearest_part(part, known, encoder) + sentence[match.end("part"):]
