"""`afforddex bench-hand`: timings of the hand model on this machine (median of repeats)."""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import torch

from afforddex_core.hand.model import HandModel
from afforddex_core.hand.object_sdf import SdfGrid


@dataclass(frozen=True)
class Timing:
    name: str
    batch: int
    median_ms: float
    p90_ms: float


def _time(fn, repeats: int) -> tuple[float, float]:
    fn()  # warm-up
    samples = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        samples.append((time.perf_counter() - t) * 1e3)
    return float(np.median(samples)), float(np.percentile(samples, 90))


def random_poses(model: HandModel, batch: int, seed: int = 0, requires_grad: bool = False):
    g = torch.Generator().manual_seed(seed)
    rot = torch.randn(batch, 6, generator=g, dtype=model.dtype)
    trans = torch.randn(batch, 3, generator=g, dtype=model.dtype) * 0.02
    q = model.lower + (model.upper - model.lower) * torch.rand(batch, model.n_dofs, generator=g, dtype=model.dtype)
    for t in (rot, trans, q):
        t.requires_grad_(requires_grad)
    return rot, trans, q


def sphere_object(n: int = 4096, radius: float = 0.04, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    p = np.random.default_rng(seed).normal(size=(n, 3))
    p /= np.linalg.norm(p, axis=1, keepdims=True)
    return p * radius + np.array([0.05, 0.0, -0.06]), p


def run(hand: str = "leap", repeats: int = 20, object_points: int = 4096) -> list[Timing]:
    model = HandModel(hand)
    pts, nrm = sphere_object(object_points)
    sdf = SdfGrid.from_points(pts, nrm, resolution=64)
    obj = torch.tensor(pts, dtype=model.dtype)
    out: list[Timing] = []

    def fk(b):
        r, t, q = random_poses(model, b)
        return lambda: model.forward(r, t, q)

    def surface(b, backward):
        r, t, q = random_poses(model, b, requires_grad=backward)

        def go():
            p, _, _ = model.surface_points(model.forward(r, t, q))
            if backward:
                p.sum().backward()
        return go

    def surface_sdf(b):
        r, t, q = random_poses(model, b, requires_grad=True)

        def go():
            pose = model.forward(r, t, q)
            (model.distance_to_sdf(pose, sdf).clamp_max(0).sum() + model.surface_points(pose)[0].sum()).backward()
        return go

    def object_distance(b, backward):
        r, t, q = random_poses(model, b, requires_grad=backward)

        def go():
            d = model.signed_distance(model.forward(r, t, q), obj)
            if backward:
                torch.relu(-d).sum().backward()
        return go

    cases = [("FK (all links)", 1024, fk(1024)), ("surface points, forward", 64, surface(64, False)),
             ("surface points, forward+backward", 64, surface(64, True)),
             ("surface points + object SDF grid, forward+backward", 64, surface_sdf(64)),
             (f"object ({object_points} pts) signed distance to hand, forward", 64, object_distance(64, False)),
             (f"object ({object_points} pts) signed distance to hand, forward+backward", 64, object_distance(64, True))]
    for name, b, fn in cases:
        med, p90 = _time(fn, repeats)
        out.append(Timing(name, b, med, p90))
    return out
