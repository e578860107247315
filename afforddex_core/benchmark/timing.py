"""Stage timings of the learning pipeline, like the paper's supplement timing table: AFM, GFM with flow
matching, GFM with DDPM and with DDIM (the same network, another objective), and the optimisation; and
latency against the number of cloud points and of grasps.

Network time does not depend on the weights: without a trained DDPM checkpoint the DDPM and DDIM rows use
an untrained network of the same size (said in the table)."""

from __future__ import annotations

import dataclasses
import json
import statistics
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import torch

from afforddex_core.affordance.afm import AffordanceFlow
from afforddex_core.benchmark.charts import line_chart
from afforddex_core.grasp.encoding import GraspCoder
from afforddex_core.grasp.gfm import GraspFlow
from afforddex_core.grasp.optimize import OptimizeConfig, optimize_grasps
from afforddex_core.hand.config import load_hand_config
from afforddex_core.hand.model import HandModel
from afforddex_core.intention.instruction import DIRECTIONS
from afforddex_core.planner_benchmark import mug_cloud

SENTENCE = "use the mug by its handle"
CATEGORY = "mug"  # SENTENCE's, for an AFM that reads it with the category masked (as the planner gives it)


@dataclass(frozen=True)
class TimingConfig:
    points: int = 4096
    grasps: int = 8
    afm_steps: int = 10
    gfm_steps: int = 20
    ddim_steps: int = 20
    iterations: int = 200
    repeats: int = 5


def median_seconds(fn: Callable[[], object], repeats: int) -> float:
    fn()  # warm-up
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


class StageTimer:
    def __init__(self, afm: AffordanceFlow, gfm: GraspFlow, ddpm: GraspFlow | None, text: torch.Tensor,
                 afm_text: torch.Tensor | None = None) -> None:
        """`text`: the sentence's features for the GFMs; `afm_text`: as the AFM reads it (default `text`)."""
        self.afm, self.gfm, self.text = afm, gfm, text
        self.afm_text = text if afm_text is None else afm_text
        self.ddpm_trained = ddpm is not None
        self.ddpm = ddpm or GraspFlow(dataclasses.replace(gfm.cfg, objective="ddpm")).eval()
        self.hand = HandModel(dataclasses.replace(load_hand_config("leap_right"), surface_points=512))  # the planner's
        self.coder = GraspCoder(self.hand.lower, self.hand.upper)
        self.direction = torch.zeros(1, len(DIRECTIONS))

    def stages(self, cfg: TimingConfig, only_pipeline: bool = False) -> dict[str, float]:
        """Median seconds of each stage for one request of cfg.grasps grasps on a cfg.points cloud
        (only_pipeline: just ours, keyed afm, gfm, optimise)."""
        cloud = torch.from_numpy(mug_cloud(cfg.points, 0))[None]
        gen = torch.Generator().manual_seed(0)

        def afm() -> torch.Tensor:  # the normals estimate (for an AFM that takes them) timed with it, as planned
            return self.afm.predict(cloud, self.afm_text, self.direction, cfg.afm_steps, gen,
                                    normals=self.afm.cloud_normals(cloud))

        affordance = afm()[0]
        idx = torch.linspace(0, cfg.points - 1, 512).round().long()
        sub, sub_aff = cloud[:, idx], affordance[None, idx]

        def sample(net: GraspFlow, sampler: str, steps: int):
            return net.sample(sub, sub_aff, self.text, self.direction, cfg.grasps, steps, gen, sampler=sampler)

        x, origin = sample(self.gfm, "euler", cfg.gfm_steps)
        grasps = self.coder.decode(x, origin)
        ocfg = dataclasses.replace(OptimizeConfig(), iterations=cfg.iterations)
        if only_pipeline:
            return {"afm": median_seconds(afm, cfg.repeats),
                    "gfm": median_seconds(lambda: sample(self.gfm, "euler", cfg.gfm_steps), cfg.repeats),
                    "optimise": median_seconds(lambda: optimize_grasps(self.hand, *grasps, cloud[0], affordance, ocfg),
                                               max(1, cfg.repeats // 2))}
        return {
            f"AFM ({cfg.afm_steps} steps)": median_seconds(afm, cfg.repeats),
            f"GFM, flow matching ({cfg.gfm_steps} steps)": median_seconds(
                lambda: sample(self.gfm, "euler", cfg.gfm_steps), cfg.repeats),
            f"GFM, DDPM ({self.ddpm.cfg.levels} steps)": median_seconds(
                lambda: sample(self.ddpm, "ddpm", 0), cfg.repeats),
            f"GFM, DDIM ({cfg.ddim_steps} steps)": median_seconds(
                lambda: sample(self.ddpm, "ddim", cfg.ddim_steps), cfg.repeats),
            f"GFM, DDPM at flow matching's {cfg.gfm_steps} network calls (DDIM schedule, for the per-step cost)":
                median_seconds(lambda: sample(self.ddpm, "ddim", cfg.gfm_steps), cfg.repeats),
            f"optimisation ({cfg.iterations} iterations)": median_seconds(
                lambda: optimize_grasps(self.hand, *grasps, cloud[0], affordance, ocfg), max(1, cfg.repeats // 2)),
        }


def sweep(timer: StageTimer, cfg: TimingConfig, name: str, values: list[int]) -> dict[str, list[float]]:
    """Median seconds of AFM, GFM (flow matching) and the optimisation as `name` (points | grasps) varies."""
    series: dict[str, list[float]] = {"AFM": [], "GFM": [], "optimisation": [], "total": []}
    for v in values:
        st = timer.stages(dataclasses.replace(cfg, **{name: v}), only_pipeline=True)
        for stage, key in (("AFM", "afm"), ("GFM", "gfm"), ("optimisation", "optimise")):
            series[stage].append(st[key])
        series["total"].append(st["afm"] + st["gfm"] + st["optimise"])
    return series


def write_timing(timer: StageTimer, cfg: TimingConfig, sizes: list[int], counts: list[int],
                 out: Path) -> tuple[list[str], list[Path]]:
    """The stage table and both latency sweeps: timing.md, timing.json and two plots in `out`."""
    stages = timer.stages(cfg)
    lines = [f"# Stage timings ({torch.get_num_threads()} CPU threads; {cfg.grasps} grasps, {cfg.points}-point "
             f"cloud, median of {cfg.repeats})", "", "| stage | median s |", "|---|---|"]
    lines += [f"| {name} | {s:.3f} |" for name, s in stages.items()]
    if not timer.ddpm_trained:
        lines += ["", "DDPM and DDIM rows: an untrained network of the same size (time does not depend on weights)."]
    sweeps = {"points": (sizes, sweep(timer, cfg, "points", sizes)), "grasps": (counts, sweep(timer, cfg, "grasps", counts))}
    files = [out / "timing.md", out / "timing.json"]
    for name, (xs, series) in sweeps.items():
        other = f"{cfg.grasps} grasps" if name == "points" else f"{cfg.points} points"
        files.append(line_chart(xs, series, name, out / f"latency_{name}.png", f"latency against {name} ({other})"))
        lines += ["", f"Latency (median s) against {name} ({other}):", "", f"| {name} | " + " | ".join(series) + " |",
                  "|---" * (len(series) + 1) + "|"]
        lines += [f"| {x} | " + " | ".join(f"{series[s][i]:.3f}" for s in series) + " |" for i, x in enumerate(xs)]
    (out / "timing.md").write_text("\n".join(lines) + "\n")
    (out / "timing.json").write_text(json.dumps({"threads": torch.get_num_threads(), "stages": stages,
                                                 "ddpm_trained": timer.ddpm_trained,
                                                 **{f"by_{n}": {n: xs, **series} for n, (xs, series) in sweeps.items()}},
                                                indent=1))
    return lines, files
