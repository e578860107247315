"""Points fixed in the hand's links, moved to the world frame, with the backward pass written out.

The same gather and products as plain autograd code, forward and backward, so the values and the
gradients are the same to the last bit; the backward runs as three operations instead of autograd's
dozen (expand, product, two slice gradients and their sum, the gather's gradient), which matters in
the grasp optimisation's inner loop."""

from __future__ import annotations

import torch


def move_points(rows: torch.Tensor, link: torch.Tensor, local: torch.Tensor, rotate_only: bool = False) -> torch.Tensor:
    """World points (B, P, 3) of local points (P, 3) on links `link` (P,) by plain autograd (`rotate_only`:
    directions, without the translation); `rows` as LinkPoints takes them."""
    t = rows.index_select(1, link).view(rows.shape[0], -1, 3, 4)  # index_select backpropagates cheaply
    out = (t[..., :3] * local[None, :, None, :]).sum(-1)  # elementwise: far faster than P tiny matmuls
    return out if rotate_only else out + t[..., 3]


class LinkPoints(torch.autograd.Function):
    """World points (B, P, 3) of local points (P, 3) on links `link` (P,), given the links' top three
    rows of their world transforms, flattened (B, L, 12)."""

    @staticmethod
    def forward(ctx, rows: torch.Tensor, link: torch.Tensor, local: torch.Tensor) -> torch.Tensor:
        ctx.save_for_backward(link, local)
        ctx.links = rows.shape[1]
        return move_points(rows, link, local)

    @staticmethod
    def backward(ctx, grad: torch.Tensor):
        link, local = ctx.saved_tensors
        b, p, _ = grad.shape
        per_point = torch.cat([grad[..., None] * local[None, :, None, :], grad[..., None]], dim=-1)
        out = torch.zeros((b, ctx.links, 12), dtype=grad.dtype, device=grad.device)
        return out.index_add_(1, link, per_point.view(b, p, 12)), None, None
