"""Grasp synthesis: the energy terms mean what they say, kept grasps pass every check, the hold test
tells a grasp from an empty hand."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import torch

from afforddex_core.data.objects import sample_object
from afforddex_core.data.semantics import semantic_table
from afforddex_core.data.synthesis.energy import force_closure
from afforddex_core.data.synthesis.groups import SYNTH_DIRECTIONS, groups_for
from afforddex_core.data.synthesis.hold_test import HoldTester
from afforddex_core.data.synthesis.optimise import OptimiserConfig
from afforddex_core.data.synthesis.synthesize import (
    MAX_APPROACH_DEG,
    MAX_PENETRATION,
    MIN_PART_FRACTION,
    HandModels,
    SynthesisConfig,
    synthesise_object,
)
from afforddex_core.geometry.rotations import quat_to_matrix

LIGHT = SynthesisConfig(groups_per_object=2, candidates_per_group=10, optimiser=OptimiserConfig(steps=60))


@pytest.fixture(scope="module")
def hands():
    torch.set_num_threads(1)
    return HandModels("leap")


@pytest.fixture(scope="module")
def cylinder_grasps(hands):
    obj = sample_object("cylinder", 0, 0)
    return obj, synthesise_object(obj, hands, LIGHT, seed=0)


def test_force_closure_is_zero_for_opposed_contacts_and_not_for_one_sided():
    pts = torch.tensor([[[0.03, 0, 0], [-0.03, 0, 0], [0, 0.03, 0], [0, -0.03, 0]]])
    inward = -pts / 0.03
    assert float(force_closure(pts, inward)) < 1e-6
    same_side = torch.tensor([[[0.03, 0, 0], [0.03, 0.01, 0], [0.03, -0.01, 0], [0.03, 0, 0.01]]])
    assert float(force_closure(same_side, -torch.tensor([[1.0, 0, 0]]).expand(1, 4, 3))) > 3.0


def test_groups_follow_the_semantic_table():
    sem = semantic_table()["knife"]
    groups = groups_for(sem)
    assert {g.part for g in groups} == {"handle", "blade"}
    assert {g.direction for g in groups} == set(SYNTH_DIRECTIONS) and "down" not in SYNTH_DIRECTIONS
    blade = next(g for g in groups if g.part == "blade")
    assert blade.intentions == tuple(i for i in ("use", "hold", "lift", "handover") if "blade" in sem.parts_for(i))


def test_kept_grasps_pass_every_check(cylinder_grasps):
    obj, grasps = cylinder_grasps
    assert len(grasps) >= 3
    for g in grasps:
        assert g["penetration_m"] < MAX_PENETRATION
        assert g["part_fraction"] >= MIN_PART_FRACTION
        assert g["approach_deg"] <= MAX_APPROACH_DEG
        assert 1 <= g["held_count"] == sum(g["held"]) <= 6
        assert len(g["joints"]) == 16 and len(g["quat_wxyz"]) == 4
        approach = quat_to_matrix(g["quat_wxyz"]) @ np.array([0, 0, -1.0])
        wanted = {"up": [0, 0, -1], "front": [1, 0, 0], "back": [-1, 0, 0], "left": [0, -1, 0], "right": [0, 1, 0]}
        angle = np.degrees(np.arccos(np.clip(approach @ np.array(wanted[g["direction"]], float), -1, 1)))
        assert angle == pytest.approx(g["approach_deg"], abs=0.5)


def test_the_hold_test_holds_a_kept_grasp_and_drops_an_empty_hand(hands, cylinder_grasps):
    obj, grasps = cylinder_grasps
    best = max(grasps, key=lambda g: g["held_count"])
    tester = HoldTester(hands.dense.config, obj)
    rot = quat_to_matrix(best["quat_wxyz"])
    again = tester.test(rot, np.array(best["translation"]), np.array(best["joints"]), np.array(best["squeeze"]))
    assert again.held.tolist() == [bool(h) for h in best["held"]], "the test repeats itself"
    away = np.array(best["translation"]) + np.array([0.0, 0.0, 0.3])
    empty = tester.test(rot, away, np.array(best["joints"]), np.array(best["squeeze"]))
    assert empty.count == 0 and empty.shift.min() > 0.02


def test_synthesis_repeats_with_the_seed(hands):
    obj = sample_object("bottle", 1, 0)
    light = dataclasses.replace(LIGHT, groups_per_object=1, candidates_per_group=6)
    a, b = synthesise_object(obj, hands, light, seed=4), synthesise_object(obj, hands, light, seed=4)
    assert a == b


def test_the_shadow_hand_runs_through_the_same_code():
    shadow = HandModels("shadow")
    obj = sample_object("cylinder", 0, 0)
    grasps = synthesise_object(obj, shadow, LIGHT, seed=0)
    assert grasps and all(len(g["joints"]) == 22 and g["hand"] == "shadow" for g in grasps)
    assert all(g["penetration_m"] < MAX_PENETRATION and g["held_count"] >= 1 for g in grasps)
