"""Synonyms of the training parts in AFM training sentences: never a dataset part's name, applied only to
training items, and every variant in the sentence table."""

from __future__ import annotations

import numpy as np

from afforddex_core.affordance.part_synonyms import PART_SYNONYMS, synonym_sentences, with_synonym
from afforddex_core.data.objects.catalog import category_names, get_category


def _part_names() -> set[str]:
    return {p for c in category_names() for p in get_category(c).parts}


def test_no_synonym_is_a_part_name():
    names = _part_names()
    words = {w for options in PART_SYNONYMS.values() for s in options for w in [s, *s.split()]}
    assert not words & names
    assert set(PART_SYNONYMS) <= names


def test_synonym_replaces_the_part_only():
    s = "hold the object from the left by contacting the handle"
    out = synonym_sentences(s, "handle")
    assert out == [f"hold the object from the left by contacting the {w}" for w in PART_SYNONYMS["handle"]]
    assert synonym_sentences("hold the handlebar", "handle") == []  # whole words only
    assert synonym_sentences(s, "stem") == []  # a part without synonyms
    assert synonym_sentences("use the object by contacting the rim of the rim", "rim")[0] == \
        "use the object by contacting the rim of the edge"  # the last mention


def test_with_synonym_draws_about_half():
    rng = np.random.default_rng(0)
    s = "lift the object by contacting the head"
    out = [with_synonym(s, "head", rng) for _ in range(400)]
    changed = sum(o != s for o in out)
    assert 150 < changed < 250
    assert {o for o in out if o != s} == set(synonym_sentences(s, "head"))
    assert with_synonym(s, "head", rng, p=0.0) == s
