"""`afforddex plan` and `afforddex bench plan`: the planner from the command line."""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

import typer

from afforddex_ros.cli_benchmark import bench_stages
from afforddex_ros.cli_outputs import check_output

if TYPE_CHECKING:
    from afforddex_core.planner import PlannedGrasp

bench_app = typer.Typer(no_args_is_help=True, help="Benchmarks that print figures.")
bench_app.command("stages")(bench_stages)


COMPILE_HELP = ("torch.compile the GFM's network and the optimisation's steps: about 1 s less per plan on 2 "
                "CPU cores, after a first call that compiles for about a minute")


def _planner(afm: Path | None, gfm: Path | None, iterations: int, afm_steps: int, gfm_steps: int, seed: int,
             table_z: float | None = 0.0, compiled: bool = False, gfm_temperature: float | None = None,
             reachability=None, fixtures: str | None = None):
    import dataclasses

    from afforddex_core.planner import GraspPlanner, PlannerConfig

    cfg = PlannerConfig(afm_steps=afm_steps, gfm_steps=gfm_steps, seed=seed, compiled=compiled,
                        gfm_temperature=gfm_temperature, fixtures=fixtures)
    cfg = dataclasses.replace(cfg, optimize=dataclasses.replace(cfg.optimize, iterations=iterations, table_z=table_z))
    return GraspPlanner(afm, gfm, cfg, reachability=reachability)


def _arm_check(base_pose: str, table_z: float | None):
    """The grasp_generation node's execution check for an arm base at 'x,y,z,roll,pitch,yaw'; ValueError if bad."""
    from afforddex_core.arm.arm_model import ArmModel
    from afforddex_core.arm.collision import Table
    from afforddex_core.arm.reachability import ArmReachability
    from afforddex_core.geometry.rotations import xyz_rpy_to_matrix

    try:
        values = [float(v) for v in base_pose.split(",")]
    except ValueError:
        values = []
    if len(values) != 6 or not all(math.isfinite(v) for v in values):
        raise ValueError(f"--base-pose must be six comma-separated numbers x,y,z,roll,pitch,yaw, got {base_pose!r}")
    return ArmReachability(ArmModel(base=xyz_rpy_to_matrix(values)),
                           table=None if table_z is None else Table(top_z=table_z))


def plan(
    cloud: Path = typer.Option(..., help="scene cloud: .npy (N x 3), .npz (points), .ply, .pcd, or a recorded bag "
                               "folder (its last PointCloud2); world frame, z up"),
    cloud_topic: str = typer.Option(None, help="the bag's cloud topic (default: /afforddex/scene_cloud, or the bag's "
                                    "only PointCloud2 topic)"),
    command: str = typer.Option(..., help='what to do, e.g. "use the mug by its handle"'),
    grasps: int = typer.Option(8, min=1, max=256, help="how many grasps"),
    png: Path = typer.Option(Path("plan.png"), help="where to draw the affordance and the best grasps"),
    json_out: Path = typer.Option(None, "--json", help="also write the grasps as JSON"),
    save: Path = typer.Option(None, help="also write the plan (.npz) for `afforddex view`"),
    afm: Path = typer.Option(None, help="AFM checkpoint (default: the shipped one)"),
    gfm: Path = typer.Option(None, help="GFM checkpoint (default: the shipped one)"),
    iterations: int = typer.Option(200, min=0, help="optimisation iterations"),
    seed: int = typer.Option(0),
    table_top_z: float = typer.Option(0.0, help="z of the table top in the cloud's frame (m): hands stay above it"),
    no_table: bool = typer.Option(False, "--no-table", help="no table below the object (drops the table term)"),
    compiled: bool = typer.Option(False, "--compile", help=COMPILE_HELP),
    gfm_temperature: float = typer.Option(None, min=0.0, help="the grasp flow's starting-noise scale (default: "
                                          "the checkpoint's; the shipped GFM's 0.5; 1: the training prior)"),
    base_pose: str = typer.Option(None, help="the arm base in the cloud's frame, 'x,y,z,roll,pitch,yaw' (m, rad; the "
                                  "demo's: -0.55,0,0,0,0,0): rank with the grasp_generation node's execution check, "
                                  "each grasp's arm motion planned from home against the table and the cloud"),
    fixtures: str = typer.Option(None, help="the known fixtures whose points get no affordance: all, none, or some "
                                 "of base,holder,stand (default: the AFM file's; the shipped AFM's: all)"),
) -> None:
    """Plan grasps for a command on a cloud; print them and draw a PNG."""
    from afforddex_core.perception.cloud_files import read_cloud
    from afforddex_core.planner import PlanningError
    from afforddex_core.render.plan_png import plan_png

    try:
        for option, path in (("--png", png), ("--json", json_out), ("--save", save)):
            check_output(option, path)  # before the planning work, not after it
        if not math.isfinite(table_top_z):
            raise ValueError(f"--table-top-z must be a finite height (m), got {table_top_z}")
        reach = None if base_pose is None else _arm_check(base_pose, None if no_table else table_top_z)
        points = read_cloud(cloud, cloud_topic)
        planner = _planner(afm, gfm, iterations, 10, 20, seed, None if no_table else table_top_z, compiled,
                           gfm_temperature, reach, fixtures)
        result = planner.plan(points, command=command, num_grasps=grasps)
    except (PlanningError, ValueError, FileNotFoundError) as err:
        typer.echo(f"error: {err}", err=True)
        raise typer.Exit(2) from err
    ins = result.instruction
    typer.echo(f"instruction: {ins.sentence}  (category {ins.category}, part {ins.part}, "
               f"direction {ins.direction or '-'})")
    for note in result.limitations:
        typer.echo(f"note: {note}")
    typer.echo("timings: " + ", ".join(f"{k} {v:.3f} s" for k, v in result.timings.items()))
    if not result.success:
        typer.echo(f"no grasps: {result.message}", err=True)
        raise typer.Exit(1)
    typer.echo(f"{'rank':>4} {'score':>7} {'pen mm':>7} {'aff':>5}  position (m)")
    for i, g in enumerate(result.grasps):
        x, y, z = g.grasp.translation
        verdict = "" if g.reachable is None else ("  executable" if g.reachable else f"  not executable: {g.execution_note}")
        typer.echo(f"{i + 1:>4} {g.score:7.3f} {g.max_penetration * 1e3:7.2f} {g.affordance_contact:5.2f}  "
                   f"({x:.3f}, {y:.3f}, {z:.3f}){verdict}")
    hands = [(g.grasp.rotation, g.grasp.translation, g.grasp.joints) for g in result.grasps]
    written = [_write(png, lambda: plan_png(png, result.points, result.affordance, hands, planner.hand, ins.sentence))]
    if save is not None:
        from afforddex_core.viewer.plan_file import plan_from_hands, save_plan

        written.append(_write(save, lambda: save_plan(save, plan_from_hands(
            result.points, result.affordance, hands, [g.score for g in result.grasps], ins.sentence)),
            f" (afforddex view {save})"))
    if json_out is not None:
        written.append(_write(json_out, lambda: json_out.write_text(_grasps_json(result.grasps))))
    if not all(written):
        raise typer.Exit(2)


def _write(path: Path, write: Callable[[], object], note: str = "") -> bool:
    """Run `write`; say what was written, or why not (the other outputs are still written)."""
    try:
        write()
    except OSError as err:
        typer.echo(f"error: could not write {path}: {err}", err=True)
        return False
    typer.echo(f"wrote {path}{note}")
    return True


def _grasps_json(grasps: list[PlannedGrasp]) -> str:
    return json.dumps([{
        "hand": g.grasp.hand, "rotation": g.grasp.rotation.tolist(), "translation": g.grasp.translation.tolist(),
        "joint_names": list(g.grasp.joint_names), "joint_positions": g.grasp.joints.tolist(),
        "pregrasp_joint_positions": g.pregrasp_joints.tolist(), "score": g.score,
        "max_penetration": g.max_penetration, "affordance_contact": g.affordance_contact,
        "executable": g.reachable, "execution_note": g.execution_note, "execution_kind": g.execution_kind}
        for g in grasps], indent=1)


@bench_app.command("plan")
def bench_plan(
    calls: int = typer.Option(20, min=1, help="timed PlanGrasp calls"),
    grasps: int = typer.Option(8, min=1), points: int = typer.Option(4096, min=256),
    afm_steps: int = typer.Option(10, min=1), gfm_steps: int = typer.Option(20, min=1),
    iterations: int = typer.Option(200, min=0),
    afm: Path = typer.Option(None), gfm: Path = typer.Option(None),
    compiled: bool = typer.Option(False, "--compile", help=COMPILE_HELP + " (the warm-up call)"),
    check_motion: bool = typer.Option(False, "--check-motion", help="rank with the grasp_generation node's execution "
                                      "check (check_motion: each grasp's arm motion planned from home against the "
                                      "table and the cloud), the arm's base 55 cm behind the mug as in the demo"),
) -> None:
    """Time the planner (in process, as the PlanGrasp service runs it) per stage: median and p90."""
    from afforddex_core.planner_benchmark import arm_behind_the_mug, run

    reach = arm_behind_the_mug() if check_motion else None
    for line in run(_planner(afm, gfm, iterations, afm_steps, gfm_steps, 0, compiled=compiled, reachability=reach),
                    calls, grasps, points):
        typer.echo(line)
