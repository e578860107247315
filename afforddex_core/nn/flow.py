"""Conditional flow matching with the linear (rectified) path.

x_t = (1 - t) x0 + t x1, x0 ~ N(0, I), velocity target x1 - x0; sampling integrates dx/dt = v(x, t)
from t = 0 to 1 with Euler steps; the one-step estimate of x1 from x_t is x_t + (1 - t) v. At t = 0 the path
holds nothing of x1, so the L2-trained velocity there is E[x1 | condition] - x0 and that estimate is the
conditional mean (mean_estimate).
"""

from __future__ import annotations

from collections.abc import Callable

import torch

Velocity = Callable[[torch.Tensor, torch.Tensor], torch.Tensor]  # (x_t, t (B,)) -> v


def sample_times(batch: int, device: torch.device | str = "cpu", generator: torch.Generator | None = None) -> torch.Tensor:
    return torch.rand(batch, device=device, generator=generator)


def _expand(t: torch.Tensor, like: torch.Tensor) -> torch.Tensor:
    return t.reshape(-1, *([1] * (like.dim() - 1)))


def interpolate(x0: torch.Tensor, x1: torch.Tensor, t: torch.Tensor) -> torch.Tensor:
    te = _expand(t, x1)
    return (1.0 - te) * x0 + te * x1


def velocity_target(x0: torch.Tensor, x1: torch.Tensor) -> torch.Tensor:
    return x1 - x0


def one_step_estimate(x_t: torch.Tensor, t: torch.Tensor, velocity: torch.Tensor) -> torch.Tensor:
    return x_t + (1.0 - _expand(t, x_t)) * velocity


@torch.no_grad()
def euler_sample(velocity: Velocity, x0: torch.Tensor, steps: int) -> torch.Tensor:
    """Integrate from noise x0 to t = 1 in `steps` equal Euler steps."""
    if steps < 1:
        raise ValueError(f"steps must be >= 1, got {steps}")
    x, dt = x0, 1.0 / steps
    for i in range(steps):
        t = torch.full((x.shape[0],), i * dt, device=x.device, dtype=x.dtype)
        x = x + dt * velocity(x, t)
    return x


@torch.no_grad()
def mean_estimate(velocity: Velocity, x0: torch.Tensor) -> torch.Tensor:
    """The one-step estimate of x1 from the noise x0 at t = 0: the trained network's conditional mean of x1."""
    t = torch.zeros((x0.shape[0],), device=x0.device, dtype=x0.dtype)
    return one_step_estimate(x0, t, velocity(x0, t))
