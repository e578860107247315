"""Node `cloud_fusion`: wrist depth frames + camera poses -> the fused scene cloud.

Subscribes  depth Image (16UC1 mm or 32FC1 m), CameraInfo, and the camera pose either as
            PoseStamped (world_from_optical) or from /joint_states through Gen3 FK, a
            base pose and a camera mount extrinsic (parameter pose_source).
Services    ~/start_capture, ~/finish_capture (std_srvs/Trigger) in mode "triggered";
            mode "sliding_window" fuses the newest `window_frames` frames on every frame.
Publishes   /afforddex/scene_cloud (PointCloud2 x y z normal_*, transient local: late joiners
            get the latest cloud) and /diagnostics (accepted and skipped frame counts by reason).
"""

from __future__ import annotations

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import PoseStamped
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import CameraInfo, Image, JointState, PointCloud2
from std_srvs.srv import Trigger

from afforddex_core.arm.arm_model import DEFAULT_BASE_XYZ_RPY
from afforddex_core.geometry.rotations import matrix_to_rpy
from afforddex_core.perception.frame_collector import FrameCollector, PoseHistory
from afforddex_core.perception.fusion import FusionConfig, fuse_frames
from afforddex_core.perception.ros_formats import FrameError, decode_depth, intrinsics_from_camera_info, pose_to_matrix
from afforddex_core.perception.wrist_path import DEFAULT_CAMERA_MOUNT, WristCamera
from afforddex_core.robots.description import Pose
from afforddex_core.robots.gen3 import GEN3_6DOF
from afforddex_ros.conversions import time_to_s
from afforddex_ros.guard import guarded
from afforddex_ros.node_main import run_node
from afforddex_ros.params import declare
from afforddex_ros.pointcloud import to_pointcloud2

LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)


class CloudFusion(Node):
    def __init__(self) -> None:
        super().__init__("cloud_fusion")
        d = FusionConfig()
        self.mode = declare(self, "mode", "triggered", "triggered (start/finish services) or sliding_window")
        if self.mode not in ("triggered", "sliding_window"):
            raise ValueError(f"mode must be 'triggered' or 'sliding_window', got '{self.mode}'")
        window = declare(self, "window_frames", 5, "Frames fused in sliding_window mode", low=1, high=100)
        self.pose_source = declare(self, "pose_source", "pose_topic", "pose_topic (PoseStamped) or joint_states")
        if self.pose_source not in ("pose_topic", "joint_states"):
            raise ValueError(f"pose_source must be 'pose_topic' or 'joint_states', got '{self.pose_source}'")
        depth_topic = declare(self, "depth_topic", "/camera/depth/image_raw", "Depth Image input")
        info_topic = declare(self, "camera_info_topic", "/camera/depth/camera_info", "CameraInfo input")
        pose_topic = declare(self, "pose_topic", "/camera/depth/pose", "PoseStamped world_from_optical input")
        joints_topic = declare(self, "joint_states_topic", "/joint_states", "Arm JointState input")
        cloud_topic = declare(self, "cloud_topic", "/afforddex/scene_cloud", "Fused PointCloud2 output")
        self.world_frame = declare(self, "world_frame", "world", "frame_id of poses and the fused cloud")
        max_age = declare(self, "max_pose_age_s", 0.05, "Largest stamp gap between a frame and its pose (s)",
                          low=0.0, high=10.0)
        max_wait = declare(self, "max_wait_s", 10.0, "How long a frame waits for its pose and CameraInfo (s)",
                           low=0.0, high=60.0)
        base = declare(self, "base_pose", list(DEFAULT_BASE_XYZ_RPY),
                       "world_from_base of the arm: x y z roll pitch yaw (m, rad)")
        mount = declare(self, "camera_mount", [*DEFAULT_CAMERA_MOUNT[:3, 3], *matrix_to_rpy(DEFAULT_CAMERA_MOUNT[:3, :3])],
                        "end_effector_link -> depth optical frame: x y z roll pitch yaw (m, rad)")
        lo = declare(self, "workspace_min", list(d.workspace_lo), "Workspace box, lower corner (world, m)")
        hi = declare(self, "workspace_max", list(d.workspace_hi), "Workspace box, upper corner (world, m)")
        voxel = declare(self, "voxel_size", d.voxel, "Voxel size of the fused cloud (m)", low=1e-4, high=0.1)
        count = declare(self, "num_points", d.num_points, "Points in the published cloud", low=16, high=1_000_000)
        for name, v in (("base_pose", base), ("camera_mount", mount)):
            if len(v) != 6:
                raise ValueError(f"{name} needs 6 values (x y z roll pitch yaw), got {len(v)}")
        self.config = FusionConfig(workspace_lo=tuple(lo), workspace_hi=tuple(hi), voxel=voxel, num_points=count)
        self.wrist = WristCamera(base=Pose.from_rpy(base[:3], base[3:]).matrix,
                                 mount=Pose.from_rpy(mount[:3], mount[3:]).matrix)
        self.poses = PoseHistory(max_age)
        self.collector = FrameCollector(window=window if self.mode == "sliding_window" else 0, max_wait=max_wait)
        self.capturing = self.mode == "sliding_window"
        self.intrinsics = None
        self.received = {"depth": 0, "camera_info": 0, "pose": 0}
        self._distortion_warned: tuple[float, ...] = ()
        self.published = 0  # fused clouds published
        self.last_result: tuple[bool, str] | None = None
        self.cloud_pub = self.create_publisher(PointCloud2, cloud_topic, LATCHED)
        self.diag_pub = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
        self.create_subscription(Image, depth_topic, guarded(self, depth_topic, self.on_depth), 10)
        self.create_subscription(CameraInfo, info_topic, guarded(self, info_topic, self.on_info), 50)
        if self.pose_source == "pose_topic":
            self.create_subscription(PoseStamped, pose_topic, guarded(self, pose_topic, self.on_pose), 200)
        else:
            self.create_subscription(JointState, joints_topic, guarded(self, joints_topic, self.on_joints), 200)
        self.create_service(Trigger, "~/start_capture", self.on_start)
        self.create_service(Trigger, "~/finish_capture", self.on_finish)
        self.create_timer(1.0, self.publish_diagnostics)
        self.create_timer(0.1, self._process_pending)  # frames whose pose or CameraInfo never comes time out
        self.get_logger().info(f"cloud_fusion ready ({self.mode}, poses from {self.pose_source}) -> {cloud_topic}")

    # ----- inputs -----
    def on_info(self, msg: CameraInfo) -> None:
        self.received["camera_info"] += 1
        try:
            self.intrinsics = intrinsics_from_camera_info(msg.width, msg.height, msg.k)
        except FrameError as exc:
            self._skip(exc)
            return
        self._warn_of_distortion(msg)
        self._process_pending()

    def _warn_of_distortion(self, msg: CameraInfo) -> None:
        """Once per set of coefficients: the frames are back-projected with K alone (as depth_image_proc does), which
        is right for a rectified depth image only."""
        d = tuple(float(v) for v in msg.d)
        if any(abs(v) > 1e-9 for v in d) and d != self._distortion_warned:
            self._distortion_warned = d
            self.get_logger().warning(
                f"camera info has distortion ({msg.distortion_model or 'no model'}, D = {[round(v, 5) for v in d]}): "
                "cloud_fusion back-projects with K alone, so the depth image must be rectified (the driver's rectified "
                "stream, or image_proc); an unrectified one bends the cloud towards its edges")

    def on_pose(self, msg: PoseStamped) -> None:
        self.received["pose"] += 1
        if msg.header.frame_id and msg.header.frame_id != self.world_frame:
            self._skip(FrameError("bad_pose", f"pose in frame '{msg.header.frame_id}', expected "
                                              f"'{self.world_frame}'"))
            return
        p, o = msg.pose.position, msg.pose.orientation
        try:
            self.poses.add(time_to_s(msg.header.stamp), pose_to_matrix((p.x, p.y, p.z), (o.x, o.y, o.z, o.w)))
        except FrameError as exc:
            self._skip(exc)
            return
        self._process_pending()

    def on_joints(self, msg: JointState) -> None:
        self.received["pose"] += 1
        names = list(msg.name)
        missing = [n for n in GEN3_6DOF.names if n not in names]
        if missing or len(msg.position) != len(names):
            self._skip(FrameError("bad_pose", f"joint state lacks arm joints {missing}" if missing
                                  else "joint state has mismatched name and position lengths"))
            return
        q = {n: msg.position[names.index(n)] for n in GEN3_6DOF.names}
        if not np.all(np.isfinite(list(q.values()))):
            self._skip(FrameError("bad_pose", "joint state contains NaN/inf"))
            return
        self.poses.add(time_to_s(msg.header.stamp), self.wrist.pose(q))
        self._process_pending()

    def on_depth(self, msg: Image) -> None:
        self.received["depth"] += 1
        if not self.capturing:
            return
        try:
            depth = decode_depth(msg.encoding, msg.height, msg.width, msg.step, msg.data, bool(msg.is_bigendian))
        except FrameError as exc:
            self.collector.skip(exc)
            self._report_skip(exc)
            return
        skipped_before = sum(self.collector.skipped.values())
        self.collector.submit(depth, time_to_s(msg.header.stamp), msg.header.frame_id, self._now())
        if sum(self.collector.skipped.values()) > skipped_before:
            self._report_skip(FrameError("no_valid_depth", self.collector.last_reason))
        self._process_pending()

    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _process_pending(self, final: bool = False) -> None:
        if not self.collector.pending:
            return
        accepted, errors = self.collector.process(self.intrinsics, self.poses, self._now(), final)
        for exc in errors:
            self._report_skip(exc)
        if accepted and self.mode == "sliding_window":
            self._fuse_and_publish()

    # ----- services -----
    def on_start(self, _req, res):
        self.collector.clear()
        self.capturing = True
        self.last_result = None
        res.success, res.message = True, "capturing"
        return res

    def on_finish(self, _req, res):
        if self.mode == "triggered" and not self.capturing and self.last_result is not None:
            res.success, res.message = self.last_result  # a repeated finish (e.g. a lost reply) repeats its answer
            return res
        self._process_pending(final=True)
        self.capturing = self.mode == "sliding_window"
        res.success, res.message = self.last_result = self._fuse_and_publish()
        if self.mode == "triggered":
            self.collector.clear()
        return res

    # ----- output -----
    def _fuse_and_publish(self) -> tuple[bool, str]:
        frames = list(self.collector.frames)
        if not frames:
            return False, (f"no usable frames were captured (received {self.received})"
                           + (f"; last problem: {self.collector.last_reason}" if self.collector.last_reason else ""))
        try:
            cloud = fuse_frames(frames, self.config)
        except ValueError as exc:
            self._skip(FrameError("fusion_failed", str(exc)))
            return False, f"fusion failed: {exc}"
        stamp = self.get_clock().now().to_msg()
        self.cloud_pub.publish(to_pointcloud2({"xyz": cloud.points, "normal": cloud.normals}, self.world_frame, stamp))
        self.published += 1
        return True, (f"fused {len(frames)} frames into {len(cloud.points)} points (received "
                      f"{self.received}, skipped {dict(self.collector.skipped)})")

    def _skip(self, exc: FrameError) -> None:
        self.collector.skip(exc)
        self._report_skip(exc)

    def _report_skip(self, exc: FrameError) -> None:
        self.get_logger().warning(f"skipped ({exc.kind}): {exc}")
        self.publish_diagnostics()

    def publish_diagnostics(self) -> None:
        c = self.collector
        status = DiagnosticStatus(name="afforddex/cloud_fusion", hardware_id="wrist_camera",
                                  level=DiagnosticStatus.WARN if c.skipped else DiagnosticStatus.OK,
                                  message=c.last_reason or "ok")
        status.values = [KeyValue(key="accepted", value=str(c.accepted)),
                         KeyValue(key="skipped", value=str(sum(c.skipped.values()))),
                         KeyValue(key="published", value=str(self.published))]
        status.values += [KeyValue(key=f"skipped_{k}", value=str(v)) for k, v in sorted(c.skipped.items())]
        status.values += [KeyValue(key=f"received_{k}", value=str(v)) for k, v in self.received.items()]
        msg = DiagnosticArray(status=[status])
        msg.header.stamp = self.get_clock().now().to_msg()
        self.diag_pub.publish(msg)


def main(args: list[str] | None = None) -> int:
    return run_node(CloudFusion, args)


if __name__ == "__main__":
    raise SystemExit(main())
