"""Camera placements: the paper's five views around an object."""

from __future__ import annotations

import numpy as np

from afforddex_core.perception.camera import look_at


def paper_five_views(bbox_lo, bbox_hi, standoff: float = 0.35) -> list[np.ndarray]:
    """One camera above the bounding-box centre and four at its sides, all looking at the centre.

    The side cameras sit half the longest edge (plus `standoff`, so the object fits the view) out
    along +-x and +-y from the centre and a quarter of the longest edge above it; the top camera
    is half the longest edge plus `standoff` above the centre.
    """
    lo, hi = np.asarray(bbox_lo, float), np.asarray(bbox_hi, float)
    if np.any(hi <= lo):
        raise ValueError("bounding box must have positive extent")
    c = (lo + hi) / 2
    longest = float(np.max(hi - lo))
    out = [look_at(c + np.array([0.0, 0.0, longest / 2 + standoff]), c, up=(1.0, 0.0, 0.0))]
    for d in ((1, 0), (-1, 0), (0, 1), (0, -1)):
        eye = c + np.array([d[0], d[1], 0.0]) * (longest / 2 + standoff) + np.array([0.0, 0.0, longest / 4])
        out.append(look_at(eye, c))
    return out
