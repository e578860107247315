"""Parametric objects: every category watertight, part-labelled as the semantic table says, sized like
the real thing, deterministic; the analytic signed distance agrees with the mesh."""

from __future__ import annotations

import numpy as np
import open3d as o3d
import pytest
import torch

from afforddex_core.data.objects import ObjectError, build_object, category_names, get_category, sample_object
from afforddex_core.data.objects.supports import support_pieces
from afforddex_core.data.semantics import semantic_table

CATEGORIES = category_names()


def test_at_least_24_categories_all_in_the_semantic_table():
    assert len(CATEGORIES) >= 24
    assert set(CATEGORIES) <= set(semantic_table())


@pytest.mark.parametrize("name", CATEGORIES)
def test_category_objects_are_watertight_labelled_and_real_sized(name):
    table = semantic_table()[name]
    for index in (0, 7):
        obj = sample_object(name, index, seed=3)
        lm = obj.labelled_mesh
        assert lm.mesh.is_watertight and lm.mesh.volume > 0
        assert set(obj.parts) == set(table.parts)
        assert set(np.unique(lm.face_part)) == set(range(len(obj.parts))), "every part has faces"
        extent = obj.bounds[1] - obj.bounds[0]
        assert 0.005 <= extent.min() and extent.max() <= 0.4, extent
        assert abs(obj.bounds[0, 2]) < 1e-6, "resting on z = 0"
        assert np.allclose((obj.bounds[0, :2] + obj.bounds[1, :2]) / 2, 0, atol=1e-6)


def test_instances_differ_and_repeat_with_the_seed():
    a, b, again = sample_object("mug", 0, 1), sample_object("mug", 1, 1), sample_object("mug", 0, 1)
    assert a.params != b.params
    assert a.params == again.params and a.pieces == again.pieces
    assert build_object("mug", 0, a.params).pieces == a.pieces, "an object rebuilds from its parameters"


@pytest.mark.parametrize("name", ["mug", "teapot", "scissors", "headphones"])
def test_signed_distance_agrees_with_the_mesh(name):
    obj = sample_object(name, 2, seed=0)
    mesh = obj.labelled_mesh.mesh
    pts, _, _ = obj.surface(500, seed=0)
    on_surface = obj.sdf(torch.tensor(pts)).abs()
    assert float(on_surface.max()) < 1.5e-3  # the tessellation's chord error
    lo, hi = obj.bounds
    q = np.random.default_rng(0).uniform(lo - 0.01, hi + 0.01, size=(2000, 3))
    d = obj.sdf(torch.tensor(q)).numpy()
    clear = np.abs(d) > 2e-3  # away from the surface the sign must match the mesh
    scene = o3d.t.geometry.RaycastingScene()
    scene.add_triangles(o3d.core.Tensor(np.asarray(mesh.vertices), dtype=o3d.core.float32),
                        o3d.core.Tensor(np.asarray(mesh.faces), dtype=o3d.core.uint32))
    inside = scene.compute_occupancy(o3d.core.Tensor(q[clear], dtype=o3d.core.float32)).numpy() > 0
    assert np.array_equal(d[clear] < 0, inside)


def test_parts_of_the_surface_sample():
    obj = sample_object("mug", 0, 0)
    pts, normals, part = obj.surface(1000, seed=0)
    handle = part == obj.parts.index("handle")
    assert 0.05 < handle.mean() < 0.6
    assert np.allclose(np.linalg.norm(normals, axis=1), 1, atol=1e-6)
    d_handle = obj.sdf(torch.tensor(pts[handle]), part="handle").abs()
    assert float(d_handle.max()) < 2e-3


def test_supports_hold_the_object_without_overlap():
    for name in ["knife", "pen", "headphones", "mug"]:
        obj = sample_object(name, 0, 0)
        pieces = support_pieces(obj)
        assert {p.part for p in pieces} <= {"table", "shelf"}
        pts, _, _ = obj.surface(800, seed=0)
        from afforddex_core.data.objects.pieces import pieces_sdf
        assert float(pieces_sdf(pieces, torch.tensor(pts)).min()) > -1e-3


def test_bad_input_is_named():
    with pytest.raises(ObjectError, match="unknown object category 'spaceship'.*known: apple"):
        get_category("spaceship")
    with pytest.raises(ObjectError, match="parameters .* missing"):
        build_object("mug", 0, {"r": 0.04})
    with pytest.raises(ObjectError, match="has no part 'lid'"):
        sample_object("mug", 0, 0).sdf(torch.zeros(1, 3), part="lid")


def test_the_default_release_is_the_core_group_and_the_extra_group_is_apart():
    core, extra = set(category_names("core")), set(category_names("extra"))
    assert len(core) == 32 and len(extra) >= 6 and not core & extra
    assert core | extra == set(CATEGORIES)
    from afforddex_core.data.builder.plan import preset

    assert set(preset("default").categories) == core and set(preset("extra").categories) == extra


def test_a_pen_holder_refuses_an_object_wider_than_its_hole():
    from afforddex_core.data.objects.supports import HOLDER_RADIUS, penholder_pieces

    assert len(penholder_pieces(0.008)) == 11
    with pytest.raises(ValueError, match="too wide for the holder"):
        penholder_pieces(HOLDER_RADIUS + 0.001)
