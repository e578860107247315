"""Trained models: load AFM (or AFM ensemble), GFM and evaluator checkpoints, and find the shipped ones.

The shipped checkpoints live in afforddex_core/checkpoints/<hand>_<split>/ (afm.pt, gfm.pt,
gfm_language_only.pt, evaluator.pt, each with a model card); a user's own come from `afforddex train`.
"""

from __future__ import annotations

import dataclasses
from importlib import resources
from pathlib import Path

import torch

from afforddex_core.affordance.afm import AffordanceFlow, AFMConfig
from afforddex_core.affordance.ensemble import AFMEnsemble
from afforddex_core.affordance.fixtures import FixtureConfig, FixtureGate
from afforddex_core.affordance.support import SupportConfig, SupportSegmenter
from afforddex_core.eval.evaluator import EvaluatorConfig, GraspEvaluator
from afforddex_core.grasp.gfm import GFMConfig, GraspFlow
from afforddex_core.nn.pointnet2 import PointNet2Config, SAScale
from afforddex_core.training import checkpoint

SHIPPED = "leap_right_open_set_a"


def shipped_dir(name: str = SHIPPED) -> Path:
    return Path(str(resources.files("afforddex_core").joinpath("checkpoints", name)))


def _pointnet(d: dict) -> PointNet2Config:
    scales = tuple(tuple(SAScale(s["radius"], s["samples"], tuple(s["widths"])) for s in level)
                   for level in d["scales"])
    return PointNet2Config(in_features=d["in_features"], centres=tuple(d["centres"]), scales=scales,
                           out_features=d["out_features"])


# each checkpoint kind's network and config class
_KINDS: dict[str, tuple[type[torch.nn.Module], type]] = {
    "afm": (AffordanceFlow, AFMConfig), "gfm": (GraspFlow, GFMConfig), "evaluator": (GraspEvaluator, EvaluatorConfig),
    "support": (SupportSegmenter, SupportConfig)}


def _check_settings(path: str | Path, kind: str, config: type, cfg: dict) -> None:
    """A clear error for a config with settings this code does not know (a checkpoint of another version)."""
    unknown = sorted(set(cfg) - {f.name for f in dataclasses.fields(config)})
    if unknown:
        raise ValueError(f"{path}: its {kind} config has settings this version does not know ({', '.join(unknown)}); "
                         "it was written by another version of AffordDex")


def load_model(path: str | Path, device: str | torch.device = "cpu", kind: str | None = None,
               role: str = "here") -> tuple[torch.nn.Module, dict]:
    """(model in eval mode, checkpoint metadata) of an AFM (or AFM ensemble; with its support segmenter when the
    file carries one), GFM, evaluator or support segmenter checkpoint (model.pt or last.pt). With `kind`, a
    checkpoint of another kind is refused (ValueError naming `role`, the use it was given for)."""
    ck = checkpoint.load(Path(path))
    if ck["kind"] not in _KINDS:
        raise ValueError(f"{path}: unknown model kind {ck['kind']!r}")
    if kind is not None and ck["kind"] != kind:
        raise ValueError(f"{role}: a checkpoint of kind {kind!r} is needed; {path} is of kind {ck['kind']!r}")
    model = _network(path, ck)
    if ck["kind"] == "afm" and "support" in ck:  # a support segmenter embedded by `calibrate-afm --support`
        model.support = _network(path, {**ck["support"], "kind": "support"})
    if ck["kind"] == "afm" and "fixtures" in ck:  # the known-fixture gate set by `calibrate-afm --fixtures`
        try:
            model.support = FixtureGate(FixtureConfig.from_dict(ck["fixtures"]))
        except ValueError as e:
            raise ValueError(f"{path}: {e}; it was written by another version of AffordDex") from e
    meta = {k: v for k, v in ck.items() if k not in ("model", "optimizer")}
    return model.to(device).eval(), meta


def _network(path: str | Path, ck: dict) -> torch.nn.Module:
    """The network of a checkpoint dict (kind, model_config, model weights)."""
    net, config = _KINDS[ck["kind"]]
    cfg = dict(ck["model_config"])
    _check_settings(path, ck["kind"], config, cfg)
    cfg["pointnet"] = _pointnet(cfg["pointnet"])
    model_cfg = config(**cfg)
    if ck["kind"] == "afm" and "members" in ck:  # an ensemble (ensemble_file.py): one config, n weight sets
        model: torch.nn.Module = AFMEnsemble([net(model_cfg) for _ in ck["members"]])
    else:
        model = net(model_cfg)
    model.load_state_dict({k: v.float() if v.is_floating_point() else v for k, v in ck["model"].items()})
    return model
