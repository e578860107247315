"""The `afforddex` command."""

from __future__ import annotations

import signal
import sys
from pathlib import Path

import typer

from afforddex_core import __version__
from afforddex_ros.cli_data import data_app
from afforddex_ros.cli_eval import eval_app
from afforddex_ros.cli_plan import bench_app, plan
from afforddex_ros.cli_train import ensemble_afm, train
from afforddex_ros.cli_tune import calibrate_afm, calibrate_gfm, combine_tunings, tune_afm
from afforddex_ros.demo_config import DemoConfig

app = typer.Typer(add_completion=False, no_args_is_help=True, help="AffordDex: language-guided dexterous grasping.")
app.add_typer(eval_app, name="eval")
app.add_typer(data_app, name="data")
app.command("train")(train)
app.command("ensemble-afm")(ensemble_afm)
app.command("tune-afm")(tune_afm)
app.command("combine-tunings")(combine_tunings)
app.command("calibrate-afm")(calibrate_afm)
app.command("calibrate-gfm")(calibrate_gfm)
app.add_typer(bench_app, name="bench")
app.command("plan")(plan)


@app.command()
def launch(
    file: Path = typer.Argument(..., help="YAML launch description (see afforddex_core/launch/description.py)"),
    arguments: list[str] = typer.Argument(None, help="launch arguments as name:=value, e.g. hardware:=twin"),
    grace_s: float = typer.Option(5.0, help="Seconds to wait after each stop signal before escalating"),
) -> None:
    """Start every node of a launch file as its own process; Ctrl-C stops them all."""
    from afforddex_core.launch import Launcher, LaunchFileError, load_launch_file

    try:
        bad = [a for a in arguments or [] if ":=" not in a]
        if bad:
            raise LaunchFileError(f"launch arguments must look like name:=value, got {bad}")
        desc = load_launch_file(file, dict(a.split(":=", 1) for a in arguments or []))
    except LaunchFileError as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(2) from exc
    launcher = Launcher(desc, grace_s=grace_s)
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda s, _f: launcher.request_stop(f"received {signal.Signals(s).name}"))
    launcher.start()
    while launcher.wait(timeout=0.2) is None:
        pass
    raise typer.Exit(launcher.exit_code or 0)


@app.command()
def demo(
    command: str = typer.Option(None, help=f'what the person asks (default: "{DemoConfig.command}")'),
    out: Path = typer.Option(DemoConfig.out, help="each run writes a new folder here: PNGs, MCAP, report"),
    grasps: int = typer.Option(DemoConfig.grasps, min=1, max=256,
                               help="grasps asked of PlanGrasp (it ranks those the arm can execute first)"),
    attempts: int = typer.Option(DemoConfig.attempts, min=1, help="grasps executed at most until one lifts the mug"),
    drivers_only: bool = typer.Option(False, "--drivers-only", help="only the mock drivers: one arm trajectory "
                                                                    "and one hand pose, then the tracking error"),
    timeout: float = typer.Option(DemoConfig.step_s, help="Seconds to wait for each step"),
    ros_env: bool = typer.Option(False, "--ros-env", help="Use the current ROS network settings instead of an "
                                                           "isolated localhost domain (can reach real robots!)"),
) -> None:
    """Run the end-to-end demo on mock hardware: the demo bag's frames -> PlanGrasp -> ExecuteGrasp on the
    MuJoCo twin; exits 0 only if the mug was lifted."""
    if drivers_only:
        from afforddex_ros.demo import run_demo

        raise typer.Exit(run_demo(timeout=min(timeout, 30.0), isolate=not ros_env))
    from afforddex_ros.grasp_demo import run_grasp_demo

    if command is not None and not command.strip():
        typer.echo("error: --command is empty", err=True)
        raise typer.Exit(2)
    raise typer.Exit(run_grasp_demo(DemoConfig(command=command or DemoConfig.command, out=out, grasps=grasps,
                                               attempts=attempts, step_s=timeout, isolate=not ros_env)))


@app.command("render-hand")
def render_hand(
    hand: str = typer.Option("leap", help="leap | shadow | a hand config YAML"),
    pose: str = typer.Option("open", help="a named pose of the hand config (open, pregrasp, closed)"),
    out: Path = typer.Option(Path("hand.png"), help="PNG to write"),
    elev: float = typer.Option(35.0, help="camera elevation (deg)"),
    azim: float = typer.Option(-120.0, help="camera azimuth (deg)"),
) -> None:
    """Render a hand in a named pose to a PNG (headless)."""
    import torch

    from afforddex_core.hand.config import HandConfigError
    from afforddex_core.hand.model import HandModel
    from afforddex_core.render.scene_png import render_scene

    try:
        model = HandModel(hand)
        joints = model.named_pose(pose)
    except (HandConfigError, KeyError) as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(2) from exc
    state = model.forward(torch.eye(3, dtype=model.dtype)[None], torch.zeros(1, 3, dtype=model.dtype), joints)
    render_scene(out, hands=[model.mesh(state)], title=f"{model.name}: {pose}", elev=elev, azim=azim)
    typer.echo(f"wrote {out}")


@app.command("bench-hand")
def bench_hand(
    hand: str = typer.Option("leap", help="leap | shadow | a hand config YAML"),
    repeats: int = typer.Option(20, min=1, help="timed repeats per case"),
) -> None:
    """Time the hand model (FK, surface points, distances) on this machine."""
    import torch

    from afforddex_core.hand.benchmark import run

    typer.echo(f"hand {hand}, torch {torch.__version__}, {torch.get_num_threads()} threads")
    typer.echo(f"{'case':<72} {'B':>5} {'median ms':>10} {'p90 ms':>8}")
    for t in run(hand, repeats):
        typer.echo(f"{t.name:<72} {t.batch:>5} {t.median_ms:>10.1f} {t.p90_ms:>8.1f}")


@app.command("export-robot")
def export_robot(
    robot: str = typer.Argument(..., help="leap_right | shadow | gen3_6dof | gen3_leap"),
    fmt: str = typer.Option("urdf", "--format", help="urdf | mjcf"),
    out: Path = typer.Option(None, help="file to write (default: stdout)"),
) -> None:
    """Write a built-in robot as URDF (RViz, pytorch-kinematics) or MJCF (MuJoCo, mink)."""
    from afforddex_core.robots.mjcf import to_mjcf
    from afforddex_core.robots.registry import get_robot
    from afforddex_core.robots.urdf import to_urdf

    try:
        desc = get_robot(robot)
    except KeyError as exc:
        typer.echo(f"error: {exc.args[0]}", err=True)
        raise typer.Exit(2) from exc
    if fmt not in ("urdf", "mjcf"):
        typer.echo("error: --format must be urdf or mjcf", err=True)
        raise typer.Exit(2)
    text = to_urdf(desc) if fmt == "urdf" else to_mjcf(desc)
    if out is None:
        typer.echo(text, nl=False)
    else:
        out.write_text(text)
        typer.echo(f"wrote {out}")


@app.command("make-demo-bag")
def make_demo_bag(out: Path = typer.Argument(..., help="bag folder to create"),
                  seed: int = typer.Option(0, help="depth-noise seed")) -> None:
    """Write the demo bag: a mug on a table seen by the Gen3 wrist camera along a path (deterministic)."""
    from afforddex_core.perception.bags import BagError
    from afforddex_core.perception.demo_bag import make_demo_bag as make

    try:
        make(out, seed=seed)
    except BagError as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(2) from exc
    typer.echo(f"wrote {out}")


@app.command()
def replay(
    bag: Path = typer.Argument(..., help="rosbag2 bag (folder) to replay"),
    rate: float = typer.Option(1.0, help="playback speed factor"),
    loop: bool = typer.Option(False, help="start over at the end"),
) -> None:
    """Republish a bag with its original timing (the cloud_replay node)."""
    from afforddex_core.perception.bags import BagError, open_bag
    from afforddex_ros.cloud_replay import main as replay_main

    try:
        open_bag(bag).close()
    except BagError as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(2) from exc
    args = ["cloud_replay", "--ros-args", "-p", f"bag:={bag}", "-p", f"rate:={rate}", "-p",
            f"loop:={'true' if loop else 'false'}"]
    raise typer.Exit(replay_main(args))


@app.command()
def record(
    bag: Path = typer.Argument(..., help="bag folder to create (MCAP)"),
    topics: list[str] = typer.Option(["/camera/depth/image_raw", "/camera/depth/camera_info", "/camera/depth/pose",
                                      "/joint_states", "/afforddex/command"], "--topic", help="topic to record"),
    duration: float = typer.Option(0.0, help="seconds to record (0 = until Ctrl-C)"),
) -> None:
    """Record topics (depth, camera info, poses, joint states, commands) to a rosbag2 MCAP bag."""
    from afforddex_ros.recorder import record as run_record

    raise typer.Exit(run_record(bag, topics, duration))


@app.command("recover-bag")
def recover_bag(
    bag: Path = typer.Argument(..., help="bag folder (or its .mcap file) whose recording was never closed"),
    out: Path = typer.Option(None, help="new bag folder to write (default: BAG_recovered beside it)"),
) -> None:
    """Copy the complete messages of an MCAP bag that was never closed (a killed recorder, a power cut: no
    metadata.yaml, a last chunk cut short) into a new bag that replays; the source is left as it is."""
    from afforddex_core.perception.bag_recovery import recover_bag as run_recovery
    from afforddex_core.perception.bags import BagError

    folder = bag.parent if bag.suffix == ".mcap" else bag
    target = out or folder.with_name(folder.name + "_recovered")
    try:
        result = run_recovery(bag, target)
    except BagError as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(2) from exc
    typer.echo(f"recovered {result.total} messages from {result.source} to {result.out}")
    for topic, count in sorted(result.messages.items()):
        typer.echo(f"  {topic}: {count}")
    for topic, why in result.skipped.items():
        typer.echo(f"  {topic}: left out, {why}")
    if result.cut_short:
        typer.echo(f"reading stopped early: {result.cut_short}; what followed is lost")


@app.command("bench-fusion")
def bench_fusion(repeats: int = typer.Option(20, min=1, help="timed repeats")) -> None:
    """Time fusing five 640x480 depth frames into a 4096-point cloud."""
    from afforddex_core.perception.benchmark import run

    r = run(repeats)
    typer.echo(f"fused {r['frames']} frames (640x480) into {r['points']} points over {repeats} runs: "
               f"min {r['min_ms']:.1f} ms, median {r['median_ms']:.1f} ms, max {r['max_ms']:.1f} ms")


@app.command()
def parse(
    command: str = typer.Argument(..., help='e.g. "pick up the mug by its handle"'),
    image: Path = typer.Option(None, help="RGB image of the scene (PNG/JPEG), used by the mllm backend"),
    backend: str = typer.Option("rule", help="rule | mllm"),
    base_url: str = typer.Option("https://api.openai.com/v1", help="OpenAI-compatible server (mllm)"),
    model: str = typer.Option("gpt-4o", help="model on that server (mllm)"),
    api_key_env: str = typer.Option("OPENAI_API_KEY", help="environment variable holding the API key"),
) -> None:
    """Parse one command into an Instruction and print it as JSON."""
    import json

    import numpy as np

    from afforddex_core.intention.offline import OfflineParser
    from afforddex_core.intention.validation import CommandError

    try:
        rgb = None
        if image is not None:
            from PIL import Image

            rgb = np.asarray(Image.open(image).convert("RGB"))
        if backend == "mllm":
            from afforddex_core.intention.mllm import MllmConfig, MllmParser

            result = MllmParser(MllmConfig(base_url=base_url, model=model, api_key_env=api_key_env)).parse(
                command, image=rgb)
        elif backend == "rule":
            result = OfflineParser().parse(command)
        else:
            raise ValueError("--backend must be rule or mllm")
    except (CommandError, OSError, ValueError) as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(2) from exc
    typer.echo(json.dumps(result.to_dict(), indent=2))


def _sim_object(kind: str, size: str, xy: str = "0,0"):
    """A twin object from the CLI's comma-separated size and position; ValueError names what is wrong."""
    from afforddex_core.sim.objects import SimObject

    return SimObject(kind, tuple(float(v) for v in size.split(",")), tuple(float(v) for v in xy.split(",")))


@app.command("make-grasp")
def make_grasp(
    out: Path = typer.Argument(..., help="grasp file (JSON) to write"),
    kind: str = typer.Option("cylinder", help="cylinder | box | mug"),
    size: str = typer.Option("0.04,0.08", help="cylinder/mug: radius,half height; box: three half extents (m)"),
    xy: str = typer.Option("0,0", help="object position on the table (m)"),
) -> None:
    """Construct a grasp of a primitive that holds in the static MuJoCo test and write it."""
    from afforddex_core.grasp.grasp_file import save_grasp
    from afforddex_core.sim.grasps import construct_grasp

    try:
        obj = _sim_object(kind, size, xy)
    except ValueError as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(2) from exc
    found = construct_grasp(obj)
    if found is None:
        typer.echo(f"error: no top grasp of this {kind} held in the static test", err=True)
        raise typer.Exit(1)
    grasp, held = found
    save_grasp(out, grasp.goal, obj)
    typer.echo(f"wrote {out}: held {100 * held.min_rise:.1f} cm up over the 2 s static hold")


@app.command()
def execute(
    grasp: Path = typer.Argument(..., help="grasp file (JSON, see afforddex_core/grasp/grasp_file.py)"),
    kind: str = typer.Option(None, help="object to put on the table if the file names none: cylinder | box | mug"),
    size: str = typer.Option("0.04,0.08", help="its size (see make-grasp)"),
) -> None:
    """Execute a grasp on the MuJoCo twin without ROS: prints the phases and whether the object was lifted."""
    from afforddex_core.arm.grasp_plan import PlanError
    from afforddex_core.grasp.grasp_file import GraspFileError, load_grasp
    from afforddex_core.sim.execute import execute_grasp
    from afforddex_core.sim.twin import Twin
    from afforddex_core.sim.twin_scene import TwinScene

    try:
        goal, obj = load_grasp(grasp)
        if kind is not None:
            obj = _sim_object(kind, size)
        result = execute_grasp(Twin(TwinScene(obj)), goal,
                               on_phase=lambda phase, t: typer.echo(f"  {t:6.2f} s  {phase}"))
    except (GraspFileError, PlanError, ValueError) as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(2) from exc
    typer.echo(f"motion {result.duration:.2f} s, max arm tracking error {result.max_tracking_error:.4f} rad, "
               f"twin at {result.real_time_factor:.1f}x real time")
    typer.echo(f"object {'LIFTED' if result.lifted else 'NOT lifted'}: lowest rise over the 2 s hold "
               f"{100 * result.min_rise:.1f} cm (needs 3 cm)")
    raise typer.Exit(0 if result.lifted else 1)


@app.command()
def view(
    plan: Path = typer.Argument(None, help="a plan file (.npz) from `afforddex plan --save` or a demo run"),
    live: bool = typer.Option(False, "--live", help="show the latest plan from the topics instead"),
    host: str = typer.Option("127.0.0.1", help="address to serve on (0.0.0.0: reachable from other machines)"),
    port: int = typer.Option(8080, min=1, max=65535),
) -> None:
    """Web viewer: the scene cloud in affordance colours and the grasps with a selector, at http://HOST:PORT."""
    import time

    import viser

    from afforddex_core.hand.config import load_hand_config
    from afforddex_core.hand.model import HandModel
    from afforddex_core.viewer.plan_file import PlanFileError, load_plan
    from afforddex_core.viewer.scene import PlanScene

    if (plan is None) == (not live):
        typer.echo("error: give a plan file or --live (not both)", err=True)
        raise typer.Exit(2)
    try:
        view_plan = load_plan(plan) if plan is not None else None
    except PlanFileError as err:
        typer.echo(f"error: {err}", err=True)
        raise typer.Exit(2) from err
    try:
        server = viser.ViserServer(host=host, port=port, verbose=False)
    except OSError as err:
        typer.echo(f"error: cannot serve on {host}:{port}: {err}", err=True)
        raise typer.Exit(2) from err
    scene = PlanScene(server, HandModel(load_hand_config("leap_right")))
    typer.echo(f"viewer at http://{host}:{server.get_port()} (Ctrl-C stops)", err=False)
    code = 0
    try:
        if view_plan is not None:
            scene.show(view_plan)
            while True:
                time.sleep(1.0)
        from afforddex_ros.node_main import run_node
        from afforddex_ros.viewer_live import LiveViewer

        # the shell's ROS network (where the suite publishes); SIGINT and SIGTERM stop it cleanly
        code = run_node(lambda: LiveViewer(scene))
    except KeyboardInterrupt:
        pass
    finally:
        server.stop()
    raise typer.Exit(code)


@app.command("bench-ik")
def bench_ik(poses: int = typer.Option(500, min=1, help="random reachable hand poses")) -> None:
    """IK success within 1 mm / 1 deg on random reachable hand poses, and the solve time."""
    from afforddex_core.arm.benchmark import run

    r = run(poses)
    typer.echo(f"IK: {r.within_tolerance}/{r.poses} poses ({100 * r.rate:.1f}%) solved within 1 mm and 1 deg "
               f"(checked by our FK); median {r.median_ms:.2f} ms, p90 {r.p90_ms:.2f} ms; worst solved error "
               f"{r.max_position_error_mm:.3f} mm, {r.max_rotation_error_deg:.3f} deg")


@app.command("execute-plan")
def execute_plan(
    plan: Path = typer.Argument(..., help="plan file (.npz) of `afforddex plan --save` or of a demo run"),
    kind: str = typer.Option("mug", help="object on the twin's table: cylinder | box | mug"),
    size: str = typer.Option("0.04,0.05", help="its size (see make-grasp; the default is the demo's mug)"),
    xy: str = typer.Option("0,0", help="its position on the table (m; the demo's mug stands at the origin)"),
    grasps: int = typer.Option(0, min=0, help="the first this many ranked grasps (0: all)"),
) -> None:
    """Execute a plan's grasps on the MuJoCo twin without ROS, each on a fresh scene: which lift the object?"""
    from afforddex_core.sim.plan_replay import replay_plan
    from afforddex_core.viewer.plan_file import PlanFileError, load_plan

    try:
        view = load_plan(plan)
        obj = _sim_object(kind, size, xy)
        results = []
        for r in replay_plan(view, obj, count=grasps or None):
            results.append(r)
            typer.echo(f"  grasp {r.rank:3d} (score {r.score:7.3f}): " + (
                f"refused by the execution check: {r.refused}" if r.refused else
                f"{'LIFTED' if r.lifted else 'not lifted'}, lowest rise over the hold {100 * r.min_rise:.1f} cm"))
    except (PlanFileError, OSError, ValueError) as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(2) from exc
    executed = [r for r in results if not r.refused]
    typer.echo(f"{sum(r.lifted for r in executed)} of {len(executed)} executed grasps lifted the {kind} "
               f"({len(results) - len(executed)} refused by the execution check)")
    raise typer.Exit(0 if any(r.lifted for r in executed) else 1)


@app.command("bench-twin")
def bench_twin(objects: int = typer.Option(30, min=1, help="random boxes, cylinders and mugs"),
               seed: int = typer.Option(0, help="object seed")) -> None:
    """Constructed grasps executed on the twin: lift rate (3 cm for 2 s) and real-time factor."""
    import numpy as np

    from afforddex_core.sim.benchmark import run

    r = run(objects, seed, progress=lambda line: typer.echo(f"  {line}"))
    typer.echo(f"objects {r.objects}; grasps that held statically {r.constructed}; executed {r.executed}; "
               f"lifted {r.lifted} ({100 * r.lift_rate:.1f}%); by kind (executed, lifted): {r.by_kind}")
    for failure in r.plan_failures:
        typer.echo(f"  refused by the planner: {failure}")
    if r.real_time_factors:
        typer.echo(f"twin real-time factor: median {np.median(r.real_time_factors):.1f}x, "
                   f"min {min(r.real_time_factors):.1f}x")


@app.command()
def version() -> None:
    """Print the version."""
    typer.echo(__version__)


def main() -> None:
    app(prog_name="afforddex")


if __name__ == "__main__":
    sys.exit(main())
