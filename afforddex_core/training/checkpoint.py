"""Checkpoints: weights, optimiser and schedule state, the run's config, the data hash, the metrics.

`last.pt` is written atomically after every epoch (a run resumes from it); `model.pt` holds only what
inference needs (weights, model config, train config, data hash, final metrics) and is what ships.
"""

from __future__ import annotations

import os
import pickle
from pathlib import Path

import torch

from afforddex_core import input_limits
from afforddex_core.input_limits import check_size

FORMAT = 1


def save_atomic(obj: dict, path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(path.suffix + ".tmp")
    torch.save(obj, tmp)
    os.replace(tmp, path)


def load(path: Path) -> dict:
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"no checkpoint at {path}")
    check_size(path, input_limits.MAX_CHECKPOINT_BYTES, "checkpoint")  # InputTooLarge is a ValueError
    try:  # tensors and plain containers only: a checkpoint from elsewhere cannot run code when loaded
        ckpt = torch.load(path, map_location="cpu", weights_only=True)
    except pickle.UnpicklingError as err:
        raise ValueError(f"{path} is not an AffordDex checkpoint: it holds more than tensors and plain values "
                         f"({str(err).splitlines()[0]})") from err
    except (RuntimeError, EOFError) as err:
        raise ValueError(f"{path} is not a readable checkpoint: {err}") from err
    if not isinstance(ckpt, dict) or ckpt.get("format") != FORMAT or "model" not in ckpt:
        raise ValueError(f"{path} is not an AffordDex checkpoint (format {FORMAT})")
    return ckpt


def inference_state(ckpt: dict) -> dict:
    """What model.pt keeps: weights in half precision (they load back as float32)."""
    weights = {k: (v.half() if v.is_floating_point() else v) for k, v in ckpt["model"].items()}
    keep = ("kind", "model_config", "train_config", "data_hash", "support_scenes_hash", "metrics", "epoch", "seconds",
            "sentence_encoder", "members", "calibration", "support", "fixtures")
    return {"format": FORMAT, "model": weights, **{k: ckpt[k] for k in keep if k in ckpt}}
