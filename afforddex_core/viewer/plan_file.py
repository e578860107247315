"""A plan on disk (`.npz`): the scene cloud, its affordance, the ranked grasps and the sentence, for the
viewer and for later study. Written by `afforddex plan --save` and by every demo run."""

from __future__ import annotations

import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from afforddex_core import input_limits
from afforddex_core.input_limits import check_size


class PlanFileError(ValueError):
    pass


@dataclass(frozen=True)
class PlanView:
    points: np.ndarray  # (N, 3) world frame
    affordance: np.ndarray  # (N,) in [0, 1]
    rotations: np.ndarray  # (G, 3, 3) hand root frames, best first
    translations: np.ndarray  # (G, 3)
    joints: np.ndarray  # (G, J) in the hand model's joint order
    scores: np.ndarray  # (G,)
    sentence: str = ""
    hand_points: tuple[np.ndarray, ...] = ()  # live views: each grasp as points only (no pose to draw a mesh)

    def __post_init__(self) -> None:
        n, g = len(self.points), len(self.rotations)
        if self.points.ndim != 2 or self.points.shape[1] != 3 or self.affordance.shape != (n,):
            raise PlanFileError(f"points must be (N, 3) with an affordance (N,), got {self.points.shape} and "
                                f"{self.affordance.shape}")
        if self.hand_points:
            return
        if self.rotations.shape != (g, 3, 3) or self.translations.shape != (g, 3) or len(self.joints) != g \
                or self.scores.shape != (g,):
            raise PlanFileError("rotations (G, 3, 3), translations (G, 3), joints (G, J) and scores (G,) must agree")
        for name in ("points", "affordance", "rotations", "translations", "joints"):
            if not np.all(np.isfinite(getattr(self, name))):
                raise PlanFileError(f"{name} contain NaN or inf")


def plan_from_hands(points: np.ndarray, affordance: np.ndarray, hands: list[tuple[np.ndarray, np.ndarray, np.ndarray]],
                    scores: list[float], sentence: str = "") -> PlanView:
    """A PlanView of ranked grasps given as (rotation, translation, joints), best first."""
    return PlanView(points, affordance, np.stack([h[0] for h in hands]), np.stack([h[1] for h in hands]),
                    np.stack([h[2] for h in hands]), np.asarray(scores, dtype=float), sentence)


def live_view(points: np.ndarray, affordance: np.ndarray, hand_points: list[np.ndarray], sentence: str = "") -> PlanView:
    """A view of what the topics carry: the affordance cloud and each grasp's marker points."""
    g = len(hand_points)
    return PlanView(points, affordance, np.zeros((g, 3, 3)), np.zeros((g, 3)), np.zeros((g, 0)),
                    -np.arange(g, dtype=float), sentence, tuple(hand_points))


def save_plan(path: str | Path, plan: PlanView) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(path, points=plan.points.astype(np.float32), affordance=plan.affordance.astype(np.float32),
                        rotations=plan.rotations, translations=plan.translations, joints=plan.joints,
                        scores=plan.scores, sentence=np.array(plan.sentence))
    return path


def load_plan(path: str | Path) -> PlanView:
    path = Path(path)
    if not path.is_file():
        raise PlanFileError(f"{path} is not a file")
    check_size(path, input_limits.MAX_PLAN_BYTES, "plan file", PlanFileError)
    try:
        archive = np.load(path, allow_pickle=False)
        if not isinstance(archive, np.lib.npyio.NpzFile):
            raise PlanFileError(f"{path} is not a plan file: it holds one array, where a plan is an .npz archive")
        with archive as z:
            return PlanView(z["points"], z["affordance"], z["rotations"], z["translations"], z["joints"],
                            z["scores"], str(z["sentence"]))
    except (OSError, EOFError, KeyError, ValueError, zipfile.BadZipFile) as err:
        if isinstance(err, PlanFileError):
            raise
        raise PlanFileError(f"{path} is not a plan file: {err}") from err
