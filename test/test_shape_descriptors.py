"""Local shape descriptors (linearity, planarity, scattering) and an AFM that reads them."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from afforddex_core.affordance.afm import AffordanceFlow, AFMConfig
from afforddex_core.geometry.shape_descriptors import DESCRIPTOR_FEATURES, shape_descriptors
from afforddex_core.nn.pointnet2 import PointNet2Config, SAScale

RNG = np.random.default_rng(0)


def _rotation(seed: int) -> np.ndarray:
    q, _ = np.linalg.qr(np.random.default_rng(seed).normal(size=(3, 3)))
    return q * np.sign(np.linalg.det(q))


def test_a_line_a_plane_and_a_blob_are_told_apart():
    line = np.c_[np.linspace(0, 0.1, 200), np.zeros(200), np.zeros(200)] + RNG.normal(0, 1e-4, (200, 3))
    grid = np.stack(np.meshgrid(np.arange(40), np.arange(40)), -1).reshape(-1, 2) * 0.0025  # 2.5 mm spacing
    plane = np.c_[grid, np.zeros(len(grid))]
    blob = RNG.normal(0, 0.01, (2000, 3))
    for cloud, feature in ((line, 0), (plane, 1), (blob, 2)):
        f = shape_descriptors(cloud)
        assert f.shape == (len(cloud), DESCRIPTOR_FEATURES) and f.dtype == np.float32
        assert np.allclose(f.reshape(len(cloud), 2, 3).sum(-1), 1.0, atol=1e-5)  # the three sum to one
        assert (np.median(f[:, [feature, feature + 3]], axis=0) > 0.5).all(), f.mean(0)
    # a plane's interior points are plane-like at both scales, not line-like (a lattice's ties at the ball's
    # edge leave a little linearity)
    inner = np.all((grid > 0.025) & (grid < 0.0725), axis=1)
    linearity = shape_descriptors(plane)[inner][:, [0, 3]]
    assert linearity.max() < 0.2 and np.median(linearity) < 0.05


def test_descriptors_do_not_change_when_the_cloud_is_turned_and_moved():
    cloud = RNG.normal(0, 0.02, (1500, 3)) * [1.0, 0.3, 0.1]
    moved = cloud @ _rotation(3).T + [0.4, -0.2, 0.7]
    assert np.allclose(shape_descriptors(cloud), shape_descriptors(moved), atol=1e-4)


def test_bad_clouds_are_refused_and_coincident_points_give_zeros():
    with pytest.raises(ValueError, match=r"\(N, 3\)"):
        shape_descriptors(np.zeros((5, 2)))
    with pytest.raises(ValueError, match="at least 2"):
        shape_descriptors(np.zeros((1, 3)))
    with pytest.raises(ValueError, match="finite"):
        shape_descriptors(np.array([[0.0, 0.0, np.nan], [0.0, 0.0, 0.0]]))
    with pytest.raises(ValueError, match="radii"):
        shape_descriptors(np.zeros((5, 3)), radii=(0.0,))
    assert not shape_descriptors(np.zeros((10, 3))).any()


def _small_afm(**kw) -> AffordanceFlow:
    torch.manual_seed(0)
    pn = PointNet2Config(centres=(64, 16), scales=((SAScale(0.02, 8, (16, 16)),), (SAScale(0.05, 8, (32, 32)),)),
                         out_features=32)
    return AffordanceFlow(AFMConfig(dim=32, latents=2, depth=1, heads=2, text_dim=8, steps=2, subset_points=128,
                                    subsets=2, pointnet=pn, **kw))


def test_an_afm_with_shape_features_reads_them_after_the_normals():
    afm = _small_afm(normals=True, shape_features=True).eval()
    assert afm.cfg.point_features == 3 + DESCRIPTOR_FEATURES
    cloud = torch.from_numpy(RNG.normal(0, 0.03, (1, 300, 3)).astype(np.float32))
    feats = afm.cloud_normals(cloud)
    assert feats.shape == (1, 300, 3 + DESCRIPTOR_FEATURES)
    assert torch.allclose(feats[0, :, 3:], torch.from_numpy(shape_descriptors(cloud[0].numpy())))
    text, direction = torch.randn(1, 8), torch.zeros(1, 6)
    out = afm.predict(cloud, text, direction, generator=torch.Generator().manual_seed(0), normals=feats)
    assert out.shape == (1, 300) and torch.isfinite(out).all()
    with pytest.raises(ValueError, match="9 point features"):
        afm.predict(cloud, text, direction, normals=feats[..., :3])
    only = _small_afm(shape_features=True)
    assert only.cfg.point_features == DESCRIPTOR_FEATURES and only.cloud_normals(cloud).shape[-1] == DESCRIPTOR_FEATURES
    assert _small_afm().cloud_normals(cloud) is None
