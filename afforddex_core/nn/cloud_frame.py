"""The frame the networks see a cloud in: xy centred on the cloud's bounding box, z from its lowest point.

Clouds come in a world frame whose z is up with the table top cut away (fusion's workspace box), so
the frame keeps metric scale and gravity; only the object's place on the table is taken out.
"""

from __future__ import annotations

import torch


def cloud_origin(points: torch.Tensor) -> torch.Tensor:
    """(B, 3) origin of each cloud (B, N, 3)."""
    lo, hi = points.amin(dim=1), points.amax(dim=1)
    origin = 0.5 * (lo + hi)
    origin[:, 2] = lo[:, 2]
    return origin
