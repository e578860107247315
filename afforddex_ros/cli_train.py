"""`afforddex train afm|gfm|evaluator|support`: train a model on a rebuilt dataset (resumable; torchrun for several GPUs)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import typer

COMMAND_ENV = "AFFORDDEX_TRAIN_COMMAND"  # the user's command line, carried into the torchrun children


def _without_nproc(argv: list[str]) -> list[str]:
    out, skip = [], False
    for a in argv:
        if skip:
            skip = False
        elif a == "--nproc":
            skip = True
        elif not a.startswith("--nproc="):
            out.append(a)
    return out


def _run(model: str, data: Path, out: Path, split: str, epochs: int, batch: int, points: int, lr: float | None,
         lr_min: float | None, weight_decay: float, seed: int, workers: int, limit: int, device: str, resume: bool,
         nproc: int, threads: int, use_affordance: bool = True, target: str = "affordance",
         objective: str = "flow", penetration_loss: float = 0.0, normals: bool = False,
         mask_category: bool = False, keep_epochs: bool = False, augment: bool = False,
         average_last: float = 0.0, estimated_normals: bool = False, dropout: float = 0.0,
         support_scenes: Path | None = None, crop_fixtures: bool = False, fixture_flags: bool = False) -> None:
    from afforddex_core.training.config import TrainConfig, defaults_for

    d = defaults_for(model)
    if nproc > 1 and "WORLD_SIZE" not in os.environ:  # relaunch ourselves under torchrun
        args = _without_nproc(sys.argv[1:])
        cmd = [sys.executable, "-m", "torch.distributed.run", "--standalone", f"--nproc_per_node={nproc}",
               "-m", "afforddex_ros.cli", *args]
        env = {**os.environ, COMMAND_ENV: " ".join(["afforddex", *sys.argv[1:]])}  # for the card
        raise typer.Exit(subprocess.call(cmd, env=env))
    if threads:
        import torch

        torch.set_num_threads(threads)
    try:
        cfg = TrainConfig(model=model, data=str(data), out=str(out), split=split, epochs=epochs or d["epochs"],
                          batch=batch or d["batch"], points=points or d["points"],
                          lr=d.get("lr", 2e-4) if lr is None else lr,
                          lr_min=d.get("lr_min", 2e-5) if lr_min is None else lr_min,
                          weight_decay=weight_decay, seed=seed, workers=workers, limit=limit, device=device,
                          use_affordance=use_affordance, target=target, objective=objective,
                          penetration_loss=penetration_loss, normals=normals, mask_category=mask_category,
                          keep_epochs=keep_epochs, augment=augment, average_last=average_last,
                          estimated_normals=estimated_normals, dropout=dropout, crop_fixtures=crop_fixtures,
                          fixture_flags=fixture_flags, support_scenes=str(support_scenes) if support_scenes else "")
    except (ValueError, FileNotFoundError) as e:
        typer.echo(f"error: {e}", err=True)
        raise typer.Exit(2) from e
    from afforddex_core.training.cards import write_card
    from afforddex_core.training.loop import train

    try:
        metrics = train(cfg, resume=resume, log=typer.echo)
    except ValueError as e:  # data that cannot make this run (too few categories, other data than a resume's)
        typer.echo(f"error: {e}", err=True)
        raise typer.Exit(2) from e
    if int(os.environ.get("RANK", "0")) == 0:
        card = write_card(Path(out), os.environ.get(COMMAND_ENV) or " ".join(["afforddex", *sys.argv[1:]]))
        typer.echo(f"wrote {Path(out) / 'model.pt'} and {card}; final: {metrics}")


def train(
    model: str = typer.Argument(..., help="afm (Affordance Flow Matching) | gfm (Grasp Flow Matching) | "
                                "evaluator (the contrastive grasp-guidance evaluator for FID and R-precision) | "
                                "support (the support segmenter: shelf or table against object)"),
    data: Path = typer.Option(Path("dataset/scenes"), help="rebuilt scene directory (`afforddex data rebuild`)"),
    out: Path = typer.Option(None, help="run directory: checkpoints, metrics.csv, card.md (default runs/MODEL)"),
    split: str = typer.Option("open_set_a", help="open_set_a | open_set_b | close_set | one_shot_a | one_shot_b | "
                              "open_set_a_dev | open_set_a_dev2 | open_set_a_dev3 (A without its unseen categories, "
                              "five others held out; three folds)"),
    epochs: int = typer.Option(0, help="epochs (0: the shipped models' CPU-sized schedules, 5 AFM / 8 GFM / 10 evaluator / 20 support; the paper: 50 / 200)"),
    batch: int = typer.Option(0, help="batch size (0: the paper's, 16 AFM / 64 GFM and evaluator)"),
    points: int = typer.Option(0, help="cloud points per sample (0: 1024 AFM / 512 GFM)"),
    lr: float = typer.Option(None, help="peak learning rate (default: 2e-4, the paper's; support 1e-3)"),
    lr_min: float = typer.Option(None, help="final learning rate of the cosine (default: 2e-5; support 1e-4)"),
    weight_decay: float = typer.Option(5e-6),
    seed: int = typer.Option(0), workers: int = typer.Option(0, help="data loader worker processes"),
    limit: int = typer.Option(0, help="train on at most this many items (0: all)"),
    device: str = typer.Option("auto", help="auto (CUDA when present) | cpu | cuda:K"),
    resume: bool = typer.Option(False, help="continue from OUT/last.pt"),
    nproc: int = typer.Option(1, help="processes (GPUs) under torchrun / DistributedDataParallel"),
    threads: int = typer.Option(0, help="torch CPU threads (0: torch's default)"),
    language_only: bool = typer.Option(False, help="GFM only: the ablation without affordance (feature held at 0)"),
    target: str = typer.Option("affordance", help="AFM: the map it learns; GFM: the map it is conditioned on: "
                               "affordance (ours) | contact (one grasp's contact map) | part (the part's mask)"),
    objective: str = typer.Option("flow", help="GFM only: flow (flow matching, ours) | ddpm (the diffusion "
                                  "baseline on the same network; samples with DDPM or DDIM)"),
    penetration_loss: float = typer.Option(0.0, min=0.0, help="GFM only: weight of a training penetration loss "
                                           "(the ablation; 0 = none, the paper's choice)"),
    normals: bool = typer.Option(False, help="AFM only: the cloud's normals as point features (a trial, "
                                 "docs/models.md; the planner estimates them from the cloud for such a model)"),
    estimated_normals: bool = typer.Option(False, help="AFM with --normals: train on normals estimated from each "
                                           "scene's cloud, as the planner estimates them, instead of the dataset's "
                                           "mesh normals (a trial, docs/models.md)"),
    mask_category: bool = typer.Option(False, help="AFM only: sentences with the category named 'the object', "
                                       "so an unseen category's name is no new input (the planner masks it too)"),
    keep_epochs: bool = typer.Option(False, help="also keep every epoch's weights as OUT/epoch_N.pt (choose an "
                                     "epoch afterwards with `afforddex tune-afm`)"),
    augment: bool = typer.Option(False, help="AFM only: training clouds turned about the vertical by up to 20 "
                                 "degrees and stretched along each axis by up to 1.2 (a trial, docs/models.md)"),
    average_last: float = typer.Option(0.0, min=0.0, max=1.0, help="ship the mean of the weights over this last "
                                       "fraction of the steps as OUT/model.pt (0: the last step's; those go to "
                                       "OUT/model_unaveraged.pt)"),
    dropout: float = typer.Option(0.0, help="AFM only: dropout on its scene features and in its Perceiver while "
                                  "training, in [0, 1) (0: the paper's network; a trial, docs/models.md)"),
    crop_fixtures: bool = typer.Option(False, help="AFM only: train on the points the known-fixture gate keeps "
                                       "(the object without its base, holder or stand; a trial, docs/models.md)"),
    fixture_flags: bool = typer.Option(False, help="AFM with --normals: the known-fixture gate's flag (1 on a base, "
                                       "holder or stand point) as a point feature after the normals (a trial, "
                                       "docs/models.md)"),
    support_scenes: Path = typer.Option(None, help="support only: the extra scenes of `afforddex data "
                                        "support-scenes` (the training objects' swapped scenes and any shelf-alone "
                                        "scenes join the training set)"),
) -> None:
    """Train AFM, GFM, the evaluator or the support segmenter on a rebuilt dataset (resumable; several GPUs with --nproc, AFM and GFM)."""
    from afforddex_core.training.config import MODELS

    if model not in MODELS:
        typer.echo(f"error: MODEL must be one of {', '.join(MODELS)}, got {model!r}", err=True)
        raise typer.Exit(2)
    if model != "gfm" and (language_only or objective != "flow" or penetration_loss):
        typer.echo("error: --language-only, --objective and --penetration-loss are GFM options", err=True)
        raise typer.Exit(2)
    _run(model, data, out or Path("runs") / model, split, epochs, batch, points, lr, lr_min, weight_decay, seed,
         workers, limit, device, resume, nproc, threads, use_affordance=not language_only, target=target,
         objective=objective, penetration_loss=penetration_loss, normals=normals, mask_category=mask_category,
         keep_epochs=keep_epochs, augment=augment, average_last=average_last, estimated_normals=estimated_normals,
         dropout=dropout, support_scenes=support_scenes, crop_fixtures=crop_fixtures, fixture_flags=fixture_flags)


def ensemble_afm(
    members: list[Path] = typer.Argument(..., help="two or more AFM model.pt files trained alike (e.g. seeds)"),
    out: Path = typer.Option(..., help="ensemble checkpoint to write (an AFM checkpoint: --afm takes it)"),
) -> None:
    """Combine AFMs trained alike into one checkpoint whose maps are their average (same cost as one AFM)."""
    from afforddex_core.training.cards import write_ensemble_card
    from afforddex_core.training.ensemble_file import write_ensemble

    try:
        state = write_ensemble(members, out)
    except (FileNotFoundError, ValueError) as e:
        typer.echo(f"error: {e}", err=True)
        raise typer.Exit(2) from e
    card = write_ensemble_card(out, members, state, " ".join(["afforddex", *sys.argv[1:]]))
    typer.echo(f"wrote {out} ({len(state['members'])} AFMs) and {card}")
