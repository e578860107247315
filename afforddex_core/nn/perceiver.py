"""Perceiver IO (Jaegle et al. 2021): a latent array reads the input by cross-attention, processes itself
by self-attention, and is read back by an output query array through a decoder cross-attention."""

from __future__ import annotations

import torch
from torch import nn


class CrossAttention(nn.Module):
    """Pre-norm cross-attention with a feed-forward block: queries (B, Q, D) attend to context (B, K, Dc).
    `dropout` (training only) drops attention weights and the attention's and the feed-forward's outputs before
    each residual sum, as a standard transformer block does; the weights' names stay those of a block without it."""

    def __init__(self, dim: int, context_dim: int, heads: int = 4, residual: bool = True,
                 dropout: float = 0.0) -> None:
        super().__init__()
        self.norm_q, self.norm_kv = nn.LayerNorm(dim), nn.LayerNorm(context_dim)
        self.attn = nn.MultiheadAttention(dim, heads, kdim=context_dim, vdim=context_dim, batch_first=True,
                                          dropout=dropout)
        self.ff = nn.Sequential(nn.LayerNorm(dim), nn.Linear(dim, 2 * dim), nn.GELU(), nn.Linear(2 * dim, dim))
        self.drop = nn.Dropout(dropout)
        self.residual = residual

    def forward(self, queries: torch.Tensor, context: torch.Tensor,
                context_padding: torch.Tensor | None = None) -> torch.Tensor:
        kv = self.norm_kv(context)
        out, _ = self.attn(self.norm_q(queries), kv, kv, key_padding_mask=context_padding, need_weights=False)
        out = self.drop(out)
        x = queries + out if self.residual else out
        return x + self.drop(self.ff(x))


class SelfAttention(nn.Module):
    def __init__(self, dim: int, heads: int = 4, dropout: float = 0.0) -> None:
        super().__init__()
        self.block = CrossAttention(dim, dim, heads, dropout=dropout)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.block(x, x)


class PerceiverIO(nn.Module):
    """latents (B, L, D) <- inputs (B, N, Din); self-attention x depth; outputs (B, M, Dq) <- latents."""

    def __init__(self, latent_dim: int, input_dim: int, query_dim: int, depth: int = 2, heads: int = 4,
                 dropout: float = 0.0) -> None:
        super().__init__()
        self.encode = CrossAttention(latent_dim, input_dim, heads, dropout=dropout)
        self.process = nn.ModuleList(SelfAttention(latent_dim, heads, dropout) for _ in range(depth))
        self.decode = CrossAttention(query_dim, latent_dim, heads, dropout=dropout)

    def forward(self, latents: torch.Tensor, inputs: torch.Tensor, queries: torch.Tensor) -> torch.Tensor:
        z = self.encode(latents, inputs)
        for block in self.process:
            z = block(z)
        return self.decode(queries, z)
