"""Denoising diffusion (DDPM, DDIM) for the GFM baseline: the same network, another generative process.

Forward process over K levels with the cosine schedule (Nichol and Dhariwal 2021):
    x_k = sqrt(abar_k) x1 + sqrt(1 - abar_k) eps,  eps ~ N(0, I),  k = 1..K
The network predicts the clean sample x1 (as grasp diffusion models commonly do; the paper's losses then
apply to it directly). Its time input keeps flow matching's convention, t = 1 - k / K: t = 0 is noise,
t = 1 is clean. DDPM samples with all K ancestral steps; DDIM (eta = 0) with any number of them.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import torch

Denoiser = Callable[[torch.Tensor, torch.Tensor], torch.Tensor]  # (x_k, t (B,)) -> x1 estimate
LEVELS = 100  # K: diffusion levels of the baseline


def alpha_bar(levels: int = LEVELS, offset: float = 0.008) -> torch.Tensor:
    """(K + 1,) abar_k for k = 0..K, float64; abar_0 = 1, abar_K ~ 0 (betas clipped at 0.999)."""
    k = torch.arange(levels + 1, dtype=torch.float64)
    f = torch.cos((k / levels + offset) / (1 + offset) * math.pi / 2) ** 2
    abar = f / f[0]
    betas = (1 - abar[1:] / abar[:-1]).clamp(max=0.999)
    return torch.cat([abar[:1], torch.cumprod(1 - betas, 0)])


def sample_levels(batch: int, levels: int = LEVELS, device: torch.device | str = "cpu",
                  generator: torch.Generator | None = None) -> torch.Tensor:
    """(B,) integer levels uniform in 1..K."""
    return torch.randint(1, levels + 1, (batch,), device=device, generator=generator)


def level_time(k: torch.Tensor, levels: int = LEVELS) -> torch.Tensor:
    """The network's time input of level k."""
    return 1.0 - k.to(torch.float32) / levels


def add_noise(x1: torch.Tensor, k: torch.Tensor, eps: torch.Tensor, levels: int = LEVELS) -> torch.Tensor:
    a = alpha_bar(levels).to(x1.device)[k].to(x1.dtype).reshape(-1, *([1] * (x1.dim() - 1)))
    return a.sqrt() * x1 + (1 - a).sqrt() * eps


def _eps(x: torch.Tensor, x1: torch.Tensor, a: float) -> torch.Tensor:
    return (x - math.sqrt(a) * x1) / math.sqrt(max(1 - a, 1e-12))


@torch.no_grad()
def ddpm_sample(denoise: Denoiser, noise: torch.Tensor, levels: int = LEVELS,
                generator: torch.Generator | None = None) -> torch.Tensor:
    """Ancestral sampling through all K levels: x_{k-1} ~ q(x_{k-1} | x_k, x1_hat)."""
    abar = alpha_bar(levels).tolist()
    x = noise
    for k in range(levels, 0, -1):
        t = torch.full((x.shape[0],), 1.0 - k / levels, device=x.device, dtype=x.dtype)
        x1 = denoise(x, t)
        a, a_prev = abar[k], abar[k - 1]
        beta = 1 - a / a_prev
        mean = (math.sqrt(a_prev) * beta / (1 - a)) * x1 + (math.sqrt(1 - beta) * (1 - a_prev) / (1 - a)) * x
        if k > 1:
            var = beta * (1 - a_prev) / (1 - a)
            x = mean + math.sqrt(var) * torch.randn(x.shape, generator=generator, device=x.device, dtype=x.dtype)
        else:
            x = mean
    return x


@torch.no_grad()
def ddim_sample(denoise: Denoiser, noise: torch.Tensor, steps: int, levels: int = LEVELS) -> torch.Tensor:
    """Deterministic DDIM (eta = 0) over `steps` evenly spaced levels from K down to 0."""
    if not 1 <= steps <= levels:
        raise ValueError(f"DDIM steps must be in 1..{levels}, got {steps}")
    abar = alpha_bar(levels).tolist()
    ks = [round(levels - i * levels / steps) for i in range(steps + 1)]  # K, ..., 0
    x = noise
    for k, k_next in zip(ks[:-1], ks[1:], strict=False):
        t = torch.full((x.shape[0],), 1.0 - k / levels, device=x.device, dtype=x.dtype)
        x1 = denoise(x, t)
        eps = _eps(x, x1, abar[k])
        x = math.sqrt(abar[k_next]) * x1 + math.sqrt(1 - abar[k_next]) * eps
    return x
