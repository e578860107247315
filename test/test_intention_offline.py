"""The offline intention parser: the labelled corpus, indirect requests, unknowns, bad input."""

from __future__ import annotations

import pytest

from afforddex_core.data.semantics import semantic_table
from afforddex_core.intention.corpus import SLOTS, load_corpus
from afforddex_core.intention.evaluate import evaluate
from afforddex_core.intention.instruction import UNKNOWN
from afforddex_core.intention.offline import OfflineParser
from afforddex_core.intention.sentence import compose_sentence
from afforddex_core.intention.validation import CommandError


@pytest.fixture(scope="module")
def parser():
    return OfflineParser()


def test_corpus_is_large_and_varied():
    corpus = load_corpus()
    assert len(corpus) >= 300
    assert sum(1 for c in corpus if c.scene) >= 15, "commands in which the image must decide"
    unseen = {c.gold["category"] for c in corpus} - set(semantic_table()) - {UNKNOWN}
    assert len(unseen) >= 20, "unseen categories"
    for slot in SLOTS:
        assert sum(1 for c in corpus if c.gold[slot] == UNKNOWN) >= 5, f"commands without a {slot}"


@pytest.mark.parametrize("name", ["commands.tsv", "commands_heldout.tsv"])
def test_per_slot_accuracy_and_nothing_invented(parser, name):
    from importlib import resources

    path = resources.files("afforddex_core.intention").joinpath(f"data/{name}")
    report = evaluate("rule", lambda item: parser.parse(item.command), load_corpus(path), sees_image=False)
    for slot, score in report.slots.items():
        assert score.accuracy >= 0.95, f"{name} {slot}: {score.correct}/{score.stated}"
    invented = sum(s.invented for s in report.slots.values())
    limit = 0 if name == "commands.tsv" else 1  # held-out: "using both sides" of a bowl reads as its body
    assert invented <= limit, [e for e in report.errors if e[2] == UNKNOWN]


@pytest.mark.parametrize("command, expected", [
    ("I want to drink", ("unknown", "use", "unknown", "")),
    ("I'm thirsty", ("unknown", "use", "unknown", "")),
    ("pass me the knife safely", ("knife", "handover", "blade", "")),
    ("hand me the knife, handle first", ("knife", "handover", "blade", "")),
    ("pick up the thermos from the left", ("thermos", "lift", "unknown", "left")),
    ("grab the kinfe by the handel", ("knife", "hold", "handle", "")),
    ("use the mug from the left by contacting the handle", ("mug", "use", "handle", "left")),
    ("pick up the red mug on the left", ("mug", "lift", "unknown", "")),
])
def test_examples(parser, command, expected):
    ins = parser.parse(command)
    assert (ins.category, ins.intention, ins.part, ins.direction_view) == expected


def test_unknown_fields_have_zero_confidence_and_are_left_out_of_the_sentence(parser):
    ins = parser.parse("grab the bottle")
    assert ins.part == UNKNOWN and ins.direction == "" and ins.direction_world == (0.0, 0.0, 0.0)
    assert ins.slot_confidence["direction"] == 0.0 and ins.slot_confidence["category"] > 0.9
    assert ins.sentence == "hold the bottle"
    assert ins.confidence < 0.6


def test_a_command_saying_two_directions_takes_the_first_less_sure_and_says_so(parser):
    one = parser.parse("take the mug from the left")
    both = parser.parse("take the mug from the left, no, from the right")
    assert both.direction_view == one.direction_view == "left" and one.note == ""
    assert "direction: 'left' and 'right' were said; the first, 'left', was taken" in both.note
    assert both.slot_confidence["direction"] < one.slot_confidence["direction"]


def test_inferred_slots_are_noted(parser):
    ins = parser.parse("use the hammer")
    assert ins.part == "handle" and "part 'handle' from table" in ins.note
    assert ins.slot_confidence["part"] < ins.slot_confidence["category"]


def test_sentence_in_the_papers_form():
    assert compose_sentence("mug", "use", "handle", "left") == "use the mug from the left by contacting the handle"
    assert compose_sentence("knife", "handover", "blade", "up") == "hand over the knife from above by contacting the blade"


@pytest.mark.parametrize("command, kind", [
    ("", "empty"), ("   \n ", "empty"), ("pick up the mug " * 700, "too_long"),
    ("\x00\x9f\x01garbage\x7f\ufffd", "binary"), ("把杯子递给我", "not_english"),
    ("Nimm die Tasse am Henkel", "not_english"), ("Gib mir den Hammer sofort bitte", "not_english"),
    ("1234 5678", "not_understood"),
])
def test_bad_commands_raise_a_clear_error(parser, command, kind):
    with pytest.raises(CommandError) as err:
        parser.parse(command)
    assert err.value.kind == kind and str(err.value)
