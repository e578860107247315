"""Point-set operations for PointNet++: farthest point sampling, ball query, gathering, interpolation.

All take batched tensors: points (B, N, 3), features (B, N, C). Written with cdist and topk, so they run
on any device without compiled extensions; on a CPU the farthest point sample runs fpsample's C++ loop, which
picks the same points in the same order (exact ties aside).
"""

from __future__ import annotations

import fpsample
import numpy as np
import torch


def gather(x: torch.Tensor, idx: torch.Tensor) -> torch.Tensor:
    """x (B, N, C), idx (B, ...) -> (B, ..., C)."""
    b = x.shape[0]
    flat = idx.reshape(b, -1)
    out = torch.gather(x, 1, flat[..., None].expand(-1, -1, x.shape[-1]))
    return out.reshape(*idx.shape, x.shape[-1])


@torch.no_grad()
def farthest_point_sample(points: torch.Tensor, count: int) -> torch.Tensor:
    """(B, count) indices of a farthest-point sample, starting at each cloud's first point (deterministic).
    float32 clouds on a CPU go through fpsample's C++ loop (about 6 times faster for 4 x 1024 -> 256 on 2 cores;
    the same points in the same order, but where distances tie exactly, as in a grid or at duplicate points, it
    may take another of the tied points); others through `farthest_point_loop`."""
    b, n, _ = points.shape
    if count > n:
        raise ValueError(f"cannot sample {count} of {n} points")
    if points.device.type == "cpu" and points.dtype == torch.float32 and count >= 1:
        picks = [fpsample.fps_sampling(np.ascontiguousarray(p), count, start_idx=0) for p in points.detach().numpy()]
        return torch.from_numpy(np.stack(picks).astype(np.int64))
    return farthest_point_loop(points, count)


@torch.no_grad()
def farthest_point_loop(points: torch.Tensor, count: int) -> torch.Tensor:
    """farthest_point_sample in torch operations, on any device: ties go to the lowest index."""
    b, n, _ = points.shape
    idx = torch.zeros(b, count, dtype=torch.long, device=points.device)
    dist = torch.full((b, n), float("inf"), dtype=points.dtype, device=points.device)
    last = torch.zeros(b, dtype=torch.long, device=points.device)
    rows = torch.arange(b, device=points.device)
    for i in range(count):
        idx[:, i] = last
        d = ((points - points[rows, last][:, None]) ** 2).sum(-1)
        dist = torch.minimum(dist, d)
        last = dist.argmax(-1)
    return idx


@torch.no_grad()
def ball_query(points: torch.Tensor, centres: torch.Tensor, radius: float, count: int) -> torch.Tensor:
    """(B, S, count) indices of up to `count` nearest points within `radius` of each centre; slots beyond
    the ball's population repeat the nearest point (PointNet++'s padding)."""
    d = torch.cdist(centres, points)  # (B, S, N)
    k = min(count, points.shape[1])
    near, idx = d.topk(k, dim=-1, largest=False)
    idx = torch.where(near <= radius, idx, idx[..., :1])
    if k < count:
        idx = torch.cat([idx, idx[..., :1].expand(-1, -1, count - k)], dim=-1)
    return idx


def three_nn_interpolate(target: torch.Tensor, source: torch.Tensor, features: torch.Tensor) -> torch.Tensor:
    """Inverse-distance weighted features of the 3 nearest source points at each target point.

    target (B, N, 3), source (B, S, 3), features (B, S, C) -> (B, N, C)."""
    k = min(3, source.shape[1])
    d, idx = torch.cdist(target, source).topk(k, dim=-1, largest=False)
    w = 1.0 / (d + 1e-8)
    w = w / w.sum(-1, keepdim=True)
    return (gather(features, idx) * w[..., None]).sum(-2)
