"""Joint trajectories as a joint_trajectory_controller runs them.

`plan_trajectory` validates a trajectory against a joint group and the current
state (rejecting it with a reason, never moving), then `PlannedTrajectory`
samples it: linear segments where points carry positions only, cubic Hermite
where they carry velocities, quintic where they also carry accelerations.
The current state is the first knot, at time 0.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from afforddex_core.robots.joints import JointGroup

_SAMPLES_PER_SEGMENT = 32
_LIMIT_TOL = 1e-9
_VELOCITY_TOL = 1e-6  # relative
JUMP_TOLERANCE = 1e-3  # rad; a point at t=0 may differ this much from the current state


class TrajectoryRejected(ValueError):
    """The trajectory was refused; the message says why. Nothing moved."""


@dataclass(frozen=True)
class TrajectoryPoint:
    """One waypoint, `time` seconds after the trajectory's start."""

    time: float
    positions: Sequence[float]
    velocities: Sequence[float] = ()
    accelerations: Sequence[float] = ()


@dataclass(frozen=True)
class JointTrajectory:
    joint_names: Sequence[str]
    points: Sequence[TrajectoryPoint]


@dataclass
class PlannedTrajectory:
    """A validated trajectory in the joint group's order, ready to sample."""

    times: np.ndarray  # (K+1,), times[0] = 0 is the start state
    positions: np.ndarray  # (K+1, J)
    velocities: np.ndarray  # (K+1, J)
    accelerations: np.ndarray  # (K+1, J)
    kinds: list[str] = field(default_factory=list)  # per segment: linear | cubic | quintic

    @property
    def duration(self) -> float:
        return float(self.times[-1])

    @property
    def final_positions(self) -> np.ndarray:
        return self.positions[-1].copy()

    def sample(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """Positions and velocities at t seconds after the start (held after the end)."""
        if t <= 0.0:
            return self.positions[0].copy(), self.velocities[0].copy()
        if t >= self.duration:
            return self.positions[-1].copy(), np.zeros_like(self.positions[-1])
        k = int(np.searchsorted(self.times, t, side="right")) - 1
        return _segment(self, k, t - self.times[k])


def _segment(p: PlannedTrajectory, k: int, s: float | np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Positions and velocities s seconds into segment k; s may be a column (S, 1) of times, giving (S, J)."""
    dt = p.times[k + 1] - p.times[k]
    q0, q1 = p.positions[k], p.positions[k + 1]
    kind = p.kinds[k]
    if kind == "linear":
        return q0 + (q1 - q0) * (s / dt), (q1 - q0) / dt + 0.0 * s  # + 0 s: one velocity row per time in s
    v0, v1 = p.velocities[k], p.velocities[k + 1]
    if kind == "cubic":
        a2 = (3.0 * (q1 - q0) / dt - 2.0 * v0 - v1) / dt
        a3 = (2.0 * (q0 - q1) / dt + v0 + v1) / dt**2
        return q0 + v0 * s + a2 * s**2 + a3 * s**3, v0 + 2.0 * a2 * s + 3.0 * a3 * s**2
    acc0, acc1 = p.accelerations[k], p.accelerations[k + 1]
    h = q1 - q0
    c3 = (20 * h - (8 * v1 + 12 * v0) * dt - (3 * acc0 - acc1) * dt**2) / (2 * dt**3)
    c4 = (-30 * h + (14 * v1 + 16 * v0) * dt + (3 * acc0 - 2 * acc1) * dt**2) / (2 * dt**4)
    c5 = (12 * h - 6 * (v1 + v0) * dt + (acc1 - acc0) * dt**2) / (2 * dt**5)
    q = q0 + v0 * s + 0.5 * acc0 * s**2 + c3 * s**3 + c4 * s**4 + c5 * s**5
    v = v0 + acc0 * s + 3 * c3 * s**2 + 4 * c4 * s**3 + 5 * c5 * s**4
    return q, v


def _vector(values: Sequence[float], n: int, what: str, index: int) -> np.ndarray | None:
    if len(values) == 0:
        return None
    if len(values) != n:
        raise TrajectoryRejected(f"point {index}: {what} has {len(values)} values for {n} joints")
    arr = np.asarray(values, dtype=float)
    if not np.all(np.isfinite(arr)):
        raise TrajectoryRejected(f"point {index}: {what} contains NaN or inf")
    return arr


def plan_trajectory(
    trajectory: JointTrajectory,
    group: JointGroup,
    start_positions: np.ndarray,
    start_velocities: np.ndarray | None = None,
) -> PlannedTrajectory:
    """Validate `trajectory` from the current state; raise TrajectoryRejected with the reason."""
    names = list(trajectory.joint_names)
    if not names:
        raise TrajectoryRejected("trajectory has no joint names")
    if len(set(names)) != len(names):
        raise TrajectoryRejected(f"duplicate joint names in {names}")
    unknown = [n for n in names if n not in group.names]
    if unknown:
        raise TrajectoryRejected(f"unknown joints {unknown}; this controller has {list(group.names)}")
    missing = [n for n in group.names if n not in names]
    if missing:
        raise TrajectoryRejected(f"missing joints {missing}; partial goals are not allowed")
    if not trajectory.points:
        raise TrajectoryRejected("trajectory has no points")
    order = [names.index(n) for n in group.names]  # message column for each group joint
    n = len(names)
    q_start = np.asarray(start_positions, dtype=float)
    v_start = np.zeros(len(group)) if start_velocities is None else np.asarray(start_velocities, dtype=float)
    times, qs, vs, accs, kinds = [0.0], [q_start], [v_start], [np.zeros(len(group))], []
    for i, pt in enumerate(trajectory.points):
        t = float(pt.time)
        if not np.isfinite(t) or t < 0.0:
            raise TrajectoryRejected(f"point {i}: time_from_start {t} is negative or not finite")
        if i > 0 and t <= times[-1]:
            raise TrajectoryRejected(
                f"point {i}: time_from_start {t:.6f} s is not after point {i - 1}'s {times[-1]:.6f} s"
            )
        q = _vector(pt.positions, n, "positions", i)
        if q is None:
            raise TrajectoryRejected(f"point {i}: positions are empty")
        v = _vector(pt.velocities, n, "velocities", i)
        a = _vector(pt.accelerations, n, "accelerations", i)
        q = q[order]
        outside = group.outside_limits(q, _LIMIT_TOL)
        if outside:
            j = group.names.index(outside[0])
            raise TrajectoryRejected(
                f"point {i}: {outside[0]} = {q[j]:.4f} rad is outside [{group.lower[j]:.4f}, {group.upper[j]:.4f}]"
            )
        if v is not None:
            v = v[order]
            fast = np.flatnonzero(np.abs(v) > group.max_velocity * (1 + _VELOCITY_TOL))
            if fast.size:
                j = int(fast[0])
                raise TrajectoryRejected(
                    f"point {i}: {group.names[j]} velocity {v[j]:.4f} rad/s exceeds the limit {group.max_velocity[j]:.4f}"
                )
        if t == 0.0:
            jump = float(np.max(np.abs(q - q_start)))
            if jump > JUMP_TOLERANCE:
                raise TrajectoryRejected(
                    f"point {i} at time 0 is {jump:.4f} rad from the current state; give it a time_from_start > 0"
                )
            q_start = q
            qs[0] = q  # the start knot becomes the point itself
            continue
        kinds.append("linear" if v is None else ("cubic" if a is None else "quintic"))
        times.append(t)
        qs.append(q)
        vs.append(np.zeros(len(group)) if v is None else v)
        accs.append(np.zeros(len(group)) if a is None else a[order])
    planned = PlannedTrajectory(np.array(times), np.array(qs), np.array(vs), np.array(accs), kinds)
    _check_path(planned, group)
    return planned


def _check_path(p: PlannedTrajectory, group: JointGroup) -> None:
    """Reject a trajectory whose interpolated path leaves the position or velocity limits."""
    v_max = group.max_velocity * (1 + _VELOCITY_TOL)
    for k in range(len(p.kinds)):
        dt = p.times[k + 1] - p.times[k]
        q, v = _segment(p, k, np.linspace(0.0, dt, _SAMPLES_PER_SEGMENT)[:, None])  # all samples at once
        fast = np.abs(v) > v_max
        if fast.any():
            j = int(np.flatnonzero(fast.any(axis=0))[0])
            raise TrajectoryRejected(
                f"segment {k} (to point {k}): {group.names[j]} needs {float(np.abs(v[:, j]).max()):.4f} rad/s, "
                f"above its limit {group.max_velocity[j]:.4f}"
            )
        outside = group.outside_limits(q, 1e-6)
        if outside:
            raise TrajectoryRejected(f"segment {k}: the interpolated path takes {outside[0]} outside its limits")
