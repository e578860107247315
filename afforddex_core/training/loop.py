"""The training loop: one process, or one per device under torchrun (DistributedDataParallel).

Each epoch: shuffled batches with a progress bar, then validation on a fixed set; the metrics go to
metrics.csv (one row per epoch) and `last.pt` (with `keep_epochs`, also `epoch_N.pt`) is written, so an interrupted run resumes at the next
epoch with `resume=True`. At the end `model.pt` (inference weights) and a model card are written. With
`average_last`, the mean of the weights over the run's last steps is validated and shipped as model.pt, the last
step's own weights as model_unaveraged.pt.
"""

from __future__ import annotations

import csv
import math
import os
import time
from pathlib import Path

import torch
import torch.distributed as dist
from torch import nn
from torch.utils.data import DataLoader, DistributedSampler, RandomSampler, Subset
from tqdm import tqdm

from afforddex_core.training import checkpoint
from afforddex_core.training.config import TrainConfig
from afforddex_core.training.data import collate, data_hash, split_objects
from afforddex_core.training.sentences import SentenceTable
from afforddex_core.training.tasks import Task, make_datasets, make_task
from afforddex_core.training.weight_average import TailAverage, saved_mean


class _LossNet(nn.Module):
    """Wraps the model so that DDP sees the loss computation as forward()."""

    def __init__(self, task: Task) -> None:
        super().__init__()
        self.inner, self.task = task.model, task

    def forward(self, batch: dict, generator: torch.Generator) -> dict[str, torch.Tensor]:
        return self.task.loss(batch, self.inner, generator)


def pick_device(spec: str, local_rank: int = 0) -> torch.device:
    if spec == "auto":
        return torch.device(f"cuda:{local_rank}") if torch.cuda.is_available() else torch.device("cpu")
    return torch.device(spec)


def _distributed() -> tuple[int, int, int]:
    world = int(os.environ.get("WORLD_SIZE", "1"))
    if world > 1 and not dist.is_initialized():
        dist.init_process_group("nccl" if torch.cuda.is_available() else "gloo")
    return (dist.get_rank(), world, int(os.environ.get("LOCAL_RANK", "0"))) if world > 1 else (0, 1, 0)


def cosine_lr(cfg: TrainConfig, step: int, total: int) -> float:
    return cfg.lr_min + 0.5 * (cfg.lr - cfg.lr_min) * (1.0 + math.cos(math.pi * min(step / max(total, 1), 1.0)))


# settings that change what the network learns from, so a resume must keep the run's own (checkpoints older than a
# setting read as its default)
KEPT_ON_RESUME = ("estimated_normals", "dropout", "crop_fixtures", "fixture_flags")


def _check_kept_settings(out: Path, trained: dict, cfg: TrainConfig) -> None:
    for name in KEPT_ON_RESUME:
        was, now = trained.get(name, TrainConfig.__dataclass_fields__[name].default), getattr(cfg, name)
        if was != now:
            flag = "--" + name.replace("_", "-")
            setting = f"{'with' if was else 'without'} {flag}" if isinstance(now, bool) else f"with {flag} {was:g}"
            raise ValueError(f"{out}/last.pt was trained {setting}; resume with the run's own setting")


def train(cfg: TrainConfig, resume: bool = False, log=print) -> dict:
    """Train to the end of cfg.epochs; returns the final metrics."""
    rank, world, local_rank = _distributed()
    device = pick_device(cfg.device, local_rank)
    out = Path(cfg.out)
    train_objs, val_objs, _ = split_objects(Path(cfg.data), cfg.split)
    if not train_objs:
        raise ValueError(f"split {cfg.split} has no training objects in {cfg.data}")
    torch.manual_seed(cfg.seed)
    train_set, val_set = make_datasets(cfg, train_objs, val_objs)
    dhash = data_hash(Path(cfg.data))
    extra_hash = data_hash(Path(cfg.support_scenes)) if cfg.support_scenes else None
    sentences = SentenceTable(train_set.sentences() + val_set.sentences(), cache=out if rank == 0 else None)
    task = make_task(cfg, sentences)
    task.model.to(device)
    if hasattr(task, "to"):
        task.to(device)
    if cfg.limit:
        train_set = Subset(train_set, task.subset_indices(len(train_set), cfg.limit))
    val_subset = Subset(val_set, task.validation_indices(len(val_set), cfg.val_items))
    net = _LossNet(task)
    if world > 1:
        net = nn.parallel.DistributedDataParallel(net, device_ids=[device.index] if device.type == "cuda" else None)
    optim = torch.optim.Adam(task.model.parameters(), lr=cfg.lr, weight_decay=cfg.weight_decay)
    if hasattr(task, "batch_sampler"):  # batches the task composes itself (the evaluator's categories)
        if world > 1:
            raise ValueError(f"{cfg.model} trains in one process (its batches are drawn by category)")
        sampler = task.batch_sampler(_item_categories(train_set))
        loader = DataLoader(train_set, batch_sampler=sampler, collate_fn=collate, num_workers=cfg.workers)
    else:
        sampler = DistributedSampler(train_set, world, rank, seed=cfg.seed) if world > 1 else RandomSampler(
            train_set, generator=torch.Generator().manual_seed(cfg.seed))
        loader = DataLoader(train_set, batch_size=cfg.batch, sampler=sampler, collate_fn=collate,
                            num_workers=cfg.workers, drop_last=len(train_set) >= cfg.batch * world)
    total_steps = cfg.epochs * len(loader)
    average = TailAverage(task.model, total_steps, cfg.average_last) if cfg.average_last else None
    start_epoch, step, seconds, metrics = 0, 0, 0.0, {}
    if resume and (out / "last.pt").is_file():
        ck = checkpoint.load(out / "last.pt")
        if ck.get("data_hash") != dhash:
            raise ValueError(f"{out}/last.pt was trained on other data; start a new run directory")
        if ck.get("support_scenes_hash") != extra_hash:
            raise ValueError(f"{out}/last.pt was trained on other support scenes (or {'without' if extra_hash else 'with'} "
                             "--support-scenes); start a new run directory")
        if (average is not None) != ("average" in ck):
            raise ValueError(f"{out}/last.pt was trained {'without' if average else 'with'} --average-last; "
                             "resume with the run's own setting")
        _check_kept_settings(out, ck.get("train_config", {}), cfg)
        task.model.load_state_dict(ck["model"])
        optim.load_state_dict(ck["optimizer"])
        if average is not None and ck.get("average_first_step") == average.first_step:
            average.load_state_dict(ck["average"])
        elif average is not None and rank == 0:  # another schedule: its mean began elsewhere
            log(f"the weight mean starts again at step {average.first_step} (the schedule changed)")
        start_epoch, step, seconds, metrics = ck["epoch"], ck["step"], ck["seconds"], ck.get("metrics", {})
        if rank == 0:
            log(f"resuming {cfg.model} at epoch {start_epoch + 1}/{cfg.epochs}")
    generator = torch.Generator(device=device).manual_seed(cfg.seed * 1000 + rank)
    for epoch in range(start_epoch, cfg.epochs):
        started = time.perf_counter()
        if hasattr(sampler, "set_epoch"):
            sampler.set_epoch(epoch)
        (train_set.dataset if isinstance(train_set, Subset) else train_set).epoch = epoch
        task.model.train()
        running = []
        bar = tqdm(loader, desc=f"{cfg.model} epoch {epoch + 1}/{cfg.epochs}", disable=rank != 0, leave=False)
        for batch in bar:
            for g in optim.param_groups:
                g["lr"] = cosine_lr(cfg, step, total_steps)
            terms = net(batch, generator)
            optim.zero_grad(set_to_none=True)
            terms["total"].backward()
            optim.step()
            step += 1
            if average is not None:
                average.update(task.model, step)
            running.append(float(terms["total"].detach()))
            bar.set_postfix(loss=f"{sum(running[-20:]) / len(running[-20:]):.4f}")
        seconds += time.perf_counter() - started
        if rank == 0:
            metrics = {"epoch": epoch + 1, "step": step, "train_loss": sum(running) / max(len(running), 1),
                       **{f"val_{k}": v for k, v in _validate_shipped(task, val_subset, cfg, average).items()},
                       "lr": cosine_lr(cfg, step, total_steps), "seconds": round(seconds, 1),
                       **({"averaged_steps": average.count} if average is not None else {})}
            _log_csv(out / "metrics.csv", metrics)
            log("  ".join(f"{k} {v:.4g}" if isinstance(v, float) else f"{k} {v}" for k, v in metrics.items()))
            state = {"format": checkpoint.FORMAT, "kind": cfg.model, "model": task.model.state_dict(),
                     "optimizer": optim.state_dict(), "epoch": epoch + 1, "step": step, "seconds": seconds,
                     "model_config": task.model_config(), "train_config": cfg.to_dict(),
                     "data_hash": dhash, "metrics": metrics, "sentence_encoder": "minilm"}
            if extra_hash is not None:
                state["support_scenes_hash"] = extra_hash
            if average is not None:
                state["average"], state["average_first_step"] = average.state_dict(), average.first_step
            checkpoint.save_atomic(state, out / "last.pt")
            if cfg.keep_epochs:
                checkpoint.save_atomic(checkpoint.inference_state(_shipped(state)), out / f"epoch_{epoch + 1}.pt")
        if world > 1:
            dist.barrier()
    if rank == 0:
        final = checkpoint.load(out / "last.pt")
        if "average" in final:  # its validation figures were the mean's, so they stay with model.pt
            unaveraged = {**final, "metrics": {k: v for k, v in final["metrics"].items() if not k.startswith("val_")}}
            checkpoint.save_atomic(checkpoint.inference_state(unaveraged), out / "model_unaveraged.pt")
        checkpoint.save_atomic(checkpoint.inference_state(_shipped(final)), out / "model.pt")
    if world > 1:
        dist.destroy_process_group()
    return metrics


def _item_categories(items) -> list[str]:
    if isinstance(items, Subset):
        every = items.dataset.item_categories()
        return [every[i] for i in items.indices]
    return items.item_categories()


def _shipped(state: dict) -> dict:
    """The state whose weights ship: the tail mean once it holds a step, else the training weights."""
    mean = saved_mean(state["average"]) if "average" in state else None
    return state if mean is None else {**state, "model": mean}


def _validate_shipped(task: Task, items, cfg: TrainConfig, average: TailAverage | None) -> dict[str, float]:
    """Validation of the weights that would ship now: the tail mean once it holds a step."""
    if average is None or average.count == 0:
        return _validate(task, items, cfg)
    own, task.model = task.model, average.module  # the task validates whichever model it holds
    try:
        return _validate(task, items, cfg)
    finally:
        task.model = own


@torch.no_grad()
def _validate(task: Task, items, cfg: TrainConfig) -> dict[str, float]:
    if len(items) == 0:
        return {}
    task.model.eval()
    generator = torch.Generator(device=next(task.model.parameters()).device).manual_seed(12345)
    sums: dict[str, float] = {}
    count = 0
    for batch in DataLoader(items, batch_size=cfg.batch, collate_fn=collate):
        n = len(batch["points"])  # every kind's items carry their cloud
        for k, v in task.validate(batch, generator).items():
            sums[k] = sums.get(k, 0.0) + v * n
        count += n
    task.model.train()
    return {k: v / count for k, v in sums.items()}


def _log_csv(path: Path, row: dict) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    new = not path.exists()
    with path.open("a", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(row))
        if new:
            w.writeheader()
        w.writerow(row)
