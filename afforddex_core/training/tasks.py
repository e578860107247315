"""The model-specific half of training: build the model, the loss of a batch, the validation metrics."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import torch
from torch import nn

from afforddex_core.affordance.afm import AffordanceFlow, AFMConfig
from afforddex_core.affordance.metrics import point_iou
from afforddex_core.affordance.support import SupportConfig, SupportSegmenter
from afforddex_core.eval.evaluator import EvaluatorConfig, GraspEvaluator, hand_object_cloud
from afforddex_core.grasp.encoding import GraspCoder
from afforddex_core.grasp.gfm import GFMConfig, GraspFlow
from afforddex_core.grasp.losses import gfm_losses, penetration_loss
from afforddex_core.hand.config import load_hand_config
from afforddex_core.hand.model import HandModel
from afforddex_core.nn import diffusion
from afforddex_core.nn.flow import interpolate, one_step_estimate, sample_times
from afforddex_core.training.config import TrainConfig
from afforddex_core.training.data import AffordanceItems, EvaluatorItems, GraspItems, SupportItems, _Scenes
from afforddex_core.training.samplers import CategoryBatchSampler
from afforddex_core.training.sentences import SentenceTable
from afforddex_core.training.shape_augment import ShapeAugment

LOSS_HAND_POINTS = 256  # hand surface samples for the chamfer loss
EVALUATOR_CATEGORIES = 8  # categories in each evaluator batch (supplement B.1)


class Task:
    model: nn.Module

    def __init__(self, cfg: TrainConfig, sentences: SentenceTable) -> None:
        self.cfg, self.sentences = cfg, sentences

    def loss(self, batch: dict, model: nn.Module, generator: torch.Generator) -> dict[str, torch.Tensor]:
        raise NotImplementedError

    @torch.no_grad()
    def validate(self, batch: dict, generator: torch.Generator) -> dict[str, float]:
        raise NotImplementedError

    def model_config(self) -> dict:
        return self.model.cfg.to_dict()

    def subset_indices(self, available: int, count: int) -> list[int]:
        """The items a run limited to `count` uses: the first."""
        return list(range(min(count, available)))

    def validation_indices(self, available: int, count: int) -> list[int]:
        """The validation items evaluated each epoch: `count` spread evenly over all of them, so over all the
        validation objects (the first `count` would be a few scenes' items)."""
        return sorted({int(round(i)) for i in np.linspace(0, available - 1, min(count, available))})

    def _text(self, batch: dict, device: torch.device) -> torch.Tensor:
        return self.sentences(batch["text"]).to(device)


class AFMTask(Task):
    def __init__(self, cfg: TrainConfig, sentences: SentenceTable) -> None:
        super().__init__(cfg, sentences)
        self.model = AffordanceFlow(AFMConfig(text_dim=sentences.features.shape[1], normals=cfg.normals,
                                                    mask_category=cfg.mask_category, dropout=cfg.dropout,
                                                    crop_fixtures=cfg.crop_fixtures,
                                                    fixture_flags=cfg.fixture_flags))

    def loss(self, batch, model, generator):
        dev = next(model.parameters()).device
        loss = model.loss(batch["points"].to(dev), batch["affordance"].to(dev), self._text(batch, dev),
                          batch["direction"].to(dev), generator, batch["normals"].to(dev))
        return {"total": loss}

    def validate(self, batch, generator):
        dev = next(self.model.parameters()).device
        gt = batch["affordance"].to(dev)
        loss = self.model.loss(batch["points"].to(dev), gt, self._text(batch, dev), batch["direction"].to(dev),
                               generator, batch["normals"].to(dev))
        pred = self.model.sample(batch["points"].to(dev), self._text(batch, dev), batch["direction"].to(dev),
                                 generator=generator, normals=batch["normals"].to(dev))
        return {"loss": float(loss), "point_iou": float(point_iou(pred, gt).mean())}


class GFMTask(Task):
    def __init__(self, cfg: TrainConfig, sentences: SentenceTable) -> None:
        super().__init__(cfg, sentences)
        self.model = GraspFlow(GFMConfig(text_dim=sentences.features.shape[1], use_affordance=cfg.use_affordance,
                                         objective=cfg.objective))
        hand_cfg = load_hand_config(cfg.hand)
        self.hand = HandModel(dataclasses.replace(hand_cfg, surface_points=LOSS_HAND_POINTS))
        self.coder = GraspCoder(self.hand.lower, self.hand.upper)

    def to(self, device: torch.device) -> None:
        self.hand = HandModel(self.hand.config, device=device)
        self.coder = GraspCoder(self.hand.lower, self.hand.upper)

    def _terms(self, batch, model, generator):
        dev = next(model.parameters()).device
        origin, context = model.context(batch["points"].to(dev), batch["affordance"].to(dev),
                                        self._text(batch, dev), batch["direction"].to(dev))
        x1 = self.coder.encode(batch["rotation"].to(dev), batch["translation"].to(dev), batch["joints"].to(dev),
                               origin)
        x0 = torch.randn(x1.shape, generator=generator, device=dev)
        if self.cfg.objective == "ddpm":  # the network estimates the clean grasp from a noise level
            k = diffusion.sample_levels(x1.shape[0], model.cfg.levels, dev, generator)
            estimate = model.velocity(context, diffusion.add_noise(x1, k, x0, model.cfg.levels),
                                      diffusion.level_time(k, model.cfg.levels))
        else:
            t = sample_times(x1.shape[0], dev, generator)
            x_t = interpolate(x0, x1, t)
            estimate = one_step_estimate(x_t, t, model.velocity(context, x_t, t))
        terms = gfm_losses(self.hand, self.coder, estimate, x1, origin)
        if self.cfg.penetration_loss:  # the ablation: penetration learnt instead of optimised away
            terms["pen"] = penetration_loss(self.hand, self.coder, estimate, origin, batch["points"].to(dev))
            terms["total"] = terms["total"] + self.cfg.penetration_loss * terms["pen"]
        return terms

    def loss(self, batch, model, generator):
        return self._terms(batch, model, generator)

    def validate(self, batch, generator):
        return {k: float(v) for k, v in self._terms(batch, self.model, generator).items()}


class EvaluatorTask(Task):
    """The contrastive evaluator on dataset grasps: hand-object clouds against their sentences."""

    def __init__(self, cfg: TrainConfig, sentences: SentenceTable) -> None:
        super().__init__(cfg, sentences)
        self.model = GraspEvaluator(EvaluatorConfig(text_dim=sentences.features.shape[1], object_points=cfg.points))
        hand_cfg = load_hand_config(cfg.hand)
        self.hand = HandModel(dataclasses.replace(hand_cfg, surface_points=self.model.cfg.hand_surface_points))

    def to(self, device: torch.device) -> None:
        self.hand = HandModel(self.hand.config, device=device)

    def batch_sampler(self, item_categories: list[str]) -> CategoryBatchSampler:
        # the supplement's 8 categories a batch, or all of a smaller dataset's
        categories = min(EVALUATOR_CATEGORIES, len(set(item_categories)))
        return CategoryBatchSampler(item_categories, self.cfg.batch, categories, self.cfg.seed)

    def subset_indices(self, available: int, count: int) -> list[int]:
        """Spread over all objects, so that a batch holds several categories to tell apart."""
        return self.validation_indices(available, count)

    def _terms(self, batch, model):
        dev = next(model.parameters()).device
        with torch.no_grad():
            pose = self.hand.forward(batch["rotation"].to(dev), batch["translation"].to(dev), batch["joints"].to(dev))
            points, flag = hand_object_cloud(self.hand, pose, batch["points"].to(dev), model.cfg.hand_points)
        keys = np.asarray(batch["match"])
        match = torch.from_numpy(keys[:, None] == keys[None, :]).to(dev)
        return model.loss(points, flag, self._text(batch, dev), match)

    def loss(self, batch, model, generator):
        return {"total": self._terms(batch, model)[0]}

    def validate(self, batch, generator):
        loss, hit = self._terms(batch, self.model)
        return {"loss": float(loss), "batch_top1": float(hit.float().mean())}


class SupportTask(Task):
    """The support segmenter (affordance/support.py) on the scenes' object labels."""

    def __init__(self, cfg: TrainConfig, sentences: SentenceTable) -> None:
        super().__init__(cfg, sentences)
        self.model = SupportSegmenter(SupportConfig(subset_points=cfg.points))

    def loss(self, batch, model, generator):
        dev = next(model.parameters()).device
        return {"total": model.loss(batch["points"].to(dev), batch["normals"].to(dev), batch["support"].to(dev))}

    def validate(self, batch, generator):
        dev = next(self.model.parameters()).device
        truth = batch["support"].to(dev)
        logits = self.model.logits(batch["points"].to(dev), batch["normals"].to(dev))
        seen = logits > 0
        accuracy = (seen == (truth > 0.5)).float().mean()
        return {"loss": float(nn.functional.binary_cross_entropy_with_logits(logits, truth)),
                "accuracy": float(accuracy), "support_iou": float(point_iou(seen.float(), truth).mean())}


def make_datasets(cfg: TrainConfig, train: set[str], val: set[str]) -> tuple[_Scenes, _Scenes]:
    """(training items, validation items, fixed subsets)."""
    kind = {"afm": AffordanceItems, "gfm": GraspItems, "evaluator": EvaluatorItems, "support": SupportItems}[cfg.model]
    augment = {"augment": ShapeAugment()} if cfg.augment else {}  # AFM only (TrainConfig checks)
    normals = {"estimated_normals": True} if cfg.estimated_normals else {}  # AFM only, both sets alike
    normals |= {"crop_fixtures": True} if cfg.crop_fixtures else {}  # AFM only, both sets alike
    normals |= {"fixture_flags": True} if cfg.fixture_flags else {}  # AFM only, both sets alike
    extra = {"support_scenes": Path(cfg.support_scenes)} if cfg.support_scenes else {}  # support only, training
    return (kind(Path(cfg.data), train, cfg.points, cfg.seed, target=cfg.target, masked=cfg.mask_category,
                 **augment, **normals, **extra),
            kind(Path(cfg.data), val, cfg.points, cfg.seed + 1, fixed=True, target=cfg.target,
                 masked=cfg.mask_category, **normals))


def make_task(cfg: TrainConfig, sentences: SentenceTable) -> Task:
    return {"afm": AFMTask, "gfm": GFMTask, "evaluator": EvaluatorTask, "support": SupportTask}[cfg.model](cfg, sentences)
