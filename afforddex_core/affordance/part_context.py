"""The object's other parts, as a second condition of the AFM (`afforddex train afm --part-context`).

"hand over the object by contacting the shaft" names a part an AFM trained on other categories never read;
the screwdriver's other part, "the handle", it knows. Given the phrase of the parts the sentence does not
name, the AFM can learn "the named part is not those" on its training objects and use it on a new one.
The parts come from the catalogue's part list of the Instruction's category (semantics.yaml); an unknown
category, or a sentence that names none of its parts, gives no context (the empty phrase).
"""

from __future__ import annotations

import re

from afforddex_core.data.semantics import semantic_table

NO_CONTEXT = ""


def named_part(sentence: str, parts: tuple[str, ...]) -> str | None:
    """The part of `parts` the sentence names ("... the <part>" or "its <part>", whole words, any case); the
    last one named when several are."""
    found = [(m.start(), p) for p in parts
             for m in re.finditer(rf"\b(?:the|its) {re.escape(p)}\b", sentence, re.IGNORECASE)]
    return max(found)[1] if found else None


def other_parts(sentence: str, category: str | None) -> tuple[str, ...]:
    """The category's parts that the sentence does not name, in catalogue order; () when the category is
    not in the catalogue or the sentence names none of its parts."""
    entry = semantic_table().get(category or "")
    if entry is None:
        return ()
    target = named_part(sentence, entry.parts)
    return () if target is None else tuple(p for p in entry.parts if p != target)


def context_phrase(sentence: str, category: str | None) -> str:
    """"the handle", "the spout, the lid and the body", or NO_CONTEXT: what the AFM's context token reads."""
    names = [f"the {p}" for p in other_parts(sentence, category)]
    if len(names) < 2:
        return names[0] if names else NO_CONTEXT
    return ", ".join(names[:-1]) + " and " + names[-1]
