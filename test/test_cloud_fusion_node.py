"""cloud_fusion and cloud_replay across processes: the demo bag, both pose sources, bad frames."""

from __future__ import annotations

import time

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from scipy.spatial import cKDTree
from sensor_msgs.msg import CameraInfo, Image, PointCloud2
from std_srvs.srv import Trigger

from afforddex_core.perception.bags import read_frames, read_messages
from afforddex_core.perception.camera import Intrinsics, look_at
from afforddex_core.perception.demo_bag import make_demo_bag
from afforddex_core.perception.demo_scene import mug_scene
from afforddex_core.perception.fusion import FusionConfig, fuse_frames
from afforddex_core.perception.ros_formats import encode_depth_16uc1, matrix_to_pose
from afforddex_ros.pointcloud import from_pointcloud2
from ros_fixtures import wait_for

LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
CLOUD = "/afforddex/scene_cloud"


@pytest.fixture(scope="module")
def demo_bag(tmp_path_factory):
    return make_demo_bag(tmp_path_factory.mktemp("bags") / "demo")


def fusion_node(**params):
    return {"name": "cloud_fusion", "executable": "cloud_fusion", "parameters": [params] if params else []}


def replay_node(bag, rate=1.5, pose_topic="/camera/depth/pose"):
    """Replay once every topic cloud_fusion needs is matched (discovery of each topic takes its own time)."""
    return {"name": "cloud_replay", "executable": "cloud_replay", "exit_ends_launch": False, "respawn": False,
            "parameters": [{"bag": str(bag), "rate": rate, "exit_when_done": False, "start_delay_s": 3.0,
                            "wait_for_subscribers": ["/camera/depth/image_raw", "/camera/depth/camera_info",
                                                     pose_topic]}]}


def capture_through_replay(probe, launch, bag, pose_source: str, name: str) -> np.ndarray:
    launch([fusion_node(pose_source=pose_source)], name=f"fusion_{name}")
    probe.collect(PointCloud2, CLOUD, LATCHED)
    probe.collect(DiagnosticArray, "/diagnostics")
    assert probe.call(Trigger, "/cloud_fusion/start_capture", Trigger.Request(), timeout=30).success
    pose_topic = "/joint_states" if pose_source == "joint_states" else "/camera/depth/pose"
    replay = launch([replay_node(bag, pose_topic=pose_topic)], name=f"replay_{name}")
    wait_for(lambda: "replay finished" in replay.output(), 60, "the replay to finish")
    counts = {t: 0 for t in ("/camera/depth/image_raw", "/camera/depth/camera_info", pose_topic)}
    for topic, *_ in read_messages(bag, list(counts)):
        counts[topic] += 1
    expected = {"depth": counts["/camera/depth/image_raw"], "camera_info": counts["/camera/depth/camera_info"],
                "pose": counts[pose_topic]}

    def received() -> dict[str, int]:
        msgs = probe.messages("/diagnostics")
        values = {kv.key: kv.value for kv in msgs[-1].status[0].values} if msgs else {}
        return {k: int(values.get(f"received_{k}", 0)) for k in expected}

    try:  # delivery can trail the publisher: finish once cloud_fusion has everything
        wait_for(lambda: received() == expected, 15, f"cloud_fusion to receive {expected}")
    except AssertionError:
        print(f"cloud_fusion received {received()} of {expected}")
    res = probe.call(Trigger, "/cloud_fusion/finish_capture", Trigger.Request(), timeout=30)
    assert res.success, res.message
    assert res.message.startswith("fused 6 frames"), res.message
    msg = wait_for(lambda: probe.messages(CLOUD), 10, "the fused cloud")[-1]
    assert msg.header.frame_id == "world" and msg.width == 4096
    return from_pointcloud2(msg, ["x", "y", "z", "normal_x", "normal_y", "normal_z"])


def max_nn(a: np.ndarray, b: np.ndarray) -> float:
    return float(max(cKDTree(b).query(a)[0].max(), cKDTree(a).query(b)[0].max()))


@pytest.mark.parametrize("pose_source", ["pose_topic", "joint_states"])
def test_replayed_bag_fuses_like_its_frames_with_either_pose_source(probe, launch, demo_bag, pose_source):
    """The demo bag through cloud_replay and cloud_fusion gives the cloud of fusing its frames directly,
    whether the camera pose comes from the recorded PoseStamped or from /joint_states through Gen3 FK."""
    via_ros = capture_through_replay(probe, launch, demo_bag, pose_source, pose_source)
    direct = fuse_frames(read_frames(demo_bag), FusionConfig())
    gap = max_nn(via_ros[:, :3], direct.points)
    print(f"{pose_source}: replayed vs direct fusion, largest nearest-neighbour gap {gap * 1e3:.2f} mm")
    assert gap <= FusionConfig().voxel


def test_late_joiners_get_the_latest_cloud(probe, launch, demo_bag):
    capture_through_replay(probe, launch, demo_bag, "pose_topic", "late")
    import rclpy

    late = rclpy.create_node("late_joiner")
    got = []
    late.create_subscription(PointCloud2, CLOUD, got.append, LATCHED)
    deadline = time.monotonic() + 10
    while not got and time.monotonic() < deadline:
        rclpy.spin_once(late, timeout_sec=0.1)
    late.destroy_node()
    assert got and got[0].width == 4096


def _image(depth_m=None, encoding="16UC1", stamp=0.0, width=640, height=480, data=None):
    msg = Image(encoding=encoding, width=width, height=height)
    msg.header.stamp.sec, msg.header.stamp.nanosec = int(stamp), int((stamp % 1) * 1e9)
    msg.header.frame_id = "camera_depth_optical_frame"
    if depth_m is not None:
        h, w, step, raw = encode_depth_16uc1(depth_m)
        msg.height, msg.width, msg.step, msg.data = h, w, step, raw
    else:
        msg.step, msg.data = width * 2, data if data is not None else bytes(width * height * 2)
    return msg


def _info(k: Intrinsics, stamp: float) -> CameraInfo:
    msg = CameraInfo(width=k.width, height=k.height, k=k.matrix.reshape(-1).tolist())
    msg.header.stamp.sec, msg.header.stamp.nanosec = int(stamp), int((stamp % 1) * 1e9)
    return msg


def _pose(m: np.ndarray, stamp: float) -> PoseStamped:
    (x, y, z), (qx, qy, qz, qw) = matrix_to_pose(m)
    msg = PoseStamped()
    msg.header.frame_id = "world"
    msg.header.stamp.sec, msg.header.stamp.nanosec = int(stamp), int((stamp % 1) * 1e9)
    msg.pose.position.x, msg.pose.position.y, msg.pose.position.z = x, y, z
    msg.pose.orientation.x, msg.pose.orientation.y, msg.pose.orientation.z, msg.pose.orientation.w = qx, qy, qz, qw
    return msg


def test_bad_frames_are_skipped_counted_and_the_next_good_frame_fuses(probe, launch):
    lp = launch([fusion_node(max_wait_s=0.5)], name="fusion_bad")
    probe.collect(DiagnosticArray, "/diagnostics")
    probe.collect(PointCloud2, CLOUD, LATCHED)
    pubs = {"depth": probe.node.create_publisher(Image, "/camera/depth/image_raw", 10),
            "info": probe.node.create_publisher(CameraInfo, "/camera/depth/camera_info", 10),
            "pose": probe.node.create_publisher(PoseStamped, "/camera/depth/pose", 10)}
    wait_for(lambda: all(p.get_subscription_count() for p in pubs.values()), 30, "cloud_fusion's subscriptions")
    assert probe.call(Trigger, "/cloud_fusion/start_capture", Trigger.Request()).success
    k = Intrinsics.default()
    scene = mug_scene()
    views = [look_at((0.35 * np.cos(a), 0.35 * np.sin(a), 0.3), (0, 0, 0.05)) for a in np.radians([0, 72, 144, 216, 288])]
    t0 = 100.0
    good = scene.render(views[0], k).frame.depth
    pubs["depth"].publish(_image(good, stamp=t0))  # no CameraInfo comes within max_wait_s
    time.sleep(1.0)
    pubs["info"].publish(_info(k, t0))
    time.sleep(0.2)
    pubs["depth"].publish(_image(good, stamp=t0))  # no pose comes within max_wait_s
    time.sleep(1.0)
    pubs["pose"].publish(_pose(views[0], t0))
    time.sleep(0.2)
    pubs["depth"].publish(_image(good, encoding="rgb8", stamp=t0))  # wrong encoding
    pubs["depth"].publish(_image(good[:240, :320], stamp=t0))  # size differs from CameraInfo
    pubs["depth"].publish(_image(np.zeros((480, 640)), stamp=t0))  # no valid depth
    pubs["depth"].publish(_image(np.full((480, 640), np.nan), stamp=t0))  # all NaN
    pubs["depth"].publish(_image(stamp=t0, data=b"\x01\x02"))  # truncated data
    pubs["pose"].publish(_pose(np.full((4, 4), np.nan), t0 + 1))  # NaN pose
    pubs["pose"].publish(_pose(views[0], t0 + 20))
    time.sleep(0.2)
    pubs["depth"].publish(_image(good, stamp=t0 + 5.0))  # poses exist before and after, none near it
    expected = {"no_camera_info": 1, "missing_pose": 1, "bad_encoding": 1, "size_mismatch": 2,
                "no_valid_depth": 2, "stale_pose": 1, "bad_pose": 1}

    def counts():
        msgs = probe.messages("/diagnostics")
        if not msgs:
            return {}
        return {kv.key[len("skipped_"):]: int(kv.value) for kv in msgs[-1].status[0].values
                if kv.key.startswith("skipped_")}

    try:
        wait_for(lambda: counts() == expected, 10, "the expected skip counts")
    finally:
        print("skip counts on /diagnostics:", counts())
    distorted = _info(k, t0 + 29)
    distorted.distortion_model, distorted.d = "plumb_bob", [0.1, -0.05, 0.0, 0.0, 0.01]
    for _ in range(3):  # K is still used; the node says once that it assumes a rectified image
        pubs["info"].publish(distorted)
    wait_for(lambda: "camera info has distortion (plumb_bob" in lp.output(), 10, "the distortion warning")
    for i, pose in enumerate(views):  # then good frames fuse
        t = t0 + 30 + i
        pubs["pose"].publish(_pose(pose, t))
        time.sleep(0.05)
        pubs["depth"].publish(_image(scene.render(pose, k).frame.depth, stamp=t))
    time.sleep(0.5)
    res = probe.call(Trigger, "/cloud_fusion/finish_capture", Trigger.Request())
    assert res.success and res.message.startswith("fused 5 frames"), res.message
    assert lp.proc.poll() is None, "cloud_fusion must keep running"
    out = lp.output()
    assert out.count("camera info has distortion") == 1
    for reason in ("no CameraInfo", "no camera pose received", "unsupported depth encoding", "CameraInfo says",
                   "of the pixels have depth", "ms from the frame", "NaN/inf"):
        assert reason in out, reason


def test_finish_without_frames_says_why(probe, launch):
    launch([fusion_node()], name="fusion_empty")
    res = probe.call(Trigger, "/cloud_fusion/finish_capture", Trigger.Request(), timeout=30)
    assert not res.success and "no usable frames" in res.message


def _fusion_counts(probe) -> dict[str, str]:
    """cloud_fusion's latest /diagnostics values (received_*, accepted, skipped_*)."""
    msgs = [m for m in probe.messages("/diagnostics") if m.status and m.status[0].name == "afforddex/cloud_fusion"]
    return {v.key: v.value for v in msgs[-1].status[0].values} if msgs else {}


def test_sliding_window_publishes_on_each_frame(probe, launch, demo_bag):
    """Six frames fused three at a time: a cloud for (nearly) every frame. Across processes a frame can be lost
    before both ends of its topic matched, or a CameraInfo held back until the writer's next heartbeat (3 s
    here): frames then wait for it and are fused together, one cloud for all. Such a replay is repeated, twice
    at most (cloud_fusion keeps its CameraInfo), and every replay's counts are in the message."""
    fusion = launch([fusion_node(mode="sliding_window", window_frames=3)], name="fusion_window")
    probe.collect(PointCloud2, CLOUD, LATCHED)
    probe.collect(DiagnosticArray, "/diagnostics")
    wait_for(lambda: "cloud_fusion ready" in fusion.output() and probe.node.count_publishers(CLOUD), 30,
             "cloud_fusion and its cloud publisher")
    tries = []
    for attempt in range(3):
        before = len(probe.messages(CLOUD))
        counts = _fusion_counts(probe)
        depth_before, published_before = int(counts.get("received_depth", 0)), int(counts.get("published", 0))
        replay = launch([replay_node(demo_bag, rate=3.0)], name=f"replay_window{attempt}")
        wait_for(lambda r=replay: "replay finished" in r.output(), 60, "the replay to finish")
        time.sleep(2.5)  # the last frames' clouds and a diagnostics tick
        clouds = len(probe.messages(CLOUD)) - before
        counts = _fusion_counts(probe)
        frames = int(counts.get("received_depth", 0)) - depth_before
        published = int(counts.get("published", 0)) - published_before
        tries.append({"clouds received": clouds, "frames received": frames, "clouds published": published, **counts})
        replay.stop()
        if clouds >= 4:
            break
    assert published >= 4 and clouds >= 4, f"sliding-window clouds per replay: {tries}"


def test_replay_waits_until_every_named_topic_has_min_subscribers(probe, launch, demo_bag):
    """A recorder subscribed to the replayed topics must not stand in for the node the replay feeds: with
    min_subscribers 2 nothing is sent while one reader is matched, and everything once a second one is."""
    depth = "/camera/depth/image_raw"
    first = probe.collect(Image, depth)
    replay = launch([{"name": "cloud_replay", "executable": "cloud_replay", "exit_ends_launch": False,
                      "respawn": False,
                      "parameters": [{"bag": str(demo_bag), "rate": 4.0, "exit_when_done": False, "topics": [depth],
                                      "start_delay_s": 0.5, "wait_for_subscribers": [depth], "min_subscribers": 2}]}])
    wait_for(lambda: "replaying" in replay.output(), 60, "the replay node to start")
    time.sleep(4.0)
    assert not first and "replay finished" not in replay.output()
    second: list = []
    probe.node.create_subscription(Image, depth, lambda m: second.append(m), 50)
    wait_for(lambda: "replay finished" in replay.output(), 60, "the replay to finish")
    frames = sum(1 for _ in read_messages(demo_bag, [depth]))
    wait_for(lambda: len(first) == len(second) == frames, 15, f"both readers to get all {frames} frames")
