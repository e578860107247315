"""`afforddex data ...`: build the dataset's release annotations and summarise them."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import typer

data_app = typer.Typer(no_args_is_help=True, help="Build and inspect the open-set grasp dataset.")


@data_app.command("build")
def data_build(
    out: Path = typer.Option(Path("dataset/release"), help="output directory (resumes when it exists)"),
    preset: str = typer.Option("default", help="default (the core categories x 20) | extra (the extra categories x 20) | tiny (tests) | large"),
    categories: str = typer.Option("", help="comma-separated categories (default: the preset's); none: only the "
                                   "--meshes objects"),
    objects_per_category: int = typer.Option(0, min=0, help="objects per category (default: the preset's)"),
    first_index: int = typer.Option(0, help="each category's first object index: 20 builds new instances "
                                            "20, 21, ... beside the default release's 0-19"),
    hand: str = typer.Option("leap", help="leap | shadow"),
    seed: int = typer.Option(0, help="the build's seed: the same seed gives the same data"),
    shard: str = typer.Option("0/1", help="i/n: build every n-th object starting at i (split work over machines)"),
    workers: int = typer.Option(2, min=1, help="worker processes"),
    meshes: Path = typer.Option(None, help="a folder of labelled user meshes (NAME.obj|ply|stl + NAME.json) to "
                                           "add, one object each (docs/dataset.md)"),
) -> None:
    """Synthesise and validate grasps; one file per object under OUT/objects, resumable."""
    from afforddex_core.data.builder.plan import BuildError, parse_shard
    from afforddex_core.data.builder.plan import preset as get_preset
    from afforddex_core.data.builder.runner import run_build
    from afforddex_core.data.objects import ObjectError

    try:
        plan = get_preset(preset)
        changes = {"hand": hand, "seed": seed, "first_index": first_index}
        if categories.strip().lower() == "none":
            changes["categories"] = ()
        elif categories:
            changes["categories"] = tuple(c.strip() for c in categories.split(",") if c.strip())
        if objects_per_category:
            changes["objects_per_category"] = objects_per_category
        if meshes is not None:
            if not meshes.is_dir():
                raise BuildError(f"--meshes {meshes} is not a folder")
            found = sorted(str(p) for p in meshes.iterdir() if p.suffix.lower() in (".obj", ".ply", ".stl"))
            if not found:
                raise BuildError(f"--meshes {meshes} holds no .obj, .ply or .stl files")
            changes["user_meshes"] = tuple(found)
        plan = dataclasses.replace(plan, **changes)
        summary = run_build(plan, out, parse_shard(shard), workers, report=typer.echo)
    except (BuildError, ObjectError) as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(2) from exc
    raise typer.Exit(0 if summary.objects_failed == 0 or summary.objects_done else 1)


@data_app.command("stats")
def data_stats(
    root: Path = typer.Argument(..., help="a build's output directory"),
    scenes: Path = typer.Option(None, help="a rebuild's output directory: also write its contact sheet"),
    sheet: Path = typer.Option(Path("contact_sheet.png"), help="the contact sheet PNG (with --scenes)"),
) -> None:
    """Counts per category and group; hold, penetration and contact distributions; diversity per group."""
    from afforddex_core.data.builder.plan import BuildError
    from afforddex_core.data.builder.stats import format_stats, release_stats

    try:
        typer.echo(format_stats(release_stats(root)))
    except BuildError as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(2) from exc
    if scenes is not None:
        _write_sheet(scenes, sheet, 16)


def _write_sheet(scenes: Path, out: Path, count: int) -> None:
    from afforddex_core.data.builder.contact_sheet import contact_sheet

    files = sorted((scenes / "scenes").glob("*_s0.npz"))
    if not files:
        typer.echo(f"error: no scenes under {scenes}/scenes (run `afforddex data rebuild`)", err=True)
        raise typer.Exit(2)
    picked = [files[int(i)] for i in np.unique(np.linspace(0, len(files) - 1, count).round())]
    typer.echo(f"wrote {contact_sheet(picked, out)} ({len(picked)} scenes)")


@data_app.command("rebuild")
def data_rebuild(
    release: Path = typer.Argument(Path("dataset/release"), help="the release (a build's output directory)"),
    out: Path = typer.Option(Path("dataset/scenes"), help="where the scenes go (resumes when it exists)"),
    scenes_per_object: int = typer.Option(
        2, min=1, max=4, help="scenes per object: 1-4, each the object turned by another quarter turn"),
    workers: int = typer.Option(2, min=1, help="worker processes"),
) -> None:
    """Scenes, clouds and labels from the release, deterministically."""
    from afforddex_core.data.builder.plan import BuildError
    from afforddex_core.data.builder.rebuild import rebuild

    try:
        rebuild(release, out, scenes_per_object, workers, report=typer.echo)
    except BuildError as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(2) from exc


@data_app.command("support-scenes")
def data_support_scenes(
    release: Path = typer.Argument(Path("dataset/release"), help="the release (a build's output directory)"),
    out: Path = typer.Option(Path("dataset/support_scenes"), help="where the scenes go (resumes when it exists)"),
    shelves: int = typer.Option(0, min=0, help="also this many scenes of each shelf alone (base, pen holder, stand; "
                                "0: none, the better choice in the trial of docs/models.md, where a bare pole taught "
                                "the segmenter to gate upright pens)"),
    workers: int = typer.Option(2, min=1, help="worker processes"),
) -> None:
    """The support segmenter's extra scenes: each release object on the other of table and base, and with --shelves
    each shelf alone (`afforddex train support --support-scenes`)."""
    from afforddex_core.data.builder.plan import BuildError
    from afforddex_core.data.builder.support_build import build_support_scenes

    try:
        build_support_scenes(release, out, shelves, workers, report=typer.echo)
    except BuildError as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(2) from exc


@data_app.command("sheet")
def data_sheet(
    scenes: Path = typer.Argument(Path("dataset/scenes"), help="a rebuild's output directory"),
    out: Path = typer.Option(Path("contact_sheet.png"), help="PNG to write"),
    count: int = typer.Option(16, min=1, help="scenes on the sheet, spread over the categories"),
) -> None:
    """A contact sheet: scenes with affordance heatmaps and a grasp of the shown group."""
    _write_sheet(scenes, out, count)


@data_app.command("import-dexgys")
def data_import_dexgys(
    records: Path = typer.Argument(..., help="DexGYS records: a JSON list or JSON lines"),
    out: Path = typer.Option(..., help="JSON file for the converted grasps"),
) -> None:
    """Convert DexGYS-format records (28-D Shadow grasps with guidance text) to AffordDex grasp records."""
    import json

    from afforddex_core.data.dexgys import import_dexgys

    if not records.is_file():
        typer.echo(f"error: {records} is not a file", err=True)
        raise typer.Exit(2)
    grasps, problems = import_dexgys(records)
    out.write_text(json.dumps([g.to_record() for g in grasps], indent=1))
    for p in problems:
        typer.echo(f"skipped: {p}", err=True)
    typer.echo(f"wrote {len(grasps)} grasps to {out}; {len(problems)} records skipped")
    raise typer.Exit(0 if grasps or not problems else 1)
