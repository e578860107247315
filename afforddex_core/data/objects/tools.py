"""Hand tools and utensils: knife, spoon, hammer, screwdriver, wrench, scissors, pen, toothbrush,
flashlight, frying pan. Long tools lie along x on a cylindrical base; pens and toothbrushes stand
in the two-disc shelf."""

from __future__ import annotations

import numpy as np

from afforddex_core.data.objects.catalog import Params, category
from afforddex_core.data.objects.pieces import Piece, arc, box, capsule, cylinder


def _along_x(part: str, x0: float, x1: float, radius: float, z: float = 0.0) -> Piece:
    return cylinder(part, (x0, 0, z), (x1, 0, z), radius)


@category("knife", ("handle", "blade"), support="base", handle=(0.09, 0.12), blade=(0.12, 0.18), width=(0.022, 0.032))
def knife(p: Params) -> list[Piece]:
    hl, bl, w = p["handle"], p["blade"], p["width"]
    return [box("handle", (-hl / 2, 0, 0), (hl / 2, 0.012, 0.01)),
            box("blade", (bl / 2 - 0.002, 0, 0), (bl / 2, w / 2, 0.0025))]


@category("spoon", ("handle", "head"), support="base", handle=(0.11, 0.15), rh=(0.018, 0.024))
def spoon(p: Params) -> list[Piece]:
    hl, rh = p["handle"], p["rh"]
    return [box("handle", (-hl / 2, 0, 0), (hl / 2, 0.007, 0.004)),
            cylinder("head", (rh - 0.004, 0, -0.006), (rh - 0.004, 0, 0.004), rh)]


@category("hammer", ("handle", "head"), support="base", handle=(0.22, 0.3), r=(0.012, 0.016), head=(0.09, 0.12))
def hammer(p: Params) -> list[Piece]:
    hl, r, hd = p["handle"], p["r"], p["head"]
    return [_along_x("handle", -hl, 0.0, r), box("head", (0.012, 0, 0), (0.018, hd / 2, 0.018))]


@category("screwdriver", ("handle", "shaft"), support="base", handle=(0.08, 0.11), r=(0.013, 0.018), shaft=(0.08, 0.12))
def screwdriver(p: Params) -> list[Piece]:
    hl, r, s = p["handle"], p["r"], p["shaft"]
    return [_along_x("handle", -hl, 0.0, r), _along_x("shaft", -0.002, s, 0.0035)]


@category("wrench", ("handle", "head"), support="base", handle=(0.14, 0.2), jaw=(0.02, 0.03))
def wrench(p: Params) -> list[Piece]:
    hl, j = p["handle"], p["jaw"]
    return [box("handle", (-hl / 2, 0, 0), (hl / 2, 0.011, 0.005)),
            box("head", (0.012, 0, 0), (0.014, j / 2 + 0.012, 0.006)),
            box("head", (0.032, j / 2 + 0.006, 0), (0.01, 0.006, 0.006)),
            box("head", (0.032, -j / 2 - 0.006, 0), (0.01, 0.006, 0.006))]


@category("scissors", ("handle", "blade"), support="base", ring=(0.016, 0.022), blade=(0.08, 0.11))
def scissors(p: Params) -> list[Piece]:
    rr, bl = p["ring"], p["blade"]
    out: list[Piece] = []
    for side in (1, -1):
        out += arc("handle", (-rr - 0.01, side * (rr + 0.003), 0), rr, 0.004, 0, 2 * np.pi, 8, plane="xy")
        out.append(box("blade", (bl / 2, side * 0.004, 0), (bl / 2 + 0.005, 0.007, 0.0025), yaw=-side * 0.06))
    return out


@category("pen", ("body", "cap", "tip"), support="penholder", length=(0.12, 0.145), r=(0.005, 0.0075), cap=(0.03, 0.045))
def pen(p: Params) -> list[Piece]:
    L, r, c = p["length"], p["r"], p["cap"]
    return [capsule("tip", (0, 0, 0.002), (0, 0, 0.012), 0.002), cylinder("tip", (0, 0, 0.003), (0, 0, 0.014), r * 0.7),
            cylinder("body", (0, 0, 0.012), (0, 0, L - c), r), cylinder("cap", (0, 0, L - c - 0.001), (0, 0, L), r + 0.001)]


@category("toothbrush", ("handle", "head"), support="penholder", length=(0.14, 0.17), r=(0.005, 0.007))
def toothbrush(p: Params) -> list[Piece]:
    L, r = p["length"], p["r"]
    return [capsule("handle", (0, 0, r), (0, 0, L - 0.03), r),
            box("head", (0, 0, L - 0.018), (0.005, 0.007, 0.018)),
            box("head", (0.007, 0, L - 0.018), (0.005, 0.006, 0.016))]


@category("flashlight", ("body", "head", "switch"), support="base", length=(0.11, 0.16), r=(0.014, 0.02), head=(0.025, 0.04))
def flashlight(p: Params) -> list[Piece]:
    L, r, hd = p["length"], p["r"], p["head"]
    return [_along_x("body", -L, 0.0, r), _along_x("head", -0.002, hd, r * 1.35),
            box("switch", (-L * 0.35, 0, r), (0.008, 0.005, 0.004))]


@category("fryingpan", ("handle", "body"), r=(0.09, 0.12), handle=(0.14, 0.18))
def fryingpan(p: Params) -> list[Piece]:
    r, hl = p["r"], p["handle"]
    return [cylinder("body", (0, 0, 0), (0, 0, 0.012), r * 0.85), cylinder("body", (0, 0, 0.01), (0, 0, 0.04), r),
            box("handle", (r + hl / 2 - 0.01, 0, 0.03), (hl / 2, 0.013, 0.008), pitch=-0.12)]
