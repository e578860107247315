"""LEAP Hand (right), 16 DoF: the single source of truth for its kinematics and geometry.

Figures from the public LEAP descriptions (docs/robot-kinematics.md, section 1):
joint origins (URDF xyz/rpy, Onshape full precision for the finger bases),
axes (0, 0, -1) in every child frame, limits, masses and the collision boxes.

Motor order (LEAP_Hand_API) = joint order here: index 0-3, middle 4-7,
ring 8-11, thumb 12-15; per finger abduction, MCP, PIP, DIP; thumb CMC,
axial, MCP, IP. Model convention: 0 rad = flat open hand. Driver convention
(cmd_leap and the read-back services): model angle + pi, so pi = flat.
Root frame: the palm (`palm_lower` in the URDFs): fingers along +x, knuckle
row along y (index at +y), palmar side -z.
"""

from __future__ import annotations

import math

import numpy as np

from afforddex_core.robots.description import Geom, Joint, Link, Pose, RobotDescription, Site

LEAP_OFFSET = math.pi
LEAP_MAX_VELOCITY = 8.48  # rad/s, URDF <limit velocity>
LEAP_EFFORT = 0.95
HALF_PI = 1.57079  # the URDF's own rounded value, kept so FK matches the published files
AXIS = (0.0, 0.0, -1.0)

_FINGER_LIMITS = {"abd": (-1.047, 1.047), "mcp": (-0.314, 2.23), "pip": (-0.506, 1.885), "dip": (-0.366, 2.042)}
_THUMB_LIMITS = {"cmc": (-0.349, 2.094), "axl": (-0.47, 2.443), "mcp": (-1.20, 1.90), "ipl": (-1.34, 1.88)}
_FINGER_BASE = {"if": (-0.0070952, 0.0230578, -0.0187224), "mf": (-0.0070952, -0.0223922, -0.0187224),
                "rf": (-0.0070952, -0.0678422, -0.0187224)}
_DIP_OFFSET = {"if": (0.0, -0.0361, 0.0002), "mf": (0.0, -0.0361, 0.0002), "rf": (0.0, -0.03609, 0.0002)}
FINGERTIP_POINT = (0.0, -0.048, 0.015)  # in each finger's distal frame
THUMBTIP_POINT = (0.0, -0.060, -0.015)  # in the thumb's distal frame

# Menagerie/URDF names of each joint, by our name (motor order).
MJCF_NAMES = {"abd": "rot", "mcp": "mcp", "pip": "pip", "dip": "dip", "cmc": "cmc", "axl": "axl", "ipl": "ipl"}

_SKIN = (0.15, 0.15, 0.17, 1.0)
_PAD = (0.92, 0.92, 0.9, 1.0)


def _boxes(spec, rgba=_SKIN) -> tuple[Geom, ...]:
    out = []
    for half, centre, *quat in spec:
        pose = Pose.from_quat(centre, quat[0]) if quat else Pose(tuple(centre))
        out.append(Geom("box", tuple(half), pose, rgba))
    return tuple(out)


PALM_BOXES = _boxes([
    ((0.011, 0.013, 0.017), (-0.009, 0.008, -0.011)),
    ((0.011, 0.013, 0.017), (-0.009, -0.037, -0.011)),
    ((0.011, 0.013, 0.017), (-0.009, -0.082, -0.011)),
    ((0.029, 0.010, 0.023), (-0.066, -0.078, -0.0115), (0.989016, 0, 0, -0.147806)),
    ((0.010, 0.060, 0.015), (-0.030, -0.035, -0.003)),
    ((0.005, 0.060, 0.010), (-0.032, -0.035, -0.024), (0.923956, 0, 0.382499, 0)),
    ((0.012, 0.058, 0.023), (-0.048, -0.033, -0.0115)),
    ((0.022, 0.026, 0.023), (-0.078, -0.053, -0.0115)),
    ((0.002, 0.018, 0.017), (-0.098, -0.009, -0.006)),
    ((0.022, 0.028, 0.002), (-0.078, -0.003, 0.010)),
])
BASE_BOXES = _boxes([
    ((0.010, 0.003, 0.017), (0, 0.018, 0.0147)), ((0.014, 0.020, 0.010), (-0.027, 0.042, 0.015)),
    ((0.017, 0.003, 0.010), (-0.0262, 0.020, 0.0146)), ((0.010, 0.012, 0.004), (-0.0295, 0.035, 0.029)),
    ((0.007, 0.010, 0.002), (0, 0.005, 0.030)), ((0.007, 0.010, 0.002), (0, 0.005, -0.001)),
])
PROXIMAL_BOXES = _boxes([((0.017, 0.013, 0.011), (0.0075, -0.0002, -0.011))])
MIDDLE_BOXES = _boxes([
    ((0.008, 0.003, 0.013), (0, -0.020, 0.015)), ((0.010, 0.002, 0.017), (0, -0.016, 0.015)),
    ((0.007, 0.010, 0.002), (0, -0.0045, 0.030)), ((0.007, 0.010, 0.002), (0, -0.0045, 0)),
    ((0.017, 0.011, 0.013), (0.0075, -0.035, 0.015)),
])
DISTAL_BOXES = _boxes([
    ((0.010, 0.003, 0.015), (0, -0.017, 0.015)), ((0.007, 0.011, 0.002), (0, -0.006, 0.030)),
    ((0.007, 0.011, 0.002), (0, -0.006, -0.001)),
]) + _boxes([((0.0105, 0.015, 0.012), (-0.0008, -0.0348, 0.0145))], _PAD)
THUMB_MP_BOXES = _boxes([((0.017, 0.013, 0.011), (-0.0075, -0.0002, -0.011))])
THUMB_BS_BOXES = _boxes([
    ((0.009, 0.0165, 0.002), (0, 0, -0.0015)), ((0.007, 0.002, 0.010), (0, -0.015, -0.013)),
    ((0.007, 0.002, 0.010), (0, 0.015, -0.013)),
])
THUMB_PX_BOXES = _boxes([
    ((0.010, 0.020, 0.012), (0, 0.0105, -0.014)), ((0.010, 0.002, 0.016), (0, 0.031, -0.015)),
    ((0.007, 0.010, 0.002), (0, 0.042, 0.001)), ((0.007, 0.010, 0.002), (0, 0.042, -0.029)),
    ((0.005, 0.012, 0.009), (-0.0135, 0.0175, -0.011656)),
])
THUMB_DS_BOXES = _boxes([
    ((0.010, 0.018, 0.012), (0, -0.0085, -0.015)), ((0.010, 0.002, 0.015), (0, -0.029, -0.014)),
    ((0.004, 0.012, 0.009), (0.015, -0.0175, -0.0115)),
]) + _boxes([((0.0105, 0.0155, 0.012), (-0.0008, -0.0468, -0.0145))], _PAD)


def _joint(name, parent, child, xyz, rpy, limits) -> Joint:
    return Joint(name, parent, child, Pose.from_rpy(xyz, rpy), "revolute", AXIS, limits[0], limits[1],
                 LEAP_MAX_VELOCITY, LEAP_EFFORT)


def _build() -> RobotDescription:
    links = [Link("palm", 0.237, PALM_BOXES)]
    joints: list[Joint] = []
    sites: list[Site] = []
    for f in ("if", "mf", "rf"):
        links += [Link(f"{f}_bs", 0.044, BASE_BOXES), Link(f"{f}_px", 0.032, PROXIMAL_BOXES),
                  Link(f"{f}_md", 0.037, MIDDLE_BOXES), Link(f"{f}_ds", 0.016, DISTAL_BOXES)]
        lim = _FINGER_LIMITS
        joints += [  # motor order: abduction first, then MCP, PIP, DIP
            _joint(f"{f}_abd", f"{f}_bs", f"{f}_px", (-0.0122, 0.0381, 0.0145), (-HALF_PI, 0, HALF_PI), lim["abd"]),
            _joint(f"{f}_mcp", "palm", f"{f}_bs", _FINGER_BASE[f], (HALF_PI, HALF_PI, 0), lim["mcp"]),
            _joint(f"{f}_pip", f"{f}_px", f"{f}_md", (0.015, 0.0143, -0.013), (HALF_PI, -HALF_PI, 0), lim["pip"]),
            _joint(f"{f}_dip", f"{f}_md", f"{f}_ds", _DIP_OFFSET[f], (0, 0, 0), lim["dip"]),
        ]
        sites.append(Site(f"{f}_tip", f"{f}_ds", FINGERTIP_POINT))
    links += [Link("th_mp", 0.032, THUMB_MP_BOXES), Link("th_bs", 0.003, THUMB_BS_BOXES),
              Link("th_px", 0.038, THUMB_PX_BOXES), Link("th_ds", 0.049, THUMB_DS_BOXES)]
    lim = _THUMB_LIMITS
    joints += [
        _joint("th_cmc", "palm", "th_mp", (-0.0693952, -0.0012422, -0.0216224), (0, HALF_PI, 0), lim["cmc"]),
        _joint("th_axl", "th_mp", "th_bs", (0, 0.0143, -0.013), (HALF_PI, -HALF_PI, 0), lim["axl"]),
        _joint("th_mcp", "th_bs", "th_px", (0, 0.0145, -0.017), (-HALF_PI, 0, 0), lim["mcp"]),
        _joint("th_ipl", "th_px", "th_ds", (0, 0.0466, 0.0002), (0, 0, 3.14159), lim["ipl"]),
    ]
    sites.append(Site("th_tip", "th_ds", THUMBTIP_POINT))
    fingers = [f"{f}_{p}" for f in ("if", "mf", "rf") for p in ("bs", "px", "md")]
    bases = ("if_bs", "mf_bs", "rf_bs")
    pairs = [("palm", b) for b in fingers + ["th_mp", "th_bs", "th_px"]]  # touching by design (menagerie)
    pairs += [(a, b) for a in bases for b in bases if a != b] + [("th_mp", b) for b in bases]
    exclusions = {tuple(sorted(p)) for p in pairs}
    names = [j.name for j in joints]
    aliases = {
        "urdf": {n: str(i) for i, n in enumerate(names)},
        "mjcf": {n: f"{n[:2]}_{MJCF_NAMES[n[3:]]}" for n in names},
    }
    return RobotDescription("leap_right", "palm", tuple(links), tuple(joints), tuple(sites),
                            tuple(sorted(set(exclusions))), aliases)


LEAP_RIGHT = _build()
LEAP_HAND = LEAP_RIGHT.joint_group()


def model_to_driver(q: np.ndarray) -> np.ndarray:
    """Model angles (0 = flat) to the LEAP driver's angles (pi = flat)."""
    return np.asarray(q, dtype=float) + LEAP_OFFSET


def driver_to_model(q: np.ndarray) -> np.ndarray:
    """LEAP driver angles (pi = flat) to model angles (0 = flat)."""
    return np.asarray(q, dtype=float) - LEAP_OFFSET


def allegro_to_model(q: np.ndarray) -> np.ndarray:
    """`cmd_allegro` angles: same order and zero as the model (0 = flat)."""
    return np.asarray(q, dtype=float).copy()


def ones_to_model(x: np.ndarray) -> np.ndarray:
    """`cmd_ones` values in [-1, 1] scaled onto each joint's range."""
    x = np.asarray(x, dtype=float)
    return 0.5 * (x + 1.0) * (LEAP_HAND.upper - LEAP_HAND.lower) + LEAP_HAND.lower
