"""`afforddex data ...`: build the dataset's release annotations and summarise them."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import typer

data_app = typer.Typer(no_args_is_help=True, help="Build and inspect the open-set grasp dataset.")


@data_app.command("build")
def data_build(
    out: Path = typer.Option(Path("dataset/release"), help="output directory (resumes when it exists)"),
    preset: str = typer.Option("default", help="default (every category x 20) | tiny (tests) | large"),
    categories: str = typer.Option("", help="comma-separated categories (default: the preset's)"),
    objects_per_category: int = typer.Option(0, help="objects per category (default: the preset's)"),
    hand: str = typer.Option("leap", help="leap | shadow"),
    seed: int = typer.Option(0, help="the build's seed: the same seed gives the same data"),
    shard: str = typer.Option("0/1", help="i/n: build every n-th object starting at i (split work over machines)"),
    workers: int = typer.Option(2, min=1, help="worker processes"),
) -> None:
    """Synthesise and validate grasps; one file per object under OUT/objects, resumable."""
    from afforddex_core.data.builder.plan import BuildError, parse_shard
    from afforddex_core.data.builder.plan import preset as get_preset
    from afforddex_core.data.builder.runner import run_build
    from afforddex_core.data.objects import ObjectError

    try:
        plan = get_preset(preset)
        changes = {"hand": hand, "seed": seed}
        if categories:
            changes["categories"] = tuple(c.strip() for c in categories.split(",") if c.strip())
        if objects_per_category:
            changes["objects_per_category"] = objects_per_category
        plan = dataclasses.replace(plan, **changes)
        summary = run_build(plan, out, parse_shard(shard), workers, report=typer.echo)
    except (BuildError, ObjectError) as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(2) from exc
    raise typer.Exit(0 if summary.objects_failed == 0 or summary.objects_done else 1)


@data_app.command("stats")
def data_stats(root: Path = typer.Argument(..., help="a build's output directory")) -> None:
    """Counts per category and group; hold, penetration and contact distributions; diversity per group."""
    from afforddex_core.data.builder.plan import BuildError
    from afforddex_core.data.builder.stats import format_stats, release_stats

    try:
        typer.echo(format_stats(release_stats(root)))
    except BuildError as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(2) from exc
