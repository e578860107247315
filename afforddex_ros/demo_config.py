"""The end-to-end demo's settings (light to import: the CLI takes its option defaults from here)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from afforddex_core.perception.demo_command import DEMO_COMMAND


@dataclass(frozen=True)
class DemoConfig:
    command: str = DEMO_COMMAND
    out: Path = Path("demo_output")  # each run writes a new folder under it
    # asked of PlanGrasp, which ranks the ones the arm can execute first (on the demo's cloud about 2 in 3);
    # many, so that several good ones are among them
    grasps: int = 32
    # grasps executed at most (refused ones do not count); the twin is set again after each that fails. On the
    # demo's cloud about one executed grasp in three lifts the mug in the twin (benchmark/trials/demo_hold_rate)
    attempts: int = 8
    startup_s: float = 180.0  # the suite's services and the twin's states must be up within this
    step_s: float = 120.0  # the longest any one step (capture, plan, one execution) may take
    isolate: bool = True  # an isolated localhost-only ROS domain
