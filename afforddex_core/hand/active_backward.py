"""Penetration terms whose backward pass visits only the pairs that penetrate.

The optimisation's penetration terms are sums of relu(depth) over many pairs (object point x candidate
hand shape; sphere x sphere), and at any step only some of the pairs overlap: every other pair has a
gradient of exactly zero. These autograd functions evaluate every pair without a graph and, in the
backward pass, visit the overlapping pairs alone: where the gradient is short (a point inside a box, two
overlapping spheres) it is written out with autograd's own products, else the graph is rebuilt for those
pairs with the forward's very operations. The gradient is the one plain autograd gives, to the last bit,
for a fraction of the operations (a zero added to a float sum changes nothing, and the pairs are visited
in the same order).
"""

from __future__ import annotations

from collections.abc import Sequence

import torch

from afforddex_core.hand.primitive_sdf import box_sdf, capsule_sdf, cylinder_sdf, sphere_sdf


def shape_local(m: torch.Tensor, points: torch.Tensor) -> torch.Tensor:
    """Points (..., 3) in the frames of world-to-shape transforms m (..., 3, 4)."""
    return (m[..., :3] * points[..., None, :]).sum(-1) + m[..., 3]


def pair_signed_distance(m: torch.Tensor, points: torch.Tensor, kind: torch.Tensor, size: torch.Tensor,
                         kinds: Sequence[str]) -> torch.Tensor:
    """Signed distance (...) of points (..., 3) to shapes whose world-to-shape transforms are m (..., 3, 4),
    kinds (...) indices into `kinds`, sizes (..., 3) zero padded. Every kind present runs on every pair
    and each pair takes its own kind's value."""
    local = shape_local(m, points)
    formulas = {"box": lambda: box_sdf(local, size),
                "capsule": lambda: capsule_sdf(local, size[..., 0], size[..., 1]),
                "cylinder": lambda: cylinder_sdf(local, size[..., 0], size[..., 1]),
                "sphere": lambda: sphere_sdf(local, size[..., 0])}
    if len(kinds) == 1:
        return formulas[kinds[0]]()
    out = torch.full(kind.shape, float("inf"), dtype=m.dtype, device=m.device)
    for i, name in enumerate(kinds):
        out = torch.where(kind == i, formulas[name](), out)
    return out


def _box_inside_grad(m: torch.Tensor, points: torch.Tensor, half: torch.Tensor, g: torch.Tensor) -> torch.Tensor:
    """Gradient (M, 12) of g * box_sdf by the transform m (M, 3, 4) for points (M, 3) inside their boxes: there
    the distance is the largest of |x| - half, x = m [p, 1], so only that axis' row of m moves it. The
    products in autograd's order (g sign(x_a), then by [p, 1]), so that the values match it bit for bit."""
    local = shape_local(m, points)
    axis = (local.abs() - half).argmax(dim=-1)
    gx = torch.zeros_like(local).scatter_(1, axis[:, None], g[:, None] * local.gather(1, axis[:, None]).sgn())
    return torch.cat([gx[:, :, None] * points[:, None, :], gx[:, :, None]], dim=-1).reshape(-1, 12)


class NearPenetration(torch.autograd.Function):
    """Penetration depth (B, N) = relu(-min over k of the signed distance) of points (B, N, 3) against
    their k candidate shapes; shape transforms are rows (B G, 12) of `table`, picked by `rows` (B, N, k).
    Differentiable in `table` only."""

    @staticmethod
    def forward(ctx, table: torch.Tensor, points: torch.Tensor, rows: torch.Tensor, kind: torch.Tensor,
                size: torch.Tensor, kinds: tuple[str, ...]) -> torch.Tensor:
        b, n, k = rows.shape
        m = table.index_select(0, rows.reshape(-1)).view(b, n, k, 3, 4)
        sd, nearest = pair_signed_distance(m, points[:, :, None], kind, size, kinds).min(dim=-1)
        depth = torch.relu(-sd)
        ctx.save_for_backward(table, points, rows, kind, size, nearest, depth)
        ctx.kinds = kinds
        return depth

    @staticmethod
    def backward(ctx, grad: torch.Tensor):
        table, points, rows, kind, size, nearest, depth = ctx.saved_tensors
        out = torch.zeros_like(table)
        bi, ni = (depth > 0).nonzero(as_tuple=True)  # row-major: the forward's order of pairs
        if bi.numel():
            ki = nearest[bi, ni]
            r = rows[bi, ni, ki]
            if ctx.kinds == ("box",):
                out.index_add_(0, r, _box_inside_grad(table.index_select(0, r).view(-1, 3, 4), points[bi, ni],
                                                      size[bi, ni, ki], -grad[bi, ni]))
                return out, None, None, None, None, None
            with torch.enable_grad():
                m = table.index_select(0, r).view(-1, 3, 4).detach().requires_grad_(True)
                sd = pair_signed_distance(m, points[bi, ni], kind[bi, ni, ki], size[bi, ni, ki], ctx.kinds)
                (g,) = torch.autograd.grad(torch.relu(-sd), m, grad[bi, ni])
            out.index_add_(0, r, g.reshape(-1, 12))
        return out, None, None, None, None, None


class SphereOverlap(torch.autograd.Function):
    """(B,) sum over sphere pairs (i, j) of relu(r_i + r_j - |c_i - c_j|), centres (B, S, 3), radii (S,)."""

    @staticmethod
    def forward(ctx, centres: torch.Tensor, reach: torch.Tensor, i: torch.Tensor, j: torch.Tensor) -> torch.Tensor:
        """reach (P,): r_i + r_j of each pair."""
        diff = centres.index_select(1, i) - centres.index_select(1, j)
        dist = diff.norm(dim=-1)
        overlap = torch.relu(reach - dist)
        ctx.save_for_backward(diff, dist, overlap, i, j)
        ctx.spheres = centres.shape[1]
        return overlap.sum(-1)

    @staticmethod
    def backward(ctx, grad: torch.Tensor):
        diff, dist, overlap, i, j = ctx.saved_tensors
        b, s = diff.shape[0], ctx.spheres
        out = torch.zeros((b * s, 3), dtype=diff.dtype, device=diff.device)
        bi, pi = (overlap > 0).nonzero(as_tuple=True)
        if not bi.numel():
            return out.view(b, s, 3), None, None, None
        # autograd's norm backward, grad (diff / |diff|), zero where |diff| = 0, on the overlapping pairs
        d = dist[bi, pi, None]
        g_diff = -grad[bi, None] * (diff[bi, pi] / d).masked_fill(d == 0, 0.0)
        # the two halves summed last, as autograd sums its two index_select branches
        out = out.index_add(0, bi * s + i[pi], g_diff) + out.index_add(0, bi * s + j[pi], -g_diff)
        return out.view(b, s, 3), None, None, None
