"""Adam for a handful of tensors with their own step sizes, by the fused kernel that
torch.optim.Adam(fused=True) runs, called directly: the same arithmetic, bit for bit, without the
optimiser's per-step Python (parameter groups, state look-ups, grouping by device), which costs more
than the arithmetic when the tensors are a few hundred numbers, as in the grasp optimisation."""

from __future__ import annotations

from collections.abc import Sequence

import torch


class AdamSteps:
    def __init__(self, params: Sequence[torch.Tensor], lrs: Sequence[float], betas: tuple[float, float] = (0.9, 0.999),
                 eps: float = 1e-8) -> None:
        if len(params) != len(lrs):
            raise ValueError(f"{len(params)} tensors but {len(lrs)} step sizes")
        self.params, self.lrs, self.betas, self.eps = list(params), [float(x) for x in lrs], betas, eps
        self.exp_avg = [torch.zeros_like(p, memory_format=torch.preserve_format) for p in self.params]
        self.exp_avg_sq = [torch.zeros_like(p, memory_format=torch.preserve_format) for p in self.params]
        self.steps = [torch.tensor(0.0, dtype=torch.float32, device=p.device) for p in self.params]

    @torch.no_grad()
    def step(self, grads: Sequence[torch.Tensor]) -> None:
        """One Adam step of every tensor with its gradient (no weight decay, no amsgrad)."""
        if len(grads) != len(self.params):
            raise ValueError(f"{len(grads)} gradients for {len(self.params)} tensors")
        torch._foreach_add_(self.steps, 1)
        for i, lr in enumerate(self.lrs):
            # the kernel reads memory in the parameter's layout, as a .grad would be stored
            grad = grads[i].contiguous()
            torch._fused_adam_([self.params[i]], [grad], [self.exp_avg[i]], [self.exp_avg_sq[i]], [],
                               [self.steps[i]], amsgrad=False, lr=lr, beta1=self.betas[0], beta2=self.betas[1],
                               weight_decay=0.0, eps=self.eps, maximize=False)
