"""Shadow Hand as DexGraspNet uses it: 22 DoF, no wrist, the palm a free root.

Figures from docs/robot-kinematics.md section 3 (DexGraspNet's
shadow_hand_wrist_free.xml): body offsets, axes, ranges, capsule/box collision
primitives, fingertip sites and the 19 self-penetration keypoints.

Coupling: the real hand couples each finger's J0 to J1 by a tendon
(J0 ~ 1.142 J1 +- 0.14 rad). DexGraspNet and DexGYS treat all 22 joints as
independent, and their data breaks the tendon; to keep their grasps
representable, this model does the same and `coupling_violation` reports how
far a configuration is from the tendon.
Root frame: the palm; fingers along +z, index at +x, palmar side -y.
"""

from __future__ import annotations

import numpy as np

from afforddex_core.robots.description import Geom, Joint, Link, Pose, RobotDescription, Site

FLEX = (0.0, 1.571)
_RGBA = (0.8, 0.75, 0.7, 1.0)


def _capsule(r: float, half: float) -> tuple[Geom, ...]:
    return (Geom("capsule", (r, half), Pose((0.0, 0.0, half)), _RGBA),)


def _joint(name, parent, child, pos, axis, rng, quat=(1.0, 0.0, 0.0, 0.0)) -> Joint:
    return Joint(name, parent, child, Pose.from_quat(pos, quat), "revolute", tuple(axis), rng[0], rng[1], 2.0, 2.0)


def _build() -> RobotDescription:
    links = [Link("palm", 0.3, (Geom("box", (0.032, 0.0111, 0.049), Pose((0.011, 0.0, 0.038)), _RGBA),
                                Geom("box", (0.011, 0.0111, 0.025), Pose((-0.032, 0.0, 0.014)), _RGBA)))]
    joints: list[Joint] = []
    sites: list[Site] = []

    def finger(f: str, parent: str, knuckle_pos) -> None:
        links.extend([Link(f"{f}knuckle", 0.008), Link(f"{f}proximal", 0.030, _capsule(0.010, 0.0225)),
                      Link(f"{f}middle", 0.017, _capsule(0.00805, 0.0125)),
                      Link(f"{f}distal", 0.012, _capsule(0.00705, 0.012))])
        up = f.upper()
        joints.extend([
            _joint(f"{up}J3", parent, f"{f}knuckle", knuckle_pos, (0, 1, 0), (-0.349, 0.349)),
            _joint(f"{up}J2", f"{f}knuckle", f"{f}proximal", (0, 0, 0), (1, 0, 0), FLEX),
            _joint(f"{up}J1", f"{f}proximal", f"{f}middle", (0, 0, 0.045), (1, 0, 0), FLEX),
            _joint(f"{up}J0", f"{f}middle", f"{f}distal", (0, 0, 0.025), (1, 0, 0), FLEX),
        ])
        sites.append(Site(f"{f}tip", f"{f}distal", (0.0, 0.0, 0.026)))

    finger("ff", "palm", (0.033, 0, 0.095))
    finger("mf", "palm", (0.011, 0, 0.099))
    finger("rf", "palm", (-0.011, 0, 0.095))
    links.append(Link("lfmetacarpal", 0.03, (Geom("box", (0.0095, 0.0111, 0.025), Pose((-0.0165, 0, 0.010)), _RGBA),)))
    joints.append(_joint("LFJ4", "palm", "lfmetacarpal", (-0.017, 0, 0.044), (0.570977, 0, 0.820966), (0.0, 0.785)))
    finger("lf", "lfmetacarpal", (-0.017, 0, 0.044))
    links += [Link("thbase", 0.010), Link("thproximal", 0.040, _capsule(0.013, 0.019)), Link("thhub", 0.005),
              Link("thmiddle", 0.020, _capsule(0.011, 0.016)), Link("thdistal", 0.016, _capsule(0.00918, 0.013))]
    joints += [
        _joint("THJ4", "palm", "thbase", (0.034, -0.009, 0.029), (0, 0, -1), (-1.047, 1.047), (0.923956, 0, 0.382499, 0)),
        _joint("THJ3", "thbase", "thproximal", (0, 0, 0), (1, 0, 0), (0.0, 1.222)),
        _joint("THJ2", "thproximal", "thhub", (0, 0, 0.038), (1, 0, 0), (-0.209, 0.209)),
        _joint("THJ1", "thhub", "thmiddle", (0, 0, 0), (0, 1, 0), (-0.524, 0.524)),
        _joint("THJ0", "thmiddle", "thdistal", (0, 0, 0.032), (0, 1, 0), (-1.571, 0.0)),
    ]
    sites.append(Site("thtip", "thdistal", (0.0, 0.0, 0.0275)))
    aliases = {"dexgraspnet": {j.name: f"robot0:{j.name}" for j in joints}}
    return RobotDescription("shadow", "palm", tuple(links), tuple(joints), tuple(sites), (), aliases)


SHADOW_HAND = _build()
SHADOW_JOINTS = SHADOW_HAND.joint_group()

# DexGraspNet's initial pose (joint_angles_mu), in the joint order above.
SHADOW_CANONICAL = (0.1, 0, 0.6, 0, 0, 0, 0.6, 0, -0.1, 0, 0.6, 0, 0, -0.2, 0, 0.6, 0, 0, 1.2, 0, -0.2, 0)


def coupling_violation(q: np.ndarray) -> np.ndarray:
    """Per finger (FF, MF, RF, LF): how far (rad) J0 lies outside the tendon band around 1.142 J1."""
    q = np.asarray(q, dtype=float)
    j1 = q[..., [2, 6, 10, 15]]
    j0 = q[..., [3, 7, 11, 16]]
    slack = np.abs(0.00705 * j0 - 0.00805 * j1) - 0.001
    return np.maximum(slack, 0.0) / 0.00705
