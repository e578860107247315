"""The tail mean of the weights (training/weight_average.py): which steps enter it and what it holds."""

from __future__ import annotations

import pytest
import torch
from torch import nn

from afforddex_core.training.weight_average import TailAverage, first_averaged_step, saved_mean


def test_the_averaged_steps_are_the_last_fraction():
    assert first_averaged_step(100, 0.5) == 51
    assert first_averaged_step(100, 1.0) == 1
    assert first_averaged_step(10, 0.01) == 10  # at least the last step
    for bad in (0.0, -0.1, 1.5):
        with pytest.raises(ValueError, match="fraction"):
            first_averaged_step(10, bad)


def test_the_mean_is_the_uniform_mean_of_the_averaged_steps():
    model = nn.Linear(2, 1)
    average = TailAverage(model, total_steps=5, fraction=0.4)
    for step in range(1, 6):
        with torch.no_grad():
            model.weight.fill_(float(step))
            model.bias.fill_(-float(step))
        average.update(model, step)
    assert average.count == 2
    weights = average.weights()
    assert torch.allclose(weights["weight"], torch.full((1, 2), 4.5))
    assert torch.allclose(weights["bias"], torch.tensor([-4.5]))
    again = TailAverage(nn.Linear(2, 1), total_steps=5, fraction=0.4)
    again.load_state_dict(average.state_dict())
    assert again.count == 2 and torch.equal(again.weights()["weight"], weights["weight"])
    assert torch.equal(saved_mean(average.state_dict())["bias"], weights["bias"])
    assert saved_mean(TailAverage(nn.Linear(2, 1), total_steps=5, fraction=0.4).state_dict()) is None
