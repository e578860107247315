"""Embeddings of the flow time and of the discrete grasp direction."""

from __future__ import annotations

import math

import torch
from torch import nn


class TimeEmbedding(nn.Module):
    """Sinusoidal features of t in [0, 1] through an MLP -> (B, dim)."""

    def __init__(self, dim: int, frequencies: int = 32) -> None:
        super().__init__()
        self.register_buffer("freqs", torch.exp(torch.linspace(0.0, math.log(1000.0), frequencies)), persistent=False)
        self.net = nn.Sequential(nn.Linear(2 * frequencies, dim), nn.GELU(), nn.Linear(dim, dim))

    def forward(self, t: torch.Tensor) -> torch.Tensor:
        angles = t[:, None] * self.freqs[None] * math.pi
        return self.net(torch.cat([angles.sin(), angles.cos()], dim=-1))


class DirectionEmbedding(nn.Module):
    """The six-way one-hot of the direction (all zero when unknown) through an MLP -> (B, dim)."""

    def __init__(self, dim: int, directions: int = 6) -> None:
        super().__init__()
        self.net = nn.Sequential(nn.Linear(directions, dim), nn.GELU(), nn.Linear(dim, dim))

    def forward(self, one_hot: torch.Tensor) -> torch.Tensor:
        return self.net(one_hot)
