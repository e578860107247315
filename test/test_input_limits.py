"""Files users hand us are size-checked before parsing (bags, meshes, cloud files, checkpoints, plan files),
and a checkpoint that would run code when loaded is refused."""

from __future__ import annotations

import pickle

import numpy as np
import pytest
import torch
import trimesh

from afforddex_core import input_limits
from afforddex_core.data.objects.instance import ObjectError
from afforddex_core.data.objects.user_mesh import load_user_object
from afforddex_core.input_limits import InputTooLarge, check_size
from afforddex_core.perception.bags import BagError, open_bag
from afforddex_core.perception.cloud_files import read_cloud
from afforddex_core.perception.demo_bag import make_demo_bag
from afforddex_core.training import checkpoint


def test_check_size_counts_files_and_folders(tmp_path):
    (tmp_path / "d").mkdir()
    (tmp_path / "d" / "a").write_bytes(b"x" * 600)
    (tmp_path / "d" / "b").write_bytes(b"x" * 600)
    assert check_size(tmp_path / "d", 2000, "bag") == 1200
    with pytest.raises(InputTooLarge, match="may be at most"):
        check_size(tmp_path / "d", 1000, "bag")


def test_a_bag_over_the_limit_is_refused(tmp_path, monkeypatch):
    bag = make_demo_bag(tmp_path / "bag", views=2)
    open_bag(bag).close()
    monkeypatch.setattr(input_limits, "MAX_BAG_BYTES", 1000)
    with pytest.raises(BagError, match="a bag may be at most"):
        open_bag(bag)


def test_a_cloud_file_over_the_limit_is_refused(tmp_path, monkeypatch):
    path = tmp_path / "c.npy"
    np.save(path, np.zeros((1000, 3), np.float32))
    assert read_cloud(path).shape == (1000, 3)
    monkeypatch.setattr(input_limits, "MAX_CLOUD_FILE_BYTES", 100)
    with pytest.raises(InputTooLarge, match="cloud file"):
        read_cloud(path)


def test_a_pickled_cloud_is_not_loaded(tmp_path):
    path = tmp_path / "c.npy"
    np.save(path, np.array([{"x": 1}], dtype=object), allow_pickle=True)
    with pytest.raises(ValueError, match="pickle"):
        read_cloud(path)


def test_a_cloud_file_that_does_not_read_is_refused_with_its_name(tmp_path):
    text = tmp_path / "notes.npy"
    text.write_text("not an array")
    with pytest.raises(ValueError, match="notes.npy: not a readable NumPy .npy file"):
        read_cloud(text)
    (tmp_path / "cut.npz").write_bytes(b"PK\x03\x04 cut short")
    with pytest.raises(ValueError, match="cut.npz: not a readable NumPy .npz file"):
        read_cloud(tmp_path / "cut.npz")
    np.save(tmp_path / "words.npy", np.array([["a", "b", "c"]]))
    with pytest.raises(ValueError, match="real numbers"):
        read_cloud(tmp_path / "words.npy")
    (tmp_path / "empty.ply").write_text("ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\n"
                                        "property float y\nproperty float z\nend_header\n")
    with pytest.raises(ValueError, match="read no points"):
        read_cloud(tmp_path / "empty.ply")


def test_meshes_over_the_limits_are_refused(tmp_path, monkeypatch):
    mesh = trimesh.creation.icosphere(subdivisions=3)
    mesh.export(tmp_path / "ball.obj")
    (tmp_path / "ball.json").write_text('{"parts": ["body"], "face_parts": [0]}')
    monkeypatch.setattr(input_limits, "MAX_MESH_FACES", 100)
    with pytest.raises(ObjectError, match="faces; at most 100"):
        load_user_object(tmp_path / "ball.obj")
    monkeypatch.setattr(input_limits, "MAX_MESH_BYTES", 100)
    with pytest.raises(ObjectError, match="a mesh may be at most"):
        load_user_object(tmp_path / "ball.obj")


class _Payload:
    def __reduce__(self):
        return (print, ("this would run at load time",))


def test_a_checkpoint_holding_code_is_refused(tmp_path):
    path = tmp_path / "evil.pt"
    torch.save({"format": checkpoint.FORMAT, "model": {}, "payload": _Payload()}, path)
    with pytest.raises(ValueError, match="more than tensors and plain values"):
        checkpoint.load(path)
    path.write_bytes(pickle.dumps([1, 2, 3])[:5])
    with pytest.raises(ValueError, match="checkpoint"):
        checkpoint.load(path)
