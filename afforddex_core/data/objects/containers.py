"""Containers and other round upright objects: mug, cup, bowl, bottle, wineglass, teapot, kettle,
cylinder, lotion pump, trigger sprayer. Frames: z up, the object standing on z = 0."""

from __future__ import annotations

import numpy as np

from afforddex_core.data.objects.catalog import Params, category
from afforddex_core.data.objects.pieces import Piece, arc, box, capsule, cylinder, sphere

Z = np.array([0.0, 0.0, 1.0])
RIM = 0.008  # m, height of the rim band


def _upright(part: str, z0: float, z1: float, radius: float) -> Piece:
    return cylinder(part, (0, 0, z0), (0, 0, z1), radius)


@category("mug", ("handle", "body", "rim"), r=(0.035, 0.045), h=(0.08, 0.11), hr=(0.025, 0.034),
          tube=(0.006, 0.009))
def mug(p: Params) -> list[Piece]:
    r, h = p["r"], p["h"]
    return [_upright("body", 0, h - RIM, r), _upright("rim", h - RIM, h, r + 0.002),
            *arc("handle", (r - 0.004, 0, h * 0.5), p["hr"], p["tube"], -np.pi / 2, np.pi / 2, 6)]


@category("cup", ("body", "rim"), r=(0.03, 0.042), h=(0.08, 0.12))
def cup(p: Params) -> list[Piece]:
    r, h = p["r"], p["h"]
    return [_upright("body", 0, h * 0.5, r * 0.85), _upright("body", h * 0.5 - 0.005, h - RIM, r),
            _upright("rim", h - RIM, h, r + 0.002)]


@category("bowl", ("body", "rim"), r=(0.06, 0.08), h=(0.05, 0.075))
def bowl(p: Params) -> list[Piece]:
    r, h = p["r"], p["h"]
    return [_upright("body", 0, 0.3 * h, 0.55 * r), _upright("body", 0.28 * h, 0.65 * h, 0.85 * r),
            _upright("body", 0.63 * h, h - RIM, r), _upright("rim", h - RIM, h, r + 0.003)]


@category("bottle", ("cap", "neck", "body"), r=(0.028, 0.04), h=(0.12, 0.18), rn=(0.011, 0.016), neck=(0.03, 0.06))
def bottle(p: Params) -> list[Piece]:
    r, h, rn, n = p["r"], p["h"], p["rn"], p["neck"]
    return [_upright("body", 0, h, r), _upright("body", h - 0.002, h + 0.02, (r + rn) / 2),
            _upright("neck", h + 0.018, h + 0.02 + n, rn), _upright("cap", h + 0.02 + n - 0.002, h + 0.04 + n, rn + 0.002)]


@category("wineglass", ("bowl", "stem", "base"), rb=(0.035, 0.045), stem=(0.06, 0.09), rbase=(0.03, 0.04))
def wineglass(p: Params) -> list[Piece]:
    rb, s = p["rb"], p["stem"]
    return [_upright("base", 0, 0.006, p["rbase"]), _upright("stem", 0.004, 0.006 + s, 0.0055),
            sphere("bowl", (0, 0, 0.006 + s + 0.85 * rb), rb), _upright("bowl", 0.006 + s + 0.85 * rb, 0.006 + s + 1.6 * rb, rb * 0.95)]


@category("teapot", ("handle", "spout", "lid", "body"), r=(0.06, 0.075), hr=(0.035, 0.045), spout=(0.05, 0.07))
def teapot(p: Params) -> list[Piece]:
    r = p["r"]
    top = 1.75 * r
    return [_upright("body", 0, 0.3 * r, 0.7 * r), sphere("body", (0, 0, 0.9 * r), r),
            _upright("body", 0.9 * r, top, 0.72 * r),
            capsule("spout", (0.7 * r, 0, 0.8 * r), (0.7 * r + p["spout"], 0, 0.8 * r + p["spout"]), 0.012),
            *arc("handle", (-0.85 * r, 0, 0.95 * r), p["hr"], 0.008, np.pi / 2, 3 * np.pi / 2, 6),
            _upright("lid", top - 0.002, top + 0.012, 0.5 * r), sphere("lid", (0, 0, top + 0.018), 0.012)]


@category("kettle", ("handle", "spout", "lid", "body"), r=(0.065, 0.08), h=(0.14, 0.19), hr=(0.05, 0.065))
def kettle(p: Params) -> list[Piece]:
    r, h, hr = p["r"], p["h"], p["hr"]
    return [_upright("body", 0, h, r), _upright("lid", h - 0.002, h + 0.01, 0.6 * r),
            capsule("spout", (0.8 * r, 0, 0.25 * h), (1.35 * r, 0, 0.7 * h), 0.014),
            *arc("handle", (-0.1 * r, 0, h + 0.005 - hr * np.sin(np.radians(25))), hr, 0.011, np.radians(25),
                 np.radians(155), 6)]


@category("cylinder", ("body",), r=(0.025, 0.045), h=(0.08, 0.18))
def plain_cylinder(p: Params) -> list[Piece]:
    return [_upright("body", 0, p["h"], p["r"])]


@category("lotionpump", ("pump", "body"), r=(0.03, 0.04), h=(0.12, 0.16), stem=(0.025, 0.04))
def lotionpump(p: Params) -> list[Piece]:
    r, h, s = p["r"], p["h"], p["stem"]
    return [_upright("body", 0, h, r), _upright("pump", h - 0.002, h + s, 0.009),
            box("pump", (0.012, 0, h + s + 0.008), (0.03, 0.011, 0.009))]


@category("triggersprayer", ("trigger", "neck", "body"), r=(0.035, 0.045), h=(0.13, 0.18), head=(0.045, 0.06))
def triggersprayer(p: Params) -> list[Piece]:
    r, h, hd = p["r"], p["h"], p["head"]
    neck_top = h + 0.035
    return [_upright("body", 0, h, r), _upright("neck", h - 0.002, neck_top, 0.016),
            box("neck", (hd / 2 - 0.01, 0, neck_top + 0.018), (hd / 2 + 0.012, 0.016, 0.02)),
            box("trigger", (hd - 0.012, 0, neck_top - 0.012), (0.007, 0.009, 0.022))]
