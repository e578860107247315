"""Splits: disjoint unseen sets of about a third of the categories each; 80/20 within seen ones; one-shot."""

from __future__ import annotations

import pytest

from afforddex_core.data.objects import category_names
from afforddex_core.data.splits import DEV_FOLDS, SPLITS, make_split, unseen_categories

OBJECTS = [(c, i) for c in category_names() for i in range(20)]


def test_open_sets_are_disjoint_thirds_of_the_default_release_categories():
    a, b = set(unseen_categories("open_set_a")), set(unseen_categories("open_set_b"))
    n = len(category_names("core"))
    assert not a & b and (a | b) <= set(category_names("core"))
    assert abs(len(a) - n / 3) <= 1 and abs(len(b) - n / 3) <= 1


@pytest.mark.parametrize("name", SPLITS)
def test_every_object_is_in_exactly_one_side(name):
    s = make_split(name, OBJECTS)
    assert not set(s.train) & set(s.test)
    aside = [o for o in OBJECTS if o[0] in s.set_aside]
    assert len(s.train) + len(s.test) + len(aside) == len(OBJECTS)


def test_open_set_a_trains_80_percent_of_seen_and_tests_all_unseen():
    s = make_split("open_set_a", OBJECTS)
    unseen = set(s.unseen)
    seen_test = [o for o in s.test if o.rsplit("_", 1)[0] not in unseen]
    seen_all = [o for o in OBJECTS if o[0] not in unseen]
    assert len(seen_test) == len(seen_all) // 5
    assert not [o for o in s.train if o.rsplit("_", 1)[0] in unseen]


def test_one_shot_adds_one_object_per_unseen_category():
    base, shot = make_split("open_set_b", OBJECTS), make_split("one_shot_b", OBJECTS)
    added = set(shot.train) - set(base.train)
    assert sorted(o.rsplit("_", 1)[0] for o in added) == sorted(shot.unseen)


def test_close_set_has_no_unseen_and_unknown_split_is_named():
    assert make_split("close_set", OBJECTS).unseen == ()
    with pytest.raises(ValueError, match="unknown split 'open_set_c'"):
        make_split("open_set_c", OBJECTS)


@pytest.mark.parametrize("fold", DEV_FOLDS)
def test_the_development_split_never_touches_open_set_a_test_categories(fold):
    a, dev = make_split("open_set_a", OBJECTS), make_split(fold, OBJECTS)
    a_unseen = set(a.unseen)
    category = lambda o: o.rsplit("_", 1)[0]  # noqa: E731
    assert set(dev.set_aside) == a_unseen
    assert not {category(o) for o in dev.train + dev.test} & a_unseen  # A's test categories: nowhere
    own = set(dev.unseen) - a_unseen
    assert len(own) == 5 and own <= {c for c, _ in OBJECTS} - a_unseen
    assert set(dev.train) < set(a.train) and not {category(o) for o in dev.train} & own
    assert {category(o) for o in dev.test if category(o) in own} == own  # every object of its own unseen tests
    assert len([o for o in dev.test if category(o) in own]) == 5 * 20
    assert set(unseen_categories(fold)) == own | a_unseen  # the planner's "never trained on"


def test_the_development_folds_hold_out_different_categories():
    a_unseen = set(unseen_categories("open_set_a"))
    own = [set(unseen_categories(f)) - a_unseen for f in DEV_FOLDS]
    assert all(len(o) == 5 for o in own)
    assert len(set().union(*own)) == 5 * len(DEV_FOLDS)  # no category held out by two folds


def test_users_objects_are_split_by_name_beside_the_built_ones():
    """A scene index with users' meshes (`user_<file>`, of a known category or a new one) splits as the built objects
    do: every fifth of a category's user objects tests; built objects keep their names and places."""
    from afforddex_core.training.data import split_entries

    index = ([{"object": f"mug_{i:03d}", "category": "mug"} for i in range(5)]
             + [{"object": f"user_cup{i}", "category": "mug"} for i in range(5)]
             + [{"object": "user_brick", "category": "brick"}] * 2)  # two scenes of one object
    entries = split_entries(index)
    assert ("mug", 3, "mug_003") in entries and ("mug", 4, "user_cup4") in entries and len(entries) == 11
    s = make_split("open_set_a", entries)
    assert set(s.test) == {"mug_004", "user_cup4"} and "user_brick" in s.train
    built = [(c, i) for c, i, name in entries if not name.startswith("user")]
    assert make_split("open_set_a", built).train == tuple(o for o in s.train if not o.startswith("user"))
