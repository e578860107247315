"""Malformed inputs for every service, action and subscribed topic of the suite, made deterministically.

Each case names the node that must answer it, how it is sent (a service request, an action goal, or a topic
message) and what a clear answer is: an unsuccessful reply with a reason (services, actions), a REJECTED
status with a reason (the Gen3 controller) or a warning or error in the node's log naming the problem.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import CameraInfo, Image, JointState, PointCloud2, PointField
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from afforddex_core.robots.gen3 import GEN3_6DOF
from afforddex_core.robots.leap_hand import LEAP_HAND
from afforddex_msgs.msg import DexGrasp
from afforddex_msgs.msg import Instruction as InstructionMsg
from afforddex_msgs.srv import GenerateAffordance, ParseIntention, PlanGrasp
from afforddex_ros.pointcloud import to_pointcloud2


@dataclass(frozen=True)
class Case:
    name: str
    node: str  # the node that must answer
    via: str  # service | action | topic | trajectory | latest_cloud
    target: str  # service, action or topic name
    make: Callable[[], object]  # the request, goal or message


def _cloud(n: int = 2048, seed: int = 0, frame: str = "world") -> np.ndarray:
    rng = np.random.default_rng(seed)
    p = rng.normal(size=(n, 3)) * [0.04, 0.04, 0.05] + [0.0, 0.0, 0.06]
    return p.astype(np.float32)


def _pc(points: np.ndarray, frame: str = "world") -> PointCloud2:
    return to_pointcloud2({"xyz": points}, frame)


def bad_clouds() -> dict[str, Callable[[], PointCloud2]]:
    """Point clouds that no planner can use, by what is wrong with them."""

    def with_layout(**kw) -> Callable[[], PointCloud2]:
        def make() -> PointCloud2:
            msg = _pc(_cloud())
            for k, v in kw.items():
                setattr(msg, k, v)
            return msg
        return make

    def fields(specs: list[tuple[str, int, int]]) -> Callable[[], PointCloud2]:
        def make() -> PointCloud2:
            msg = _pc(_cloud())
            msg.fields = [PointField(name=n, offset=o, datatype=d, count=1) for n, o, d in specs]
            return msg
        return make

    def values(fill: Callable[[np.ndarray], np.ndarray]) -> Callable[[], PointCloud2]:
        return lambda: _pc(fill(_cloud()))

    def nan_all(p):
        return np.full_like(p, np.nan)

    def inf_all(p):
        return np.full_like(p, np.inf)

    def huge(p):
        return p * 1e30

    def flat(p):
        q = p.copy()
        q[:, 2] = 0.0
        return q

    def one_point(p):
        return p[:1]

    def same_point(p):
        return np.repeat(p[:1], len(p), axis=0)

    def far_away(p):
        return p + np.float32(500.0)

    def line(p):
        q = np.zeros_like(p)
        q[:, 0] = np.linspace(0, 0.1, len(p))
        return q

    f32, u8, f64 = PointField.FLOAT32, PointField.UINT8, PointField.FLOAT64
    return {
        "empty": lambda: _pc(np.zeros((0, 3), np.float32)),
        "all_nan": values(nan_all), "all_inf": values(inf_all), "huge_values": values(huge),
        "flat": values(flat), "one_point": values(one_point), "same_point": values(same_point),
        "far_from_robot": values(far_away), "a_line": values(line),
        "no_fields": fields([]), "no_z": fields([("x", 0, f32), ("y", 4, f32)]),
        "x_as_uint8": fields([("x", 0, u8), ("y", 4, f32), ("z", 8, f32)]),
        "z_as_float64": fields([("x", 0, f32), ("y", 4, f32), ("z", 8, f64)]),
        "offset_outside_point": fields([("x", 0, f32), ("y", 4, f32), ("z", 40, f32)]),
        "renamed_fields": fields([("a", 0, f32), ("b", 4, f32), ("c", 8, f32)]),
        "data_too_short": with_layout(data=b"\x00" * 100),
        "zero_point_step": with_layout(point_step=0),
        "width_larger_than_data": with_layout(width=10_000_000),
        "row_step_too_small": with_layout(row_step=3),
        "height_zero_width_set": with_layout(height=0),
        "wrong_frame": lambda: _pc(_cloud(), frame="camera_optical"),
    }


def _image(encoding: str, h: int, w: int, step: int, data: bytes) -> Image:
    return Image(encoding=encoding, height=h, width=w, step=step, data=data)


def bad_rgb_images() -> dict[str, Callable[[], Image]]:
    return {
        "rgb_wrong_encoding": lambda: _image("bayer_grbg8", 4, 4, 4, bytes(16)),
        "rgb_unknown_encoding": lambda: _image("not_an_encoding", 4, 4, 12, bytes(48)),
        "rgb_data_short": lambda: _image("rgb8", 480, 640, 1920, bytes(100)),
        "rgb_step_too_small": lambda: _image("rgb8", 4, 4, 2, bytes(48)),
        "rgb_depth_encoding": lambda: _image("16UC1", 4, 4, 8, bytes(32)),
        "rgb_huge_dims_no_data": lambda: _image("rgb8", 100_000, 100_000, 300_000, b""),
    }


COMMANDS = {
    "empty": "", "spaces": "   \t  ", "too_long": "pick up the mug " * 400, "only_digits": "1234567890",
    "punctuation": "?!?!...,,,;;;", "shell_injection": "$(rm -rf /); `reboot` && pick up the mug",
    "python_injection": "__import__('os').system('reboot')", "sql": "'; DROP TABLE grasps; --",
    "emoji": "\U0001f37a\U0001f37a\U0001f37a", "control_chars": "pick\x07up\x1bthe\x08mug",
    "non_english": "\u62ff\u8d77\u676f\u5b50", "json_looking": '{"category": "mug", "part": "handle"}',
    "html": "<script>alert(1)</script> pick up the mug", "pipe": "pick up the mug | cat /etc/passwd",
    "backslashes": "pick\\up\\the\\mug", "template": "pick up the ${object} by its {part}",
    "negated_nonsense": "do not not not", "newlines": "\n\n\n\n",
}


def intention_cases() -> list[Case]:
    srv = "/afforddex/parse_intention"
    cases = [Case(f"command_{k}", "intention", "service", srv, lambda v=v: ParseIntention.Request(command=v))
             for k, v in COMMANDS.items()]
    for k, img in bad_rgb_images().items():
        cases.append(Case(f"image_{k}", "intention", "service", srv,
                          lambda img=img: ParseIntention.Request(command="pick up the mug by its handle", image=img())))

    def pose(frame: str, xyzw: tuple[float, float, float, float]) -> Callable[[], ParseIntention.Request]:
        def make() -> ParseIntention.Request:
            req = ParseIntention.Request(command="pick up the mug from the left")
            req.camera_pose.header.frame_id = frame
            o = req.camera_pose.pose.orientation
            o.x, o.y, o.z, o.w = xyzw
            return req
        return make

    cases += [Case("camera_pose_zero_quaternion", "intention", "service", srv, pose("world", (0, 0, 0, 0))),
              Case("camera_pose_nan_quaternion", "intention", "service", srv, pose("world", (np.nan, 0, 0, 1))),
              Case("camera_pose_inf_quaternion", "intention", "service", srv, pose("world", (np.inf, 0, 0, 1)))]
    return cases


def _instruction(category: str = "mug", part: str = "handle", direction: str = "", intention: str = "use"):
    return InstructionMsg(category=category, part=part, direction=direction, intention=intention,
                          sentence=f"{intention} the {category} by its {part}")


def affordance_cases() -> list[Case]:
    srv = "/afforddex/generate_affordance"
    cases = [Case(f"cloud_{k}", "affordance", "service", srv,
                  lambda c=c: GenerateAffordance.Request(instruction=_instruction(), cloud=c()))
             for k, c in bad_clouds().items()]
    bad_ins = {"nothing_at_all": InstructionMsg(),
               "code_in_sentence": InstructionMsg(category="mug", part="handle", sentence="use the mug; rm -rf /"),
               "binary_sentence": InstructionMsg(category="mug", part="handle", sentence="use\x01\x02\x07 the mug"),
               "unknown_direction": _instruction(direction="sideways-ish"),
               "long_sentence": InstructionMsg(category="mug", part="handle", sentence="x" * 5000)}
    cases += [Case(f"instruction_{k}", "affordance", "service", srv,
                   lambda i=i: GenerateAffordance.Request(instruction=i, cloud=_pc(_cloud())))
              for k, i in bad_ins.items()]
    return cases


def plan_cases() -> list[Case]:
    srv = "/afforddex/plan_grasp"
    cases = [Case(f"cloud_{k}", "grasp_generation", "service", srv,
                  lambda c=c: PlanGrasp.Request(command="pick up the mug by its handle", cloud=c(), num_grasps=2))
             for k, c in bad_clouds().items()]
    cases += [Case(f"command_{k}", "grasp_generation", "service", srv,
                   lambda v=v: PlanGrasp.Request(command=v, cloud=_pc(_cloud()), num_grasps=2))
              for k, v in COMMANDS.items() if k in ("too_long", "only_digits", "punctuation", "shell_injection",
                                                    "emoji", "control_chars", "newlines", "sql")]
    cases += [Case(f"image_{k}", "grasp_generation", "service", srv,
                   lambda img=img: PlanGrasp.Request(command="pick up the mug by its handle", image=img(),
                                                     cloud=_pc(_cloud()), num_grasps=2))
              for k, img in bad_rgb_images().items()]
    cases += [Case(f"instruction_cloud_{k}", "grasp_generation", "service", srv,
                   lambda c=c: PlanGrasp.Request(instruction=_instruction(), cloud=c(), num_grasps=2))
              for k, c in bad_clouds().items()]
    cases += [
        Case("num_grasps_huge", "grasp_generation", "service", srv,
             lambda: PlanGrasp.Request(command="pick up the mug", cloud=_pc(_cloud()), num_grasps=4_000_000_000)),
        Case("no_command_no_instruction", "grasp_generation", "service", srv,
             lambda: PlanGrasp.Request(cloud=_pc(_cloud()), num_grasps=2)),
        Case("instruction_empty", "grasp_generation", "service", srv,
             lambda: PlanGrasp.Request(instruction=InstructionMsg(), cloud=_pc(_cloud()), num_grasps=2)),
    ]
    return cases


def latest_cloud_cases() -> list[Case]:
    """A malformed cloud on /afforddex/scene_cloud, then PlanGrasp without a cloud: it must say what is wrong."""
    keep = ("all_nan", "no_z", "x_as_uint8", "data_too_short", "zero_point_step", "wrong_frame", "renamed_fields")
    return [Case(f"latest_{k}", "grasp_generation", "latest_cloud", "/afforddex/scene_cloud", c)
            for k, c in bad_clouds().items() if k in keep]


def _grasp(**kw) -> DexGrasp:
    msg = DexGrasp(hand_name="leap_right", joint_names=list(LEAP_HAND.names), joint_positions=[0.2] * 16)
    msg.header.frame_id = "world"
    msg.wrist_pose.position.z = 0.2
    msg.wrist_pose.orientation.w = 1.0
    for k, v in kw.items():
        if k == "position":
            msg.wrist_pose.position.x, msg.wrist_pose.position.y, msg.wrist_pose.position.z = v
        elif k == "orientation":
            o = msg.wrist_pose.orientation
            o.x, o.y, o.z, o.w = v
        elif k == "frame":
            msg.header.frame_id = v
        else:
            setattr(msg, k, v)
    return msg


def execute_cases() -> list[Case]:
    from afforddex_msgs.action import ExecuteGrasp

    act = "/afforddex/execute_grasp"
    goals = {
        "wrong_hand": dict(hand_name="shadow"), "wrong_frame": dict(frame="camera_optical"),
        "zero_quaternion": dict(orientation=(0.0, 0.0, 0.0, 0.0)), "nan_quaternion": dict(orientation=(np.nan, 0, 0, 1)),
        "nan_position": dict(position=(np.nan, 0.0, 0.2)), "inf_position": dict(position=(np.inf, 0.0, 0.2)),
        "far_away": dict(position=(5.0, 5.0, 5.0)), "below_table": dict(position=(0.0, 0.0, -0.5)),
        "no_joints": dict(joint_positions=[]), "three_joints": dict(joint_positions=[0.1, 0.2, 0.3]),
        "nan_joints": dict(joint_positions=[np.nan] * 16),
        "unknown_joint_names": dict(joint_names=[f"j{i}" for i in range(16)]),
        "duplicate_joint_names": dict(joint_names=[LEAP_HAND.names[0]] * 16),
        "short_pregrasp": dict(pregrasp_joint_positions=[0.1, 0.2]),
    }
    cases = [Case(f"goal_{k}", "grasp_dispatch", "action", act,
                  lambda kw=kw: ExecuteGrasp.Goal(grasp=_grasp(**kw), lift=True)) for k, kw in goals.items()]
    cases += [Case("goal_negative_lift", "grasp_dispatch", "action", act,
                   lambda: ExecuteGrasp.Goal(grasp=_grasp(), lift=True, lift_height=-1.0)),
              Case("goal_lift_too_high", "grasp_dispatch", "action", act,
                   lambda: ExecuteGrasp.Goal(grasp=_grasp(), lift=True, lift_height=25.0)),
              Case("goal_nan_lift", "grasp_dispatch", "action", act,
                   lambda: ExecuteGrasp.Goal(grasp=_grasp(), lift=True, lift_height=float("nan")))]
    return cases


def _trajectory(names: list[str], points: list[tuple[list[float], float]], vel: list[list[float]] | None = None):
    msg = JointTrajectory(joint_names=names)
    for i, (q, t) in enumerate(points):
        p = JointTrajectoryPoint(positions=[float(v) for v in q])
        p.time_from_start.sec, p.time_from_start.nanosec = int(t), int((t % 1) * 1e9)
        if vel is not None:
            p.velocities = vel[i]
        msg.points.append(p)
    return msg


def trajectory_cases() -> list[Case]:
    topic = "/joint_trajectory_controller/joint_trajectory"
    names = list(GEN3_6DOF.names)
    zero = [0.0] * 6
    bad = {
        "no_points": lambda: _trajectory(names, []),
        "no_joint_names": lambda: _trajectory([], [(zero, 1.0)]),
        "unknown_joint": lambda: _trajectory([*names[:5], "joint_99"], [(zero, 1.0)]),
        "missing_joint": lambda: _trajectory(names[:5], [([0.0] * 5, 1.0)]),
        "duplicate_joint": lambda: _trajectory([*names[:5], names[0]], [(zero, 1.0)]),
        "too_few_positions": lambda: _trajectory(names, [([0.0] * 3, 1.0)]),
        "nan_position": lambda: _trajectory(names, [([np.nan, *zero[1:]], 1.0)]),
        "inf_position": lambda: _trajectory(names, [([np.inf, *zero[1:]], 1.0)]),
        "beyond_limits": lambda: _trajectory(names, [([0.0, 3.0, 0.0, 0.0, 0.0, 0.0], 5.0)]),
        "times_not_increasing": lambda: _trajectory(names, [(zero, 2.0), (zero, 1.0)]),
        "zero_time_jump": lambda: _trajectory(names, [([0.0, 0.0, 0.0, 0.0, 0.0, 1.0], 0.0)]),
        "too_fast": lambda: _trajectory(names, [([0.0, 0.0, 0.0, 0.0, 0.0, 1.0], 0.05)]),
        "velocity_too_high": lambda: _trajectory(names, [(zero, 1.0)], vel=[[9.0] * 6]),
        "velocity_wrong_length": lambda: _trajectory(names, [(zero, 1.0)], vel=[[0.1] * 2]),
    }
    return [Case(f"trajectory_{k}", "mock_gen3_driver", "trajectory", topic, m) for k, m in bad.items()]


def leap_cases() -> list[Case]:
    def js(values, names=()) -> Callable[[], JointState]:
        return lambda: JointState(name=list(names), position=[float(v) for v in values])

    cases = []
    for topic in ("/cmd_leap", "/cmd_allegro", "/cmd_ones"):
        bad = {"empty": js([]), "three": js([0.1] * 3), "seventeen": js([0.1] * 17),
               "foreign_names": js([0.1] * 16, [f"finger_{i}" for i in range(16)]),
               "all_nan": js([np.nan] * 16), "one_inf": js([np.inf] + [3.14] * 15)}
        cases += [Case(f"{topic[1:]}_{k}", "mock_leap_driver", "topic", topic, m) for k, m in bad.items()]
    return cases


def fusion_cases() -> list[Case]:
    depth, info, pose = "/camera/depth/image_raw", "/camera/depth/camera_info", "/camera/depth/pose"

    def img(encoding, h, w, step, data, frame="camera_depth_optical_frame", stamp=1.0):
        def make() -> Image:
            m = _image(encoding, h, w, step, data)
            m.header.frame_id = frame
            m.header.stamp.sec = int(stamp)
            return m
        return make

    nan_depth = np.full((8, 8), np.nan, np.float32).tobytes()
    bad_depth = {
        "rgb_encoding": img("rgb8", 8, 8, 24, bytes(192)), "unknown_encoding": img("yuv422", 8, 8, 16, bytes(128)),
        "data_short": img("16UC1", 480, 640, 1280, bytes(64)), "step_too_small": img("16UC1", 8, 8, 4, bytes(128)),
        "zero_size": img("16UC1", 0, 0, 0, b""), "all_nan_32f": img("32FC1", 8, 8, 32, nan_depth),
        "all_zero_16u": img("16UC1", 8, 8, 16, bytes(128)),
        "huge_dims_no_data": img("16UC1", 100_000, 100_000, 200_000, b""),
        "odd_step_32f": img("32FC1", 8, 8, 33, bytes(8 * 33)),
    }
    cases = [Case(f"depth_{k}", "cloud_fusion", "topic", depth, m) for k, m in bad_depth.items()]

    def cam(k, w=640, h=480) -> Callable[[], CameraInfo]:
        return lambda: CameraInfo(width=w, height=h, k=[float(v) for v in k])

    bad_info = {"zero_k": cam([0.0] * 9), "nan_k": cam([np.nan] * 9),
                "negative_focal": cam([-500, 0, 320, 0, -500, 240, 0, 0, 1]),
                "zero_size": cam([500, 0, 320, 0, 500, 240, 0, 0, 1], 0, 0),
                "inf_centre": cam([500, 0, np.inf, 0, 500, 240, 0, 0, 1])}
    cases += [Case(f"camera_info_{k}", "cloud_fusion", "topic", info, m) for k, m in bad_info.items()]

    def ps(frame: str, xyzw, xyz=(0.0, 0.0, 0.5)) -> Callable[[], PoseStamped]:
        def make() -> PoseStamped:
            m = PoseStamped()
            m.header.frame_id = frame
            m.pose.position.x, m.pose.position.y, m.pose.position.z = xyz
            o = m.pose.orientation
            o.x, o.y, o.z, o.w = xyzw
            return m
        return make

    bad_pose = {"wrong_frame": ps("map", (0, 0, 0, 1)), "zero_quaternion": ps("world", (0, 0, 0, 0)),
                "nan_quaternion": ps("world", (np.nan, 0, 0, 1)), "nan_position": ps("world", (0, 0, 0, 1), (np.nan, 0, 0)),
                "inf_position": ps("world", (0, 0, 0, 1), (np.inf, 0, 0))}
    cases += [Case(f"pose_{k}", "cloud_fusion", "topic", pose, m) for k, m in bad_pose.items()]
    return cases


def all_cases() -> list[Case]:
    # the malformed latest clouds last: grasp_dispatch plans around the latest scene cloud too
    return (intention_cases() + affordance_cases() + plan_cases() + execute_cases() + trajectory_cases()
            + leap_cases() + fusion_cases() + latest_cloud_cases())
