"""Household and workshop objects outside the default release: dumbbell, bucket, padlock, toolbox, iron,
dustpan. They are training categories for `dataset/release_extra/` (group "extra"): more kinds of shape
for the models to learn from, none of them a kind of any category a split holds out."""

from __future__ import annotations

import numpy as np

from afforddex_core.data.objects.catalog import EXTRA, Params, category
from afforddex_core.data.objects.pieces import Piece, arc, box, capsule, cylinder


@category("dumbbell", ("handle", "weight"), group=EXTRA, handle=(0.09, 0.12), rh=(0.013, 0.017), r=(0.035, 0.05),
          w=(0.03, 0.05))
def dumbbell(p: Params) -> list[Piece]:
    """Lying on the table along x: a bar between two discs."""
    hl, r, w = p["handle"], p["r"], p["w"]
    out = [cylinder("handle", (-hl / 2 - 0.002, 0, r), (hl / 2 + 0.002, 0, r), p["rh"])]
    for side in (1, -1):
        out.append(cylinder("weight", (side * hl / 2, 0, r), (side * (hl / 2 + w), 0, r), r))
    return out


@category("bucket", ("handle", "body"), group=EXTRA, r=(0.05, 0.065), h=(0.08, 0.11), tube=(0.004, 0.006))
def bucket(p: Params) -> list[Piece]:
    """A tapered pail with a wire handle arching over the top from side to side."""
    r, h, t = p["r"], p["h"], p["tube"]
    start = np.radians(10)
    centre_z = h - 0.01 - (r + t / 2) * np.sin(start)
    return [cylinder("body", (0, 0, 0), (0, 0, 0.5 * h), 0.85 * r), cylinder("body", (0, 0, 0.45 * h), (0, 0, h), r),
            *arc("handle", (0, 0, centre_z), r + t / 2, t, start, np.pi - start, 8)]


@category("padlock", ("shackle", "body"), group=EXTRA, w=(0.04, 0.055), d=(0.016, 0.022), hb=(0.035, 0.05),
          s=(0.012, 0.017), leg=(0.008, 0.02), tube=(0.0035, 0.005))
def padlock(p: Params) -> list[Piece]:
    """Standing on the table: a block with a U-shaped shackle on top."""
    w, hb, t = p["w"], p["hb"], p["tube"]
    s = min(p["s"], w / 2 - t - 0.003)
    top = hb + p["leg"]
    out = [box("body", (0, 0, hb / 2), (w / 2, p["d"] / 2, hb / 2))]
    for side in (1, -1):
        out.append(capsule("shackle", (side * s, 0, hb - 0.003), (side * s, 0, top), t))
    return out + arc("shackle", (0, 0, top), s, t, 0.0, np.pi, 6)


@category("toolbox", ("handle", "body"), group=EXTRA, l=(0.16, 0.22), w=(0.07, 0.09), h=(0.07, 0.1),
          post=(0.025, 0.035))
def toolbox(p: Params) -> list[Piece]:
    """A box with a carrying bar on two posts along its length."""
    L, w, h, post = p["l"], p["w"], p["h"], p["post"]
    hl = 0.3 * L
    bar = h + post
    out = [box("body", (0, 0, h / 2), (L / 2, w / 2, h / 2)), capsule("handle", (-hl, 0, bar), (hl, 0, bar), 0.009)]
    for side in (1, -1):
        out.append(box("handle", (side * hl, 0, h + post / 2 - 0.001), (0.006, 0.007, post / 2 + 0.002)))
    return out


@category("iron", ("handle", "body"), group=EXTRA, l=(0.17, 0.23), w=(0.08, 0.1), gap=(0.03, 0.04))
def clothes_iron(p: Params) -> list[Piece]:
    """A clothes iron on its soleplate: a flat body, a raised housing, and a handle bar above it."""
    L, w, gap = p["l"], p["w"], p["gap"]
    housing_top = 0.02 + 0.03
    bar = housing_top + gap
    return [box("body", (0, 0, 0.01), (L / 2, w / 2, 0.01)),
            box("body", (-0.05 * L, 0, 0.02 + 0.015), (0.38 * L, 0.38 * w, 0.015)),
            capsule("handle", (-0.3 * L, 0, bar), (0.25 * L, 0, bar), 0.011),
            box("handle", (-0.36 * L, 0, (housing_top + bar) / 2), (0.012, 0.01, gap / 2 + 0.004)),
            box("handle", (0.25 * L, 0, (housing_top + bar) / 2), (0.01, 0.009, gap / 2 + 0.004), pitch=0.35)]


@category("dustpan", ("handle", "scoop"), group=EXTRA, l=(0.15, 0.2), w=(0.17, 0.22), wall=(0.03, 0.045),
          handle=(0.1, 0.14))
def dustpan(p: Params) -> list[Piece]:
    """A flat scoop with a back wall and low sides, and a handle sticking out of the back."""
    L, w, wall, hl = p["l"], p["w"], p["wall"], p["handle"]
    out = [box("scoop", (0, 0, 0.002), (L / 2, w / 2, 0.002)),
           box("scoop", (-L / 2 + 0.002, 0, wall / 2), (0.002, w / 2, wall / 2))]
    for side in (1, -1):
        out.append(box("scoop", (-0.05 * L, side * (w / 2 - 0.002), wall * 0.35), (0.45 * L, 0.002, wall * 0.35)))
    z = wall * 0.7
    return out + [capsule("handle", (-L / 2 - 0.004, 0, z), (-L / 2 - hl, 0, z + 0.025), 0.011)]
