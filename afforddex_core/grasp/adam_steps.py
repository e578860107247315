"""Adam for a handful of tensors with their own step sizes, by the fused kernel that
torch.optim.Adam(fused=True) runs, called directly: the same arithmetic, bit for bit, without the
optimiser's per-step Python (parameter groups, state look-ups, grouping by device), which costs more
than the arithmetic when the tensors are a few hundred numbers, as in the grasp optimisation. The compiled
optimisation traces step_in_graph instead, the same update in plain tensor arithmetic."""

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

    def step_in_graph(self, grads: Sequence[torch.Tensor]) -> None:
        """step() by plain tensor arithmetic, for a torch.compile graph to trace and fuse with the gradient's
        computation (the fused kernel is opaque to it): Adam's update in its textbook order, equal to the
        fused kernel's to float rounding."""
        b1, b2 = self.betas
        for p, g, m, v, n, lr in zip(self.params, grads, self.exp_avg, self.exp_avg_sq, self.steps, self.lrs,
                                     strict=True):
            n.add_(1.0)
            m.mul_(b1).add_(g, alpha=1.0 - b1)
            v.mul_(b2).addcmul_(g, g, value=1.0 - b2)
            denom = (v.sqrt() / torch.sqrt(1.0 - b2 ** n)).add_(self.eps)
            p.sub_(m / denom * (lr / (1.0 - b1 ** n)))
