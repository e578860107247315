"""Time-parameterising a joint-space path within velocity and acceleration limits.

The path runs through waypoints (a natural cubic spline in chord length, or straight
lines when the spline would leave the joint limits); a quintic (minimum-jerk) time
scaling s(t) starts and ends at rest. The duration is the smallest that keeps every
sampled velocity and acceleration within the limits.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline

_DENSE = 400
_SIGMA_D_MAX = 1.875  # max of d/dtau (10 tau^3 - 15 tau^4 + 6 tau^5)


@dataclass(frozen=True)
class TimedPath:
    times: np.ndarray  # (N,) from 0, strictly increasing
    positions: np.ndarray  # (N, J)
    velocities: np.ndarray  # (N, J)
    accelerations: np.ndarray  # (N, J)

    @property
    def duration(self) -> float:
        return float(self.times[-1])


def _sigma(tau: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    return (10 * tau**3 - 15 * tau**4 + 6 * tau**5, 30 * tau**2 - 60 * tau**3 + 30 * tau**4,
            60 * tau - 180 * tau**2 + 120 * tau**3)


class _Path:
    """q(s), q'(s), q''(s) for s in [0, 1] through the waypoints."""

    def __init__(self, waypoints: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> None:
        self.w = waypoints
        chord = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(waypoints, axis=0), axis=1))]
        self.knots = chord / chord[-1] if chord[-1] > 0 else np.linspace(0.0, 1.0, len(waypoints))
        self.spline = None
        if len(waypoints) >= 3:
            spline = CubicSpline(self.knots, waypoints, bc_type="natural")
            dense = spline(np.linspace(0.0, 1.0, _DENSE))
            if np.all(dense >= lower - 1e-9) and np.all(dense <= upper + 1e-9):
                self.spline = spline

    def __call__(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        if self.spline is not None:
            return self.spline(s), self.spline(s, 1), self.spline(s, 2)
        k = np.clip(np.searchsorted(self.knots, s, side="right") - 1, 0, len(self.knots) - 2)
        span = self.knots[k + 1] - self.knots[k]
        frac = (s - self.knots[k]) / span
        d = (self.w[k + 1] - self.w[k]) / span[:, None]
        return self.w[k] + d * (frac[:, None] * span[:, None]), d, np.zeros_like(d)


def time_parameterize(waypoints: np.ndarray, max_velocity: np.ndarray, max_acceleration: np.ndarray,
                      lower: np.ndarray, upper: np.ndarray, dt: float = 0.02, min_duration: float = 0.1) -> TimedPath:
    """Sample the path every `dt` seconds (and at its end), at rest at both ends."""
    w = np.asarray(waypoints, dtype=float)
    if w.ndim != 2 or len(w) < 2:
        raise ValueError("a path needs at least two waypoints")
    if len(w) > 2 and np.allclose(w, w[0]):
        w = w[[0, -1]]
    path = _Path(w, lower, upper)
    if path.spline is None and len(w) > 2:  # straight pieces, each from rest to rest
        parts = [time_parameterize(w[i:i + 2], max_velocity, max_acceleration, lower, upper, dt, min_duration)
                 for i in range(len(w) - 1)]
        return _concatenate(parts)
    tau = np.linspace(0.0, 1.0, _DENSE)
    sig, dsig, ddsig = _sigma(tau)
    _, dq, ddq = path(sig)
    v_need = np.max(np.abs(dq) * dsig[:, None] / max_velocity)
    a_need = np.max(np.abs(ddq * dsig[:, None] ** 2 + dq * ddsig[:, None]) / max_acceleration)
    duration = max(min_duration, 1.02 * max(v_need, np.sqrt(a_need)))
    if np.max(np.abs(w[-1] - w[0])) < 1e-12 and len(w) == 2:
        duration = min_duration
    steps = max(1, int(np.ceil(duration / dt)))
    times = np.linspace(0.0, duration, steps + 1)
    sig, dsig, ddsig = _sigma(times / duration)
    q, dq, ddq = path(sig)
    q[0], q[-1] = w[0], w[-1]
    vel = dq * (dsig / duration)[:, None]
    acc = ddq * (dsig / duration)[:, None] ** 2 + dq * (ddsig / duration**2)[:, None]
    return TimedPath(times, np.clip(q, lower, upper), vel, acc)


def _concatenate(parts: list[TimedPath]) -> TimedPath:
    times, qs, vs, accs = [parts[0].times], [parts[0].positions], [parts[0].velocities], [parts[0].accelerations]
    offset = parts[0].duration
    for p in parts[1:]:
        times.append(p.times[1:] + offset)
        qs.append(p.positions[1:])
        vs.append(p.velocities[1:])
        accs.append(p.accelerations[1:])
        offset += p.duration
    return TimedPath(np.concatenate(times), np.concatenate(qs), np.concatenate(vs), np.concatenate(accs))
