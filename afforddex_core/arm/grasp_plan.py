"""A grasp motion plan: current state -> pre-grasp -> grasp -> squeeze -> lift, timed and checked.

Segments (the ExecuteGrasp phases): approach (arm to the pre-grasp pose, hand to its
pre-shape), pregrasp (a short hold), grasp (arm and hand together to the grasp), squeeze
(fingers a little further, as DexGraspNet does), lift (the palm straight up). Approach is
along the palm's -z (its palmar normal); the pre-grasp pose backs the palm off along +z.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from afforddex_core.arm.arm_model import ArmModel
from afforddex_core.arm.collision import CollisionWorld
from afforddex_core.arm.ik import GraspIk
from afforddex_core.arm.timing import TimedPath, time_parameterize
from afforddex_core.geometry.rotations import transform
from afforddex_core.robots.leap_hand import LEAP_RIGHT

PHASES: tuple[str, ...] = ("approach", "pregrasp", "grasp", "squeeze", "lift")
_CONTACT_PHASES = frozenset({"grasp", "squeeze", "lift"})


class PlanError(ValueError):
    """The grasp cannot be executed; the message names the segment and, for collisions, the link. `kind` is the
    short reason for a summary of many failures ("out of reach", "hit the table (approach)", ...)."""

    def __init__(self, message: str, segment: str = "", link: str = "", kind: str = "invalid input") -> None:
        super().__init__(message)
        self.segment, self.link, self.kind = segment, link, kind


@dataclass(frozen=True)
class GraspGoal:
    world_from_palm: np.ndarray  # (4, 4) the hand root at the grasp
    hand_q: np.ndarray  # (16,) grasp joints, model convention
    pregrasp_q: np.ndarray | None = None  # (16,) pre-shape; default: halfway from open to the grasp


@dataclass(frozen=True)
class PlanOptions:
    approach_distance: float = 0.10  # m, pre-grasp back-off along the palm's +z
    lift_height: float = 0.10  # m
    squeeze: float = 0.5  # rad further along each joint's closing direction (not abduction): the grip force
    velocity_scale: float = 0.5  # of each joint's velocity limit
    arm_max_acceleration: float = 2.0  # rad/s^2
    hand_max_acceleration: float = 20.0  # rad/s^2
    cartesian_steps: int = 5  # IK waypoints along the straight approach and lift
    # fraction of the straight approach after which the hand starts closing to the grasp; 0: it closes all along,
    # which reaches the grasp shape at a gentler finger speed (more twin lifts: bench-twin 29/29 against 28/29 at
    # 0.6, and the demo's handle grasp held however late the hand's stream ran, where at 0.6 it held only while
    # the fingers were still closing as the lift began)
    close_start: float = 0.0
    pregrasp_hold_s: float = 0.3
    squeeze_min_s: float = 0.5
    check_step: float = 0.02  # rad: collision checks at least this fine along the path
    start_tolerance: float = 0.05  # rad a measured start may read past a limit (contact, sensor noise)
    dt: float = 0.02  # s between trajectory samples


@dataclass(frozen=True)
class Segment:
    phase: str
    path: TimedPath  # 22 columns: six arm joints, then the 16 hand joints
    start_time: float

    @property
    def end_time(self) -> float:
        return self.start_time + self.path.duration


@dataclass
class GraspMotion:
    segments: list[Segment] = field(default_factory=list)
    arm_joints: int = 6

    @property
    def duration(self) -> float:
        return self.segments[-1].end_time if self.segments else 0.0

    def samples(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(times, positions, velocities) of the whole motion, times strictly increasing."""
        times, qs, vs = [], [], []
        for k, seg in enumerate(self.segments):
            first = 0 if k == 0 else 1
            times.append(seg.path.times[first:] + seg.start_time)
            qs.append(seg.path.positions[first:])
            vs.append(seg.path.velocities[first:])
        return np.concatenate(times), np.concatenate(qs), np.concatenate(vs)

    def phase_at(self, t: float) -> str:
        for seg in self.segments:
            if t < seg.end_time:
                return seg.phase
        return "done"


def pregrasp_palm(world_from_palm: np.ndarray, approach_distance: float) -> np.ndarray:
    """The palm backed off along its +z (away from the object) by approach_distance."""
    return np.asarray(world_from_palm, dtype=float) @ transform(np.eye(3), (0.0, 0.0, approach_distance))


def squeeze_target(grasp: np.ndarray, pre: np.ndarray, amount: float, mask: np.ndarray, group) -> np.ndarray:
    """The grasp joints moved `amount` further in the direction each joint closed from the pre-shape
    (joints that hardly moved, and those outside `mask`, stay)."""
    direction = np.sign(grasp - pre) * (np.abs(grasp - pre) > 0.05) * mask
    return np.clip(grasp + amount * direction, group.lower, group.upper)


class GraspPlanner:
    def __init__(self, arm: ArmModel | None = None, ik: GraspIk | None = None,
                 options: PlanOptions = PlanOptions()) -> None:
        self.arm = arm or ArmModel()
        self.ik = ik or GraspIk(self.arm)
        self.options = options
        hand = self.arm.hand
        self._flexion = np.array([not n.endswith("_abd") for n in hand.names])

    def plan(self, goal: GraspGoal, arm_q: np.ndarray, hand_q: np.ndarray,
             world: CollisionWorld | None = None, lift: bool = True) -> GraspMotion:
        o = self.options
        arm_q, hand_q = self._measured_start(arm_q, hand_q)
        grasp_hand = self._hand_within_limits(goal.hand_q, "grasp")
        pre_hand = self._hand_within_limits(goal.pregrasp_q if goal.pregrasp_q is not None else 0.5 * grasp_hand,
                                            "pre-grasp")
        squeeze_hand = squeeze_target(grasp_hand, pre_hand, o.squeeze, self._flexion, self.arm.hand)
        palm = np.asarray(goal.world_from_palm, dtype=float)
        pre_palm = pregrasp_palm(palm, o.approach_distance)
        q_pre = self._solve(pre_palm, arm_q, "approach", "the pre-grasp pose")
        to_pre = self._approach(np.r_[arm_q, hand_q], pre_palm, q_pre, pre_hand, world)
        q_pre = to_pre[-1][: len(self.arm.arm)]
        approach = self._cartesian(pre_palm, palm, q_pre, "grasp")
        segments_q = {
            "approach": to_pre,
            "pregrasp": [np.r_[q_pre, pre_hand], np.r_[q_pre, pre_hand]],
            "grasp": [np.r_[q, pre_hand + (grasp_hand - pre_hand) * self._closing(f)] for q, f in approach],
        }
        q_grasp = approach[-1][0]
        segments_q["squeeze"] = [np.r_[q_grasp, grasp_hand], np.r_[q_grasp, squeeze_hand]]
        if lift and o.lift_height > 0:
            up = transform(np.eye(3), (0.0, 0.0, o.lift_height)) @ palm
            segments_q["lift"] = [np.r_[q, squeeze_hand] for q, _ in self._cartesian(palm, up, q_grasp, "lift")]
        motion = GraspMotion()
        t = 0.0
        for phase, waypoints in segments_q.items():
            path = self._time(np.stack(waypoints), phase)
            motion.segments.append(Segment(phase, path, t))
            t += path.duration
        if world is not None:
            self._check(motion, world)
        return motion

    # ---- pieces -------------------------------------------------------------------------------
    def _closing(self, f: float) -> float:
        """How far the hand has closed when the palm is fraction f along the approach: the fingers keep
        the pre-shape until `close_start`, then close in step with the palm."""
        s = self.options.close_start
        return float(np.clip((f - s) / (1.0 - s), 0.0, 1.0))

    def _approach(self, start: np.ndarray, pre_palm: np.ndarray, q_pre: np.ndarray, pre_hand: np.ndarray,
                  world: CollisionWorld | None) -> list[np.ndarray]:
        """Straight to the pre-grasp in joint space or, when that sweeps through something, via a point
        above it and straight down."""
        direct = [start, np.r_[q_pre, pre_hand]]
        if world is None:
            return direct
        at_pre = world.first_collision(self.arm.link_poses_batch(direct[1][None]))
        if at_pre is not None:  # every way there ends in it: refuse before any path's IK or checks
            hit = at_pre[1]
            raise PlanError(f"collision in the approach segment at the pre-grasp pose: link '{hit.link}' hits the "
                            f"{hit.other}", "approach", hit.link, f"hit the {hit.other} (approach)")
        first_error: PlanError | None = None
        for rise in (0.0, 0.15, 0.3):
            if rise == 0.0:
                waypoints = direct
            else:
                above = transform(np.eye(3), (0.0, 0.0, rise)) @ pre_palm
                try:
                    q_above = self._solve(above, start[: len(self.arm.arm)], "approach", "the point above the pre-grasp")
                    down = self._cartesian(above, pre_palm, q_above, "approach")
                except PlanError:
                    continue
                waypoints = [start, np.r_[q_above, pre_hand]] + [np.r_[q, pre_hand] for q, _ in down[1:]]
            trial = GraspMotion([Segment("approach", self._time(np.stack(waypoints), "approach"), 0.0)])
            try:
                self._check(trial, world)
                return waypoints
            except PlanError as err:
                first_error = first_error or err
        raise first_error or PlanError("approach segment: no collision-free path", "approach",
                                       kind="no collision-free path (approach)")

    def _measured_start(self, arm_q: np.ndarray, hand_q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The measured state, brought inside the limits: a squeeze against an object or a sensor can
        read a joint a little past its limit, and the plan must still start where the robot is."""
        arm_q, hand_q = np.asarray(arm_q, dtype=float), np.asarray(hand_q, dtype=float)
        arm, hand, tol = self.arm.arm, self.arm.hand, self.options.start_tolerance
        for q, group, what in ((arm_q, arm, "arm"), (hand_q, hand, "hand")):
            if q.shape != (len(group),) or not np.all(np.isfinite(q)):
                raise PlanError(f"the measured {what} state must be {len(group)} finite values, got shape {q.shape}")
            past = np.maximum(group.lower - q, q - group.upper)
            if np.any(past > tol):
                bad = {group.names[i]: round(float(past[i]), 3) for i in np.flatnonzero(past > tol)}
                raise PlanError(f"the measured {what} state is past its joint limits by more than {tol} rad "
                                f"(rad past): {bad}", "approach", kind="start past the joint limits")
        return np.clip(arm_q, arm.lower, arm.upper), np.clip(hand_q, hand.lower, hand.upper)

    def _hand_within_limits(self, q: np.ndarray, what: str) -> np.ndarray:
        q = np.asarray(q, dtype=float)
        hand = self.arm.hand
        if q.shape != (len(hand),) or not np.all(np.isfinite(q)):
            raise PlanError(f"{what} hand joints must be {len(hand)} finite values, got shape {q.shape}")
        if np.any(q < hand.lower - 1e-6) or np.any(q > hand.upper + 1e-6):
            bad = [hand.names[i] for i in np.flatnonzero((q < hand.lower - 1e-6) | (q > hand.upper + 1e-6))]
            raise PlanError(f"{what} hand joints outside their limits: {bad}", kind="hand joints outside their limits")
        return np.clip(q, hand.lower, hand.upper)

    def _solve(self, world_from_palm: np.ndarray, near: np.ndarray, segment: str, what: str) -> np.ndarray:
        result = self.ik.solve(world_from_palm, near)
        if not result.solved:
            raise PlanError(f"unreachable: {what} ({segment} segment): {result.reason}", segment, kind="out of reach")
        return result.q

    def _cartesian(self, start: np.ndarray, end: np.ndarray, q_start: np.ndarray, segment: str
                   ) -> list[tuple[np.ndarray, float]]:
        """IK along the straight line start -> end (same orientation), each step seeded by the last."""
        out = [(q_start, 0.0)]
        steps = max(1, self.options.cartesian_steps)
        for k in range(1, steps + 1):
            f = k / steps
            pose = end.copy()
            pose[:3, 3] = start[:3, 3] + f * (end[:3, 3] - start[:3, 3])
            q = self._solve(pose, out[-1][0], segment, f"the {segment} path at {100 * f:.0f}%")
            if np.max(np.abs(q - out[-1][0])) > 0.5:
                raise PlanError(f"the {segment} path flips the arm configuration at {100 * f:.0f}% "
                                f"(joint jump {np.max(np.abs(q - out[-1][0])):.2f} rad)", segment,
                                kind=f"flip the arm's configuration ({segment})")
            out.append((q, f))
        return out

    def _time(self, waypoints: np.ndarray, phase: str) -> TimedPath:
        o, arm, hand = self.options, self.arm.arm, self.arm.hand
        vmax = o.velocity_scale * np.r_[arm.max_velocity, hand.max_velocity]
        amax = np.r_[np.full(len(arm), o.arm_max_acceleration), np.full(len(hand), o.hand_max_acceleration)]
        lower, upper = np.r_[arm.lower, hand.lower], np.r_[arm.upper, hand.upper]
        bad = (waypoints < lower - 1e-6) | (waypoints > upper + 1e-6)
        if np.any(bad):
            names = arm.names + hand.names
            raise PlanError(f"{phase} segment: joints outside their limits: "
                            f"{sorted({names[j] for j in np.flatnonzero(bad.any(axis=0))})}", phase,
                            kind=f"joint limits ({phase})")
        minimum = {"pregrasp": o.pregrasp_hold_s, "squeeze": o.squeeze_min_s}.get(phase, 0.1)
        return time_parameterize(np.clip(waypoints, lower, upper), vmax, amax, lower, upper, dt=o.dt,
                                 min_duration=minimum)

    def _check(self, motion: GraspMotion, world: CollisionWorld) -> None:
        hand_links = frozenset(link.name for link in LEAP_RIGHT.links)
        for seg in motion.segments:
            q, progress = self._check_samples(seg.path, self.options.check_step)
            exempt = hand_links if seg.phase in _CONTACT_PHASES else frozenset()
            found = world.first_collision(self.arm.link_poses_batch(q), exempt)
            if found is not None:
                i, hit = found
                raise PlanError(f"collision in the {seg.phase} segment at {100 * progress[i]:.0f}%: link "
                                f"'{hit.link}' hits the {hit.other}", seg.phase, hit.link,
                                f"hit the {hit.other} ({seg.phase})")

    @staticmethod
    def _check_samples(path: TimedPath, step: float) -> tuple[np.ndarray, np.ndarray]:
        """(configurations (S, 22), their fractions of the segment's duration): the path's samples, and between
        two samples as many evenly spaced ones as keep every joint's step under `step` (sampling finer where
        joints move fast)."""
        q, times = path.positions, path.times
        duration = max(path.duration, 1e-9)
        counts = np.ceil(np.max(np.abs(np.diff(q, axis=0)), axis=1, initial=0.0) / step).astype(int)
        start = np.repeat(np.arange(len(q) - 1), counts)  # each sample's interval q[i] -> q[i + 1]
        first = np.repeat(np.cumsum(counts) - counts, counts)
        f = (np.arange(len(start)) - first + 1) / np.repeat(counts, counts)  # 1/c, 2/c, .., 1 along each interval
        configs = q[start] + f[:, None] * (q[start + 1] - q[start])
        fractions = (times[start] + f * (times[start + 1] - times[start])) / duration
        return np.concatenate([q[:1], configs]), np.r_[times[0] / duration, fractions]
