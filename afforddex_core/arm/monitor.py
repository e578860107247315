"""Watching an executing grasp motion: tracking error, silent drivers, completion."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from afforddex_core.arm.grasp_plan import GraspMotion


@dataclass(frozen=True)
class MonitorConfig:
    tracking_tolerance: float = 0.15  # rad, arm joints, against the plan at the state's time
    silence_timeout: float = 0.5  # s without a state from a driver
    final_tolerance: float = 0.02  # rad, arm at the end of the motion
    settle_timeout: float = 3.0  # s after the motion's end to reach the final point


@dataclass(frozen=True)
class Verdict:
    status: str  # running | done | abort
    reason: str
    phase: str
    progress: float  # 0..1
    tracking_error: float  # rad, the latest


class ExecutionMonitor:
    """Times are seconds on one clock; `start` is when the motion's first point is due."""

    def __init__(self, motion: GraspMotion, start: float, config: MonitorConfig = MonitorConfig()) -> None:
        self.motion = motion
        self.start = start
        self.config = config
        self.times, q, _ = motion.samples()
        self.arm = q[:, : motion.arm_joints]
        self.hand = q[:, motion.arm_joints:]
        self.max_tracking_error = 0.0

    def planned(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """Arm and hand positions the plan wants `t` seconds after the start (held outside)."""
        t = float(np.clip(t, 0.0, self.times[-1]))
        arm = np.array([np.interp(t, self.times, self.arm[:, j]) for j in range(self.arm.shape[1])])
        hand = np.array([np.interp(t, self.times, self.hand[:, j]) for j in range(self.hand.shape[1])])
        return arm, hand

    def check(self, now: float, arm_q: np.ndarray | None, arm_stamp: float | None, arm_received: float | None,
              hand_received: float | None) -> Verdict:
        t = now - self.start
        duration = self.motion.duration
        phase = self.motion.phase_at(t) if t >= 0 else "approach"
        progress = float(np.clip(t / duration, 0.0, 1.0)) if duration > 0 else 1.0
        cfg = self.config
        for name, received in (("arm", arm_received), ("hand", hand_received)):
            if received is None or now - received > cfg.silence_timeout:
                silent = "no state yet" if received is None else f"no state for {now - received:.2f} s"
                return Verdict("abort", f"the {name} driver is silent ({silent})", phase, progress, 0.0)
        error = 0.0
        if arm_q is not None and arm_stamp is not None:
            expected, _ = self.planned(arm_stamp - self.start)
            error = float(np.max(np.abs(np.asarray(arm_q) - expected)))
            self.max_tracking_error = max(self.max_tracking_error, error)
            if error > cfg.tracking_tolerance:
                return Verdict("abort", f"arm tracking error {error:.3f} rad exceeds {cfg.tracking_tolerance:.3f} rad "
                                        f"in the {phase} phase", phase, progress, error)
        if t >= duration:
            final, _ = self.planned(duration)
            settled = arm_q is not None and float(np.max(np.abs(np.asarray(arm_q) - final))) <= cfg.final_tolerance
            if settled:
                return Verdict("done", "motion complete", "done", 1.0, error)
            if t > duration + cfg.settle_timeout:
                return Verdict("abort", f"the arm did not reach the final point within {cfg.settle_timeout:.1f} s",
                               phase, 1.0, error)
        return Verdict("running", "", phase, progress, error)
