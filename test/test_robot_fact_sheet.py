"""Joint names, order, limits and the LEAP motor mapping match docs/robot-kinematics.md.

The test reads the fact sheet's tables itself, so a change on either side shows here.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

from afforddex_core.hand.config import load_hand_config
from afforddex_core.robots.gen3 import GEN3
from afforddex_core.robots.leap_hand import LEAP_RIGHT
from afforddex_core.robots.shadow_hand import SHADOW_HAND

SHEET = (Path(__file__).resolve().parents[1] / "docs" / "robot-kinematics.md").read_text()


def section(title: str) -> str:
    start = SHEET.index(title)
    ends = [e for e in (SHEET.find("\n## ", start + 1), SHEET.find("\n### ", start + 1)) if e > 0]
    return SHEET[start: min(ends) if ends else None]


def rows(text: str) -> list[list[str]]:
    out = []
    for line in text.splitlines():
        if line.startswith("|") and not set(line) <= set("|-: "):
            out.append([c.strip() for c in line.strip().strip("|").split("|")])
    return out


def num(s: str) -> float:
    return float(s.replace("−", "-"))


def rng(s: str) -> tuple[float, float]:
    lo, hi = s.split("…")
    return num(lo), num(hi)


def vec(s: str) -> np.ndarray:
    return np.array([num(v) for v in re.search(r"\(([^)]*)\)", s).group(1).split(",")])


def test_leap_motor_map_names_and_order():
    table = [r for r in rows(section("### 1.1 Name map")) if r[0].isdigit()]
    assert [int(r[0]) for r in table] == list(range(16))
    joints = LEAP_RIGHT.joints
    for motor, row in enumerate(table):
        ours = joints[motor]  # our joint order is the motor order
        assert LEAP_RIGHT.aliases["urdf"][ours.name] == str(motor)
        assert LEAP_RIGHT.aliases["mjcf"][ours.name] == row[4], (motor, ours.name, row[4])
        assert ours.child == row[5], f"motor {motor}: joint {ours.name} moves {ours.child}, sheet says {row[5]}"
    assert list(load_hand_config("leap").joints) == [j.name for j in joints]
    perm = [int(v) for v in re.search(r"`mjcf_index → real motor` = `\[([^\]]+)\]`", SHEET).group(1).split(",")]
    mjcf_order = [f"{f}_{p}" for f in ("if", "mf", "rf") for p in ("mcp", "rot", "pip", "dip")] + \
                 ["th_cmc", "th_axl", "th_mcp", "th_ipl"]
    for mjcf_index, motor in enumerate(perm):
        assert LEAP_RIGHT.aliases["mjcf"][joints[motor].name] == mjcf_order[mjcf_index]


def test_leap_limits():
    table = rows(section("### 1.6 Limits"))
    checked = set()
    for r in table:
        m = re.search(r"\(([\d,]+)\)", r[0])
        if not m:
            continue
        lo, hi = rng(r[1])
        dlo, dhi = rng(r[3])
        for motor in (int(v) for v in m.group(1).split(",")):
            j = LEAP_RIGHT.joints[motor]
            assert (j.lower, j.upper) == (lo, hi), (motor, j.name)
            assert abs(j.lower + math.pi - dlo) < 1e-3 and abs(j.upper + math.pi - dhi) < 1e-3  # driver range
            checked.add(motor)
    assert checked == set(range(16))
    assert all(j.velocity == 8.48 and j.effort == 0.95 and j.axis == (0, 0, -1) for j in LEAP_RIGHT.joints)


def test_gen3_joints_origins_and_limits():
    table = [r for r in rows(section("### 2.1 6DOF joint table")) if r[0].startswith("joint_")]
    ours = {j.name: j for j in GEN3.joints}
    assert [r[0] for r in table] == [j.name for j in GEN3.actuated_joints]
    for r in table:
        j = ours[r[0]]
        assert (j.parent, j.child) == (r[1], r[2])
        assert np.allclose(j.origin.xyz, vec(r[3]))
        assert j.velocity == num(r[7]) and j.effort == num(r[8])
        if r[5] == "continuous":
            assert j.kind == "continuous" and (j.lower, j.upper) == (-2 * math.pi, 2 * math.pi)
        else:
            assert j.kind == "revolute" and (j.lower, j.upper) == rng(r[6])


def test_shadow_joints_order_axes_and_ranges():
    table = rows(section("### 3.1 Tree"))
    named = {}
    for r in table:
        m = re.match(r"([A-Z]{2}J\d)", r[4]) if len(r) >= 7 and re.fullmatch(r"[a-z]+", r[0]) else None
        if m:
            named[m.group(1)] = (r[0], r[1], r[5], r[6])
    ours = {j.name: j for j in SHADOW_HAND.joints}
    order = re.search(r"\*\*DexGraspNet joint order:\*\* depth-first as in the table: ([^.]+)\.", SHEET).group(1)
    expected_order = []
    for token in (t.strip() for t in order.split(",")):
        m = re.match(r"([A-Z]{2})J(\d)…(\d)", token)
        expected_order += [f"{m.group(1)}J{k}" for k in range(int(m.group(2)), int(m.group(3)) - 1, -1)] if m else [token]
    assert [j.name for j in SHADOW_HAND.joints] == expected_order
    assert len(expected_order) == 22
    assert len(named) == 11  # the rows the table spells out: FF (4), LFJ4, LFJ3, thumb (5)
    for name, (body, parent, axis, limits) in named.items():
        j = ours[name]
        assert j.child == body and j.parent == parent, name
        assert np.allclose(j.axis, vec(axis)), name
        assert (j.lower, j.upper) == rng(limits), name
    # finger joints not spelled out in the table follow FF's
    for f in ("MF", "RF", "LF"):
        for k in range(4):
            assert (ours[f"{f}J{k}"].lower, ours[f"{f}J{k}"].upper) == (ours[f"FFJ{k}"].lower, ours[f"FFJ{k}"].upper)


@pytest.mark.parametrize("hand, count", [("leap", 16), ("shadow", 22)])
def test_hand_configs_use_the_models_order(hand, count):
    cfg = load_hand_config(hand)
    assert len(cfg.joints) == count and all(len(v) == count for v in cfg.poses.values())
