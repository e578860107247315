"""Affordance colours, shared by the web viewer, RViz's cloud and the PNGs: matplotlib's inferno map."""

from __future__ import annotations

import numpy as np
from matplotlib import colormaps


def affordance_colours(affordance: np.ndarray) -> np.ndarray:
    """(N, 3) uint8 inferno colours of affordance values in [0, 1]."""
    return (colormaps["inferno"](np.clip(affordance, 0.0, 1.0))[:, :3] * 255).astype(np.uint8)
