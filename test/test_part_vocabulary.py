"""A part the AFM never read, named by the nearest part it did (affordance/part_vocabulary.py), in the AFM's
sentence features only."""

from __future__ import annotations

import dataclasses

import pytest
import torch

from afforddex_core.affordance.afm import AffordanceFlow
from afforddex_core.affordance.part_vocabulary import named_part, nearest_part, rename_unknown_part
from afforddex_core.text import get_text_encoder

KNOWN = ("blade", "body", "cap", "handle", "head", "lid", "rim")


@pytest.fixture(scope="module")
def encoder():
    return get_text_encoder("minilm")


@pytest.mark.parametrize("sentence, part", [
    ("use the object by contacting the handle", "handle"),
    ("lift the object from the left by contacting the Shaft", "shaft"),
    ("hold the object by contacting the lens cap", "lens cap"),
    ("hold the object from above", None),
])
def test_the_named_part_is_read_from_the_template(sentence, part):
    assert named_part(sentence) == part


def test_an_unread_part_becomes_the_nearest_read_one_and_nothing_else_changes(encoder):
    assert nearest_part("shaft", KNOWN, encoder) == "blade"  # a rod among the read names: the knife's blade
    assert rename_unknown_part("lift the object from the top by contacting the shaft", KNOWN, encoder) == \
        "lift the object from the top by contacting the blade"
    for sentence in ("use the object by contacting the handle", "hold the object from above"):
        assert rename_unknown_part(sentence, KNOWN, encoder) == sentence
    assert rename_unknown_part("use the object by contacting the shaft", (), encoder).endswith("shaft")
    with pytest.raises(ValueError, match="no known part"):
        nearest_part("shaft", (), encoder)


def test_the_afm_reads_the_renamed_sentence_only_when_it_knows_its_parts(encoder):
    from test_afm_ensemble import SMALL

    plain = AffordanceFlow(dataclasses.replace(SMALL, mask_category=True))
    knowing = AffordanceFlow(dataclasses.replace(plain.cfg, known_parts=KNOWN))
    sentence = "use the screwdriver by contacting the shaft"
    assert torch.equal(plain.sentence_features(encoder, sentence, "screwdriver"),
                       encoder.encode(["use the object by contacting the shaft"]))
    assert torch.equal(knowing.sentence_features(encoder, sentence, "screwdriver"),
                       encoder.encode(["use the object by contacting the blade"]))
    handle = "use the screwdriver by contacting the handle"
    assert torch.equal(knowing.sentence_features(encoder, handle, "screwdriver"),
                       plain.sentence_features(encoder, handle, "screwdriver"))
