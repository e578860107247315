"""The grasp vector the flow runs on: 6D rotation, normalised translation, normalised joints (25 for LEAP).

rotation     first two columns of R (Zhou et al. 2019), unit vectors as they are
translation  (t - cloud origin) / 0.1 m, the origin being the network cloud frame's (nn/cloud_frame.py)
joints       mapped linearly from [lower, upper] to [-1, 1]
"""

from __future__ import annotations

import torch

from afforddex_core.geometry.torch_rotations import matrix_to_rot6d, rot6d_to_matrix

TRANSLATION_SCALE = 0.1  # m


class GraspCoder:
    def __init__(self, lower: torch.Tensor, upper: torch.Tensor) -> None:
        if lower.shape != upper.shape or not torch.all(upper > lower):
            raise ValueError("joint limits must have equal shapes and upper > lower")
        self.lower, self.upper = lower.float(), upper.float()
        self.dim = 6 + 3 + lower.numel()

    def encode(self, rotation: torch.Tensor, translation: torch.Tensor, joints: torch.Tensor,
               origin: torch.Tensor) -> torch.Tensor:
        """rotation (B, 3, 3), translation (B, 3), joints (B, J), origin (B, 3) -> (B, dim)."""
        q = 2.0 * (joints - self.lower) / (self.upper - self.lower) - 1.0
        return torch.cat([matrix_to_rot6d(rotation), (translation - origin) / TRANSLATION_SCALE, q], dim=-1)

    def decode(self, x: torch.Tensor, origin: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """(B, dim) -> rotation (B, 3, 3), translation (B, 3) in the world frame, joints (B, J)."""
        rotation = rot6d_to_matrix(x[:, :6])
        translation = x[:, 6:9] * TRANSLATION_SCALE + origin
        joints = self.lower + (x[:, 9:] + 1.0) * 0.5 * (self.upper - self.lower)
        return rotation, translation, joints
