"""The twin's wrist depth camera: frames that back-project onto the simulated table and object."""

from __future__ import annotations

import numpy as np

from afforddex_core.perception.camera import Intrinsics
from afforddex_core.perception.depth import depth_to_points
from afforddex_core.perception.wrist_path import WristCamera, circle_views, solve_camera_pose
from afforddex_core.sim.objects import SimObject
from afforddex_core.sim.twin import Twin
from afforddex_core.sim.twin_scene import TwinScene
from afforddex_core.sim.wrist_camera import WristDepthCamera

OBJ = SimObject("cylinder", (0.04, 0.08))


def test_wrist_depth_back_projects_onto_the_scene():
    camera = WristCamera(base=np.array([[1, 0, 0, -0.55], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]]))
    view = circle_views((0.0, 0.0, 0.08), 0.3, 0.35, [180.0])[0]
    q = solve_camera_pose(camera, view)
    twin = Twin(TwinScene(OBJ, wrist_camera=Intrinsics(320, 240, 300.0, 300.0, 159.5, 119.5)), arm_q=q)
    cam = WristDepthCamera(twin, twin.scene.wrist_camera)
    frame = cam.render()
    assert np.allclose(frame.pose, camera.pose(q), atol=1e-9)
    assert frame.valid_fraction > 0.5
    pts = depth_to_points(frame)
    on_table = np.abs(pts[:, 2]) < 0.004
    radial = np.hypot(pts[:, 0], pts[:, 1])
    on_object = (np.abs(radial - 0.04) < 0.004) & (pts[:, 2] < 0.164) | ((np.abs(pts[:, 2] - 0.16) < 0.004)
                                                                         & (radial < 0.044))
    near = (radial < 0.2) & (pts[:, 2] < 0.2)  # farther out stands the shelf; above, the hand is in view
    explained = (on_table | on_object)[near]
    assert on_object.sum() > 500, "the object is in view"
    assert explained.mean() > 0.97, f"only {100 * explained.mean():.1f}% of the points near it lie on the table or object"
    cam.close()


def test_sim_world_depth_feeds_cloud_fusion(probe, launch):
    from sensor_msgs.msg import PointCloud2

    from afforddex_ros.cloud_fusion import LATCHED
    from afforddex_ros.pointcloud import from_pointcloud2
    from ros_fixtures import driver, wait_for

    camera = WristCamera(base=np.array([[1, 0, 0, -0.55], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]]))
    q = solve_camera_pose(camera, circle_views((0.0, 0.0, 0.08), 0.3, 0.35, [180.0])[0])
    probe.collect(PointCloud2, "/afforddex/scene_cloud", LATCHED)
    launch([driver("sim_world", object_kind="cylinder", object_size=list(OBJ.size), depth_rate_hz=4.0,
                   initial_positions=[float(v) for v in q]),
            driver("cloud_fusion", mode="sliding_window", window_frames=2, pose_source="pose_topic", num_points=2048)],
           name="twin_fusion")
    cloud = wait_for(lambda: probe.messages("/afforddex/scene_cloud"), 90, "a fused cloud")[-1]
    pts = from_pointcloud2(cloud, ["x", "y", "z"])
    radial = np.hypot(pts[:, 0], pts[:, 1])
    on_object = (np.abs(radial - 0.04) < 0.006) & (pts[:, 2] > 0.01) & (pts[:, 2] < 0.165)
    assert on_object.sum() > 200, f"{on_object.sum()} of {len(pts)} fused points on the cylinder"
