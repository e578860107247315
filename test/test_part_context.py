"""The object's other parts as the AFM's context: which parts a sentence leaves out, and the phrase of them."""

from __future__ import annotations

import pytest

from afforddex_core.affordance.part_context import NO_CONTEXT, context_phrase, named_part, other_parts


@pytest.mark.parametrize("sentence, category, others, phrase", [
    ("hand over the object by contacting the shaft", "screwdriver", ("handle",), "the handle"),
    ("use the kettle by contacting the handle", "kettle", ("spout", "lid", "body"),
     "the spout, the lid and the body"),
    ("hold the object from above by contacting the Stem", "wineglass", ("bowl", "base"), "the bowl and the base"),
    ("hold the object by contacting the bowl", "wineglass", ("stem", "base"), "the stem and the base"),
    ("lift the banana by contacting the body", "banana", (), NO_CONTEXT),  # a one-part object
    ("use the object by contacting the handle", "toy robot", (), NO_CONTEXT),  # not in the catalogue
    ("use the object by contacting the handle", None, (), NO_CONTEXT),
    ("hold the mug from above", "mug", (), NO_CONTEXT),  # no part named
    ("hold the mug by the handlebar", "mug", (), NO_CONTEXT),  # whole words only
    ("use the mug by its handle", "mug", ("body", "rim"), "the body and the rim"),
])
def test_other_parts_and_their_phrase(sentence, category, others, phrase):
    assert other_parts(sentence, category) == others
    assert context_phrase(sentence, category) == phrase


def test_the_last_part_named_is_the_contact_part():
    assert named_part("lift the body by contacting the handle", ("handle", "body")) == "handle"
    assert named_part("lift it", ("handle", "body")) is None
