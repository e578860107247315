"""Local shape features: a rod reads as a line, a sheet as a plane, a blob as round; and an AFM trained with
them takes them from the cloud at inference."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from afforddex_core.affordance.afm import AffordanceFlow, AFMConfig
from afforddex_core.geometry.local_shape import SHAPE_FEATURES, local_shape

RNG = np.random.default_rng(0)


def _rod(n: int = 4000) -> np.ndarray:  # a 3 mm thick, 20 cm long rod
    angle, z = RNG.uniform(0, 2 * np.pi, n), RNG.uniform(0, 0.2, n)
    return np.stack([0.003 * np.cos(angle), 0.003 * np.sin(angle), z], axis=1)


def _sheet(n: int = 4000) -> np.ndarray:  # a flat 20 cm square
    return np.concatenate([RNG.uniform(0, 0.2, (n, 2)), np.zeros((n, 1))], axis=1)


def _blob(n: int = 4000) -> np.ndarray:  # a 2 cm ball, filled
    p = RNG.normal(size=(n, 3))
    return 0.02 * p / np.linalg.norm(p, axis=1, keepdims=True) * RNG.uniform(0, 1, (n, 1)) ** (1 / 3)


@pytest.mark.parametrize(("cloud", "column"), [(_rod, 0), (_sheet, 1), (_blob, 2)])
def test_each_shape_reads_as_its_kind_at_the_coarse_radius(cloud, column):
    feats = local_shape(cloud())
    assert feats.shape == (4000, SHAPE_FEATURES) and feats.dtype == np.float32
    assert np.allclose(feats[:, :3].sum(axis=1), 1.0, atol=1e-4) and np.allclose(feats[:, 3:].sum(axis=1), 1.0, atol=1e-4)
    coarse = np.median(feats[:, 3:], axis=0)
    assert coarse.argmax() == column and coarse[column] > 0.35, coarse


def test_isolated_points_and_bad_input():
    feats = local_shape(np.array([[0.0, 0, 0], [1.0, 0, 0], [0, 1.0, 0]]))
    assert np.allclose(feats, np.tile([0.0, 0.0, 1.0], (3, 2)))
    assert local_shape(np.zeros((0, 3))).shape == (0, SHAPE_FEATURES)
    with pytest.raises(ValueError, match=r"\(N, 3\)"):
        local_shape(np.zeros((5, 2)))


def test_a_shape_afm_takes_normals_and_shape_from_the_cloud():
    afm = AffordanceFlow(AFMConfig(dim=32, normals=True, shape_features=True))
    points = torch.from_numpy(_sheet(600).astype(np.float32))[None]
    feats = afm.cloud_normals(points)
    assert feats.shape == (1, 600, 3 + SHAPE_FEATURES)
    text, direction = torch.zeros(1, 384), torch.zeros(1, 6)
    assert afm.predict(points, text, direction, steps=2, normals=feats).shape == (1, 600)
    with pytest.raises(ValueError, match="local shape"):
        afm.predict(points, text, direction, steps=2, normals=feats[..., :3])
    with pytest.raises(ValueError, match="go with normals"):
        AffordanceFlow(AFMConfig(shape_features=True))
