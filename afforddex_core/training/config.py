"""What a training run is: the model, the data, the schedule. Defaults are the paper's schedule
(Adam 2e-4 -> 2e-5 cosine, weight decay 5e-6; AFM batch 16, GFM batch 64) with epochs sized so that a
shipped model trains in about an hour on two CPU cores; `--epochs` sets a longer GPU schedule."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path

MODELS = ("afm", "gfm", "evaluator", "support")
TARGETS = ("affordance", "contact", "part")  # the per-point map AFM learns and GFM is conditioned on
OBJECTIVES = ("flow", "ddpm")  # GFM: flow matching (ours) or the DDPM baseline on the same network


@dataclass(frozen=True)
class TrainConfig:
    model: str  # afm | gfm | evaluator | support (the support segmenter, affordance/support.py)
    data: str  # a rebuilt scene directory (index.json + scenes/)
    out: str  # run directory: checkpoints, metrics.csv, card.md
    split: str = "open_set_a"
    epochs: int = 4
    batch: int = 16
    lr: float = 2e-4
    lr_min: float = 2e-5
    weight_decay: float = 5e-6
    points: int = 1024  # AFM: scene points per sample; GFM: object points
    use_affordance: bool = True  # GFM only: False = the language-only ablation
    # the intermediate representation (the paper's ablation): the group's affordance (ours), one grasp's
    # contact map, or the named part's mask
    target: str = "affordance"
    objective: str = "flow"  # GFM only
    penetration_loss: float = 0.0  # GFM only: weight of a training penetration loss (the ablation; 0 = none)
    normals: bool = False  # AFM only: the cloud's normals as PointNet++ point features
    estimated_normals: bool = False  # AFM with normals: trained on normals estimated from each cloud, as predicted
    mask_category: bool = False  # AFM only: sentences with the category named "the object"
    crop_fixtures: bool = False  # AFM only: trained on the points the known-fixture gate keeps (fixture_crop.py)
    fixture_flags: bool = False  # AFM with normals: the known-fixture gate's flag as a point feature (AFMConfig)
    augment: bool = False  # AFM only: training clouds turned and stretched at random (shape_augment.py)
    dropout: float = 0.0  # AFM only: dropout on its scene features and in its Perceiver while training (AFMConfig)
    keep_epochs: bool = False  # also keep every epoch's inference weights as epoch_N.pt (to choose an epoch later)
    # support only: a directory of the segmenter's extra scenes (`afforddex data support-scenes`); the swapped scenes of
    # the run's training objects and any shelf-alone scenes join its training set
    support_scenes: str = ""
    average_last: float = 0.0  # ship the mean of the weights over this last fraction of the steps (0 = the last step's)
    hand: str = "leap_right"
    seed: int = 0
    workers: int = 0
    limit: int = 0  # use at most this many training items (0 = all): quick runs and tests
    val_items: int = 256  # validation items evaluated each epoch
    device: str = "auto"  # auto | cpu | cuda[:k]

    def __post_init__(self) -> None:
        if self.model not in MODELS:
            raise ValueError(f"model must be one of {MODELS}, got {self.model!r}")
        for name in ("epochs", "batch", "points"):
            if getattr(self, name) < 1:
                raise ValueError(f"{name} must be >= 1, got {getattr(self, name)}")
        if self.target not in TARGETS:
            raise ValueError(f"target must be one of {TARGETS}, got {self.target!r}")
        if self.objective not in OBJECTIVES:
            raise ValueError(f"objective must be one of {OBJECTIVES}, got {self.objective!r}")
        if self.model != "gfm" and (self.objective != "flow" or self.penetration_loss or not self.use_affordance):
            raise ValueError("objective, penetration_loss and use_affordance are GFM options")
        if self.model != "afm" and (self.normals or self.mask_category or self.augment or self.estimated_normals
                                    or self.dropout or self.crop_fixtures or self.fixture_flags):
            raise ValueError("normals, estimated_normals, mask_category, augment, dropout, crop_fixtures and "
                             "fixture_flags are AFM options")
        if not 0.0 <= self.dropout < 1.0:
            raise ValueError(f"dropout must lie in [0, 1), got {self.dropout}")
        for name in ("estimated_normals", "fixture_flags"):
            if getattr(self, name) and not self.normals:
                raise ValueError(f"{name} is an option of an AFM with normals (normals=True, --normals)")
        if self.fixture_flags and self.crop_fixtures:
            raise ValueError("fixture_flags and crop_fixtures do not go together: a cropped cloud has no fixture to flag")
        if self.support_scenes and self.model != "support":
            raise ValueError("support_scenes is an option of the support segmenter (`afforddex train support`)")
        if self.support_scenes and not Path(self.support_scenes, "index.json").is_file():
            raise FileNotFoundError(f"{self.support_scenes} has no index.json: make the support scenes first "
                                    "(`afforddex data support-scenes`)")
        if self.model in ("evaluator", "support") and self.target != "affordance":
            raise ValueError("target is an AFM and GFM option")
        if not 0.0 <= self.average_last <= 1.0:
            raise ValueError(f"average_last must lie in [0, 1] (a fraction of the steps), got {self.average_last}")
        if not self.penetration_loss >= 0:
            raise ValueError(f"penetration_loss must be >= 0, got {self.penetration_loss}")
        if not (self.lr > 0 and 0 <= self.lr_min <= self.lr):
            raise ValueError("need lr > 0 and 0 <= lr_min <= lr")
        if not Path(self.data, "index.json").is_file():
            raise FileNotFoundError(f"{self.data} has no index.json: build and rebuild a dataset first "
                                    "(`afforddex data build`, `afforddex data rebuild`)")

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


def defaults_for(model: str) -> dict:
    """The per-model defaults that differ from TrainConfig's: the shipped models' schedules (learning rates, when
    given, replace the paper's 2e-4 -> 2e-5)."""
    return {"afm": {"batch": 16, "points": 1024, "epochs": 5},
            "gfm": {"batch": 64, "points": 512, "epochs": 8},
            "evaluator": {"batch": 64, "points": 512, "epochs": 10},
            "support": {"batch": 16, "points": 1024, "epochs": 20, "lr": 1e-3, "lr_min": 1e-4}}[model]
