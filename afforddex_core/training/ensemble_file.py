"""Write an AFM ensemble checkpoint from AFMs trained alike (`afforddex ensemble-afm`).

The file is an AFM checkpoint (kind "afm", the members' shared model config, the first member's train
config and data hash, as the planner reads them) whose weights are the AFMEnsemble's (`members.<i>.`
prefixes) and whose `members` list keeps each member's own train config, data hash, metrics and training
time. Members must share the model config, the split, the sentence encoder and the data hash.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from afforddex_core.training import checkpoint

SHARED = ("model_config", "sentence_encoder", "data_hash")


def ensemble_state(members: Sequence[dict]) -> dict:
    """The ensemble checkpoint of loaded AFM model.pt dicts."""
    if len(members) < 2:
        raise ValueError("an ensemble needs at least two AFMs")
    first = members[0]
    for i, ck in enumerate(members):
        if ck.get("kind") != "afm" or "members" in ck:
            raise ValueError(f"member {i} is not a single AFM checkpoint (kind {ck.get('kind')!r})")
        for key in SHARED:
            if ck.get(key) != first.get(key):
                raise ValueError(f"member {i} differs from member 0 in its {key.replace('_', ' ')}: AFMs of an "
                                 "ensemble must be trained alike on the same data")
        if ck["train_config"]["split"] != first["train_config"]["split"]:
            raise ValueError(f"member {i} was trained on split {ck['train_config']['split']!r}, member 0 on "
                             f"{first['train_config']['split']!r}")
    weights = {f"members.{i}.{k}": v for i, ck in enumerate(members) for k, v in ck["model"].items()}
    keep = ("train_config", "data_hash", "metrics", "epoch", "seconds")
    return {"format": checkpoint.FORMAT, "kind": "afm", "model": weights, "model_config": first["model_config"],
            "train_config": first["train_config"], "data_hash": first["data_hash"],
            "sentence_encoder": first.get("sentence_encoder", "minilm"),
            "seconds": sum(float(ck.get("seconds", 0.0)) for ck in members),
            "members": [{k: ck[k] for k in keep if k in ck} for ck in members]}


def write_ensemble(paths: Sequence[Path], out: Path) -> dict:
    """Load the member AFMs at `paths`, write their ensemble to `out` (atomically) and return it."""
    state = ensemble_state([checkpoint.inference_state(checkpoint.load(Path(p))) for p in paths])
    checkpoint.save_atomic(state, Path(out))
    return state
