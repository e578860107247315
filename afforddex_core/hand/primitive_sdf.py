"""Signed distances to primitives in their own frame (torch, differentiable). Negative inside.

Box: half extents h. Capsule and cylinder: (radius, half length) along z. Sphere: radius.
"""

from __future__ import annotations

import torch

_EPS = 1e-20


def _norm(v: torch.Tensor) -> torch.Tensor:
    return torch.sqrt((v * v).sum(-1) + _EPS)  # smooth at zero: finite gradients


def box_sdf(p: torch.Tensor, half: torch.Tensor) -> torch.Tensor:
    q = p.abs() - half
    return _norm(q.clamp_min(0.0)) + q.max(dim=-1).values.clamp_max(0.0)


def capsule_sdf(p: torch.Tensor, radius: torch.Tensor, half: torch.Tensor) -> torch.Tensor:
    z = torch.maximum(torch.minimum(p[..., 2], half), -half)
    axis_point = torch.stack([torch.zeros_like(z), torch.zeros_like(z), z], -1)
    return _norm(p - axis_point) - radius


def sphere_sdf(p: torch.Tensor, radius: torch.Tensor) -> torch.Tensor:
    return _norm(p) - radius


def cylinder_sdf(p: torch.Tensor, radius: torch.Tensor, half: torch.Tensor) -> torch.Tensor:
    d = torch.stack([_norm(p[..., :2]) - radius, p[..., 2].abs() - half], -1)
    return d.max(dim=-1).values.clamp_max(0.0) + _norm(d.clamp_min(0.0))


def primitive_sdf(kind: str, p: torch.Tensor, size: torch.Tensor) -> torch.Tensor:
    """Signed distance of local points p (..., 3) to one primitive of `kind` and `size`."""
    if kind == "box":
        return box_sdf(p, size)
    if kind == "capsule":
        return capsule_sdf(p, size[0], size[1])
    if kind == "cylinder":
        return cylinder_sdf(p, size[0], size[1])
    if kind == "sphere":
        return sphere_sdf(p, size[0])
    raise ValueError(f"no signed distance for primitive kind '{kind}'")
