"""Tail weight averaging (as in stochastic weight averaging): the uniform mean of a model's weights over the last
fraction of a run's optimiser steps, kept beside the training weights by torch's `AveragedModel`.

A mean over many steps sits nearer the middle of the region the optimiser wanders in at the end of training than
any one step does; `afforddex train --average-last F` ships it as model.pt (the last step's own weights go to
model_unaveraged.pt)."""

from __future__ import annotations

import math

from torch import nn
from torch.optim.swa_utils import AveragedModel


def first_averaged_step(total_steps: int, fraction: float) -> int:
    """The 1-based step from which weights enter the mean: the last `fraction` of `total_steps` (at least one)."""
    if not 0.0 < fraction <= 1.0:
        raise ValueError(f"the averaged fraction must lie in (0, 1], got {fraction}")
    return max(1, total_steps - max(1, math.floor(fraction * total_steps)) + 1)


class TailAverage:
    """The running uniform mean of `model`'s parameters over the steps from `first_averaged_step` on."""

    def __init__(self, model: nn.Module, total_steps: int, fraction: float) -> None:
        self.first_step = first_averaged_step(total_steps, fraction)
        self.mean = AveragedModel(model)  # default averaging: the uniform running mean

    @property
    def count(self) -> int:
        return int(self.mean.n_averaged)

    def update(self, model: nn.Module, step: int) -> None:
        """Call after the optimiser's `step`-th update (1-based)."""
        if step >= self.first_step:
            self.mean.update_parameters(model)

    @property
    def module(self) -> nn.Module:
        """The averaged model itself (a copy of the trained one holding the mean)."""
        return self.mean.module

    def weights(self) -> dict:
        """The averaged model's state dict (the model's own keys); call only once count > 0."""
        return self.mean.module.state_dict()

    def state_dict(self) -> dict:
        return self.mean.state_dict()

    def load_state_dict(self, state: dict) -> None:
        self.mean.load_state_dict(state)


def saved_mean(state: dict) -> dict | None:
    """The averaged weights in a saved `TailAverage.state_dict()` (the model's own keys), None before any step."""
    if int(state["n_averaged"]) == 0:
        return None
    return {k.removeprefix("module."): v for k, v in state.items() if k.startswith("module.")}
