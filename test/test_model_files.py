"""Loading checkpoints: the shipped AFM loads; a config with settings this code does not know is a clear error."""

from __future__ import annotations

import pytest
import torch

from afforddex_core.model_files import load_model, shipped_dir


def test_a_checkpoint_of_another_version_is_refused_by_name(tmp_path):
    source = shipped_dir() / "afm.pt"
    model, _ = load_model(source)
    assert model.cfg.normals
    ck = torch.load(source, map_location="cpu", weights_only=False)
    ck["model_config"]["subset_turn_deg"] = 0.0  # a setting of a version this code is not
    torch.save(ck, tmp_path / "afm.pt")
    with pytest.raises(ValueError, match=r"does not know \(subset_turn_deg\).*another version"):
        load_model(tmp_path / "afm.pt")
