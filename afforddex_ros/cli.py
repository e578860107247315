"""The `afforddex` command."""

from __future__ import annotations

import signal
import sys
from pathlib import Path

import typer

from afforddex_core import __version__

app = typer.Typer(add_completion=False, no_args_is_help=True, help="AffordDex: language-guided dexterous grasping.")


@app.command()
def launch(
    file: Path = typer.Argument(..., help="YAML launch description (see afforddex_core/launch/description.py)"),
    grace_s: float = typer.Option(5.0, help="Seconds to wait after each stop signal before escalating"),
) -> None:
    """Start every node of a launch file as its own process; Ctrl-C stops them all."""
    from afforddex_core.launch import Launcher, LaunchFileError, load_launch_file

    try:
        desc = load_launch_file(file)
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
    timeout: float = typer.Option(30.0, help="Seconds to wait for each step"),
    ros_env: bool = typer.Option(False, "--ros-env", help="Use the current ROS network settings instead of an "
                                                           "isolated localhost domain (can reach real robots!)"),
) -> None:
    """Run the end-to-end demo on mock hardware."""
    from afforddex_ros.demo import run_demo

    raise typer.Exit(run_demo(timeout=timeout, isolate=not ros_env))


@app.command()
def version() -> None:
    """Print the version."""
    typer.echo(__version__)


def main() -> None:
    app(prog_name="afforddex")


if __name__ == "__main__":
    sys.exit(main())
