"""Self-penetration spheres: explicit ones from a config, or spheres inscribed in the collision boxes."""

from __future__ import annotations

import numpy as np

from afforddex_core.hand.link_geometry import LinkShape


def inscribed_spheres(shapes: list[LinkShape], min_radius: float) -> list[tuple[str, float, float, float, float]]:
    """Spheres inside each box/capsule/sphere (radius = its thinnest half extent), in a row along its long axis.

    Inscribed spheres only overlap when the shapes themselves do, so the open
    hand is free of self-penetration by construction and a detected overlap is real.
    """
    out = []
    for s in shapes:
        if s.kind == "box":
            half = np.asarray(s.size)
            r = float(half.min())
            axis = int(np.argmax(half))
            span = float(half[axis] - r)
        elif s.kind in ("capsule", "cylinder"):
            r = float(s.size[0]) if s.kind == "capsule" else float(min(s.size))
            axis, span = 2, float(s.size[1] if s.kind == "capsule" else s.size[1] - r)
        else:
            r, axis, span = float(s.size[0]), 2, 0.0
        if r < min_radius:
            continue
        n = max(1, int(np.ceil(span / r)) + 1) if span > 1e-9 else 1
        for t in np.linspace(-span, span, n) if n > 1 else [0.0]:
            local = np.zeros(3)
            local[axis] = t
            c = s.pose[:3, :3] @ local + s.pose[:3, 3]
            out.append((s.link, float(c[0]), float(c[1]), float(c[2]), r))
    return out


def sphere_pair_mask(sphere_links: list[str], excluded: set[tuple[str, str]]) -> np.ndarray:
    """(S, S) upper-triangular mask of the sphere pairs that count: distinct spheres whose
    (sorted) link pair is not excluded; (link, link) in `excluded` skips pairs on one link."""
    s = len(sphere_links)
    mask = np.zeros((s, s), dtype=bool)
    for i in range(s):
        for j in range(i + 1, s):
            mask[i, j] = tuple(sorted((sphere_links[i], sphere_links[j]))) not in excluded
    return mask
