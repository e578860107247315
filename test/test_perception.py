"""Perception core: virtual cameras, the paper's five views, fusion accuracy, wrist path, bags."""

from __future__ import annotations

import shutil

import numpy as np
import open3d as o3d
import pytest
import trimesh
from scipy.spatial import cKDTree

from afforddex_core.perception.bags import BagError, read_frames, read_messages
from afforddex_core.perception.camera import CameraFrame, Intrinsics, look_at
from afforddex_core.perception.demo_bag import make_demo_bag
from afforddex_core.perception.demo_scene import MUG_HANDLE, mug_parts, mug_scene
from afforddex_core.perception.depth import depth_to_points
from afforddex_core.perception.fusion import FusionConfig, fuse_frames
from afforddex_core.perception.placements import paper_five_views
from afforddex_core.perception.ros_formats import FrameError, decode_depth, encode_depth_16uc1
from afforddex_core.perception.virtual_camera import ScenePart, VirtualScene
from afforddex_core.perception.wrist_path import WristCamera, solve_camera_pose
from afforddex_core.robots.gen3 import GEN3_HOME

K = Intrinsics.default()
MUG_LO, MUG_HI = (-0.04, -0.04, 0.0), (0.04, 0.075, 0.10)


def _mesh_scene(mesh: trimesh.Trimesh) -> o3d.t.geometry.RaycastingScene:
    scene = o3d.t.geometry.RaycastingScene()
    m = o3d.t.geometry.TriangleMesh()
    m.vertex.positions = o3d.core.Tensor(mesh.vertices.astype(np.float32))
    m.triangle.indices = o3d.core.Tensor(mesh.faces.astype(np.int32))
    scene.add_triangles(m)
    return scene


def visible_surface(mesh: trimesh.Trimesh, poses, n: int = 20000) -> np.ndarray:
    """Mesh surface samples that at least one camera sees (the first hit along its ray is the sample)."""
    pts, _ = trimesh.sample.sample_surface_even(mesh, n, seed=0)
    scene = _mesh_scene(mesh)
    seen = np.zeros(len(pts), bool)
    for pose in poses:
        eye = pose[:3, 3]
        d = pts - eye
        dist = np.linalg.norm(d, axis=1)
        rays = np.c_[np.repeat(eye[None], len(pts), 0), d / dist[:, None]].astype(np.float32)
        hit = scene.cast_rays(o3d.core.Tensor(rays))["t_hit"].numpy()
        cam = (pts - eye) @ pose[:3, :3]
        in_view = (cam[:, 2] > 0) & (np.abs(K.fx * cam[:, 0] / cam[:, 2]) < K.width / 2) & \
                  (np.abs(K.fy * cam[:, 1] / cam[:, 2]) < K.height / 2)
        seen |= in_view & (np.abs(hit - dist) < 1e-3)
    return pts[seen]


def test_five_views_fuse_onto_the_mesh_surface_and_cover_it():
    mesh = trimesh.util.concatenate([p.mesh for p in mug_parts()])
    scene = mug_scene(with_table=True)
    poses = paper_five_views(MUG_LO, MUG_HI)
    frames = [scene.render(p, K).frame for p in poses]
    cloud = fuse_frames(frames)
    d = _mesh_scene(mesh).compute_distance(o3d.core.Tensor(cloud.points)).numpy()
    within = float(np.mean(d < 0.002))
    visible = visible_surface(mesh, poses)
    to_surface = cKDTree(visible).query(cloud.points)[0].mean()
    to_cloud = cKDTree(cloud.points).query(visible)[0].mean()
    chamfer = (to_surface + to_cloud) / 2
    print(f"fused {len(cloud.points)} points: {within:.1%} within 2 mm of the mesh; Chamfer to the visible "
          f"surface {chamfer * 1e3:.2f} mm ({len(visible)} visible samples)")
    assert len(cloud.points) == 4096 and within >= 0.95 and chamfer < 0.003


def test_noisy_depth_still_fuses_close_to_the_surface():
    mesh = trimesh.util.concatenate([p.mesh for p in mug_parts()])
    scene = mug_scene()
    frames = [scene.render(p, K, noise_std=0.003, seed=i).frame for i, p in enumerate(paper_five_views(MUG_LO, MUG_HI))]
    d = _mesh_scene(mesh).compute_distance(o3d.core.Tensor(fuse_frames(frames).points)).numpy()
    assert np.mean(d < 0.002) > 0.9


def test_paper_five_view_placement():
    poses = paper_five_views((-0.1, -0.05, 0.0), (0.1, 0.05, 0.2))  # longest edge 0.2 (z)
    c = np.array([0.0, 0.0, 0.1])
    top = poses[0][:3, 3]
    assert np.allclose(top, c + [0, 0, 0.1 + 0.35])
    for pose in poses[1:]:
        eye = pose[:3, 3]
        assert eye[2] == pytest.approx(c[2] + 0.05)  # a quarter of the longest edge up
        assert np.linalg.norm(eye[:2]) == pytest.approx(0.1 + 0.35)  # half the longest edge (+ standoff) out
    for pose in poses:  # all look at the centre
        to_c = c - pose[:3, 3]
        assert np.allclose(pose[:3, 2], to_c / np.linalg.norm(to_c))


def test_rendered_depth_of_a_plane_and_the_ids():
    plane = trimesh.creation.box(extents=(2, 2, 0.01))
    plane.apply_translation((0, 0, -0.005))
    scene = VirtualScene([ScenePart(plane, 7, 3, (0.5, 0.5, 0.5))])
    view = scene.render(look_at((0, 0, 0.5), (0, 0, 0), up=(1, 0, 0)), K)
    assert np.allclose(view.frame.depth, 0.5, atol=1e-5)
    assert (view.object_ids == 7).all() and (view.part_ids == 3).all()
    pts = depth_to_points(view.frame)
    assert np.allclose(pts[:, 2], 0.0, atol=1e-5)
    mug = mug_scene().render(paper_five_views(MUG_LO, MUG_HI)[3], K)
    assert (mug.part_ids == MUG_HANDLE).sum() > 200 and mug.frame.rgb.std() > 10


def test_frame_and_format_validation():
    with pytest.raises(ValueError, match="intrinsics say 640x480"):
        CameraFrame(np.zeros((10, 10), np.float32), K, np.eye(4))
    with pytest.raises(ValueError, match="float metres"):
        CameraFrame(np.zeros((480, 640), np.uint16), K, np.eye(4))
    with pytest.raises(ValueError, match="orthonormal"):
        CameraFrame(np.zeros((480, 640), np.float32), K, np.diag([2.0, 1, 1, 1]))
    d = np.random.default_rng(0).uniform(0.2, 2.0, (480, 640))
    h, w, step, raw = encode_depth_16uc1(d)
    assert np.abs(decode_depth("16UC1", h, w, step, raw) - d).max() <= 0.0005 + 1e-6
    f32 = d.astype(">f4")
    assert np.allclose(decode_depth("32FC1", h, w, 4 * w, f32.tobytes(), is_bigendian=True), d, atol=1e-6)
    with pytest.raises(FrameError, match="unsupported depth encoding"):
        decode_depth("bgr8", h, w, step, raw)
    with pytest.raises(FrameError, match="too short"):
        decode_depth("16UC1", h, w, step, raw[:100])
    with pytest.raises(ValueError, match="no frames"):
        fuse_frames([])
    with pytest.raises(ValueError, match="points inside the workspace"):
        fuse_frames([CameraFrame(np.zeros((480, 640), np.float32), K, np.eye(4))])
    with pytest.raises(ValueError, match="workspace_hi"):
        FusionConfig(workspace_lo=(0, 0, 0), workspace_hi=(1, 1, 0))


def test_wrist_camera_reaches_a_view_through_the_arm():
    camera = WristCamera()
    target = look_at((0.45, 0.1, 0.35), (0.55, 0.0, 0.0))
    q = solve_camera_pose(camera, target, seed=GEN3_HOME)
    got = camera.pose(q)
    assert np.linalg.norm(got[:3, 3] - target[:3, 3]) < 1e-4 and got[:3, 2] @ target[:3, 2] > 0.9999
    with pytest.raises(ValueError, match="cannot reach"):
        solve_camera_pose(camera, look_at((3.0, 0, 0.3), (4.0, 0, 0)))


@pytest.fixture(scope="module")
def demo_bag(tmp_path_factory):
    return make_demo_bag(tmp_path_factory.mktemp("bag") / "demo")


def test_demo_bag_is_small_deterministic_and_readable(demo_bag, tmp_path):
    size = sum(p.stat().st_size for p in demo_bag.rglob("*") if p.is_file())
    assert size < 10e6, f"demo bag is {size / 1e6:.1f} MB"
    again = make_demo_bag(tmp_path / "again")
    a, b = list(read_messages(demo_bag)), list(read_messages(again))
    assert len(a) == len(b) and all(x == y for x, y in zip(a, b, strict=True)), "the demo bag must be reproducible"
    topics = {t for t, *_ in a}
    assert {"/camera/depth/image_raw", "/camera/depth/camera_info", "/camera/depth/pose", "/joint_states",
            "/camera/color/image_raw", "/afforddex/command"} <= topics
    frames = read_frames(demo_bag)
    assert len(frames) == 6 and all(f.valid_fraction > 0.5 for f in frames)
    cloud = fuse_frames(frames)
    assert cloud.points.shape == (4096, 3)
    assert np.all(cloud.points.min(0) > [-0.06, -0.06, 0.0]) and np.all(cloud.points.max(0) < [0.06, 0.08, 0.11])


def test_not_a_bag_and_truncated_bags_give_clear_errors(demo_bag, tmp_path):
    (tmp_path / "junk").mkdir()
    (tmp_path / "junk" / "metadata.yaml").write_text("this: is not a bag\n")
    with pytest.raises(BagError, match="not a readable rosbag2 bag"):
        list(read_messages(tmp_path / "junk"))
    with pytest.raises(BagError, match="does not exist"):
        list(read_messages(tmp_path / "nothing"))
    cut = tmp_path / "cut"
    shutil.copytree(demo_bag, cut)
    mcap = next(cut.glob("*.mcap"))
    mcap.write_bytes(mcap.read_bytes()[: mcap.stat().st_size // 3])
    with pytest.raises(BagError, match="truncated or corrupt|not a readable"):
        list(read_messages(cut))
