"""An ensemble of AFMs trained alike (different seeds): their maps averaged.

The members share one config (normals, category masking, sentence features, subsets), so the ensemble
reads the same inputs as each of them. `predict` deals the random subsets out among the members
(subsets.py): two members on two subsets each cost about what one AFM on four does.
"""

from __future__ import annotations

from collections.abc import Sequence

import torch
from torch import nn

from afforddex_core.affordance.afm import AffordanceFlow, AFMConfig
from afforddex_core.affordance.subsets import predict_on_subsets
from afforddex_core.affordance.support import SupportSegmenter


class AFMEnsemble(nn.Module):
    def __init__(self, members: Sequence[AffordanceFlow]) -> None:
        super().__init__()
        if not members:
            raise ValueError("an AFM ensemble needs at least one member")
        configs = {m.cfg for m in members}
        if len(configs) != 1:
            raise ValueError("the ensemble's AFMs must share one model config (normals, category masking, "
                             f"sizes); got {len(configs)} different ones")
        self.members = nn.ModuleList(members)
        self.support: SupportSegmenter | None = None  # as AffordanceFlow.support

    @property
    def cfg(self) -> AFMConfig:
        return self.members[0].cfg

    def flags_on_table(self, table_z: float) -> None:
        for member in self.members:
            member.flags_on_table(table_z)

    def sentence_for(self, sentence: str, category: str | None) -> str:
        return self.members[0].sentence_for(sentence, category)

    def sentence_features(self, encoder, sentence: str, category: str | None) -> torch.Tensor:
        return self.members[0].sentence_features(encoder, sentence, category)

    def cloud_normals(self, points: torch.Tensor) -> torch.Tensor | None:
        return self.members[0].cloud_normals(points)

    @torch.no_grad()
    def predict(self, points: torch.Tensor, text: torch.Tensor, direction: torch.Tensor, steps: int | None = None,
                generator: torch.Generator | None = None, temperature: float | None = None,
                normals: torch.Tensor | None = None, calibrated: bool = True) -> torch.Tensor:
        """(B, N) affordance: the members' subset maps averaged (AffordanceFlow.predict's contract)."""
        return predict_on_subsets(list(self.members), points, text, direction, steps, generator, temperature,
                                  normals, calibrated, self.support)
