"""`afforddex bench-fusion`: time fusing five 640x480 frames into a 4096-point cloud."""

from __future__ import annotations

import time

import numpy as np

from afforddex_core.perception.camera import Intrinsics
from afforddex_core.perception.demo_scene import mug_scene
from afforddex_core.perception.fusion import FusionConfig, fuse_frames
from afforddex_core.perception.placements import paper_five_views


def five_view_frames(noise_std: float = 0.0015):
    scene = mug_scene()
    poses = paper_five_views((-0.04, -0.04, 0.0), (0.04, 0.075, 0.10))
    return [scene.render(p, Intrinsics.default(), noise_std, seed=i).frame for i, p in enumerate(poses)]


def run(repeats: int = 20, config: FusionConfig = FusionConfig()) -> dict[str, float]:
    frames = five_view_frames()
    fuse_frames(frames, config)  # warm-up
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        cloud = fuse_frames(frames, config)
        times.append((time.perf_counter() - t) * 1e3)
    return {"frames": len(frames), "points": len(cloud.points), "min_ms": float(np.min(times)),
            "median_ms": float(np.median(times)), "max_ms": float(np.max(times))}
