"""Shape augmentation of AFM training clouds: bounded turns and stretches, normals kept normal to the
surface, the object kept on its support, and only training items augmented."""

from __future__ import annotations

import numpy as np
import pytest

from afforddex_core.training.shape_augment import ShapeAugment


def _box_cloud(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Points on the top face (normal +z) and the +x face (normal +x) of a box standing on z = 0.1."""
    top = np.c_[rng.uniform(-0.03, 0.03, (200, 2)), np.full(200, 0.18)]
    side = np.c_[np.full(200, 0.03), rng.uniform(-0.03, 0.03, 200), rng.uniform(0.1, 0.18, 200)]
    normals = np.r_[np.tile([0.0, 0.0, 1.0], (200, 1)), np.tile([1.0, 0.0, 0.0], (200, 1))]
    return np.r_[top, side] + [0.4, -0.1, 0.0], normals


def test_turn_and_stretch_stay_within_bounds():
    aug = ShapeAugment(max_turn_deg=20.0, max_scale=1.2)
    rng = np.random.default_rng(0)
    for _ in range(200):
        m = aug.matrix(rng)
        singular = np.linalg.svd(m, compute_uv=False)
        assert singular.max() <= 1.2 + 1e-9 and singular.min() >= 1 / 1.2 - 1e-9
        assert np.allclose(m[2, :2], 0.0) and np.allclose(m[:2, 2], 0.0)  # z stays vertical
    turns = [ShapeAugment(max_turn_deg=20.0, max_scale=1.0).matrix(rng) for _ in range(200)]
    angles = np.degrees([np.arctan2(m[1, 0], m[0, 0]) for m in turns])
    assert np.abs(angles).max() <= 20.0 + 1e-9 and np.abs(angles).max() > 15.0


def test_normals_stay_normal_and_the_object_stays_on_its_support():
    rng = np.random.default_rng(1)
    points, normals = _box_cloud(rng)
    moved, turned = ShapeAugment()(points, normals, np.random.default_rng(2))
    assert moved.dtype == np.float32 and turned.dtype == np.float32
    assert np.allclose(np.linalg.norm(turned, axis=1), 1.0, atol=1e-5)
    assert moved[:, 2].min() == pytest.approx(points[:, 2].min(), abs=1e-6)  # the bottom stays on the table
    centre = lambda p: 0.5 * (p.min(0) + p.max(0))  # noqa: E731
    assert np.linalg.norm(centre(moved)[:2] - centre(points)[:2]) < 0.02
    # a tangent of each face, mapped like the points, stays perpendicular to the mapped normal
    side = slice(200, 400)
    tangent = moved[side][1:] - moved[side][:-1]
    assert np.abs(np.sum(tangent * turned[side][1:], axis=1)).max() < 1e-5
    assert not np.allclose(moved, points)


def test_no_augmentation_is_the_identity_and_bad_settings_are_refused():
    points, normals = _box_cloud(np.random.default_rng(3))
    moved, turned = ShapeAugment(max_turn_deg=0.0, max_scale=1.0)(points, normals, np.random.default_rng(4))
    assert np.allclose(moved, points, atol=1e-6) and np.allclose(turned, normals, atol=1e-6)
    with pytest.raises(ValueError, match="max_turn_deg"):
        ShapeAugment(max_turn_deg=90.0)
    with pytest.raises(ValueError, match="max_scale"):
        ShapeAugment(max_scale=0.9)
