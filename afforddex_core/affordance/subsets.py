"""AFM inference on clouds larger than the training clouds: random subsets of the training cloud size.

The PointNet++ radii and neighbour counts hold at the training density, so a 4096-point cloud is seen as
random 1024-point subsets (all in one batch per flow), each subset's map spread back to every point by its
nearest subset point, and the maps averaged, then calibrated (calibration.py, the first flow's config). With several flows (an ensemble of AFMs, `ensemble.py`) the
subsets are dealt out among them in turn, so an ensemble costs about what one AFM does.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Protocol

import numpy as np
import torch
from scipy.spatial import cKDTree

from afforddex_core.affordance.calibration import calibrate


class SubsetSampler(Protocol):
    """What predict_on_subsets needs of an AFM: its config (subset_points, subsets, calibration) and its
    sampler."""

    cfg: object

    def sample(self, points: torch.Tensor, text: torch.Tensor, direction: torch.Tensor, steps: int | None,
               generator: torch.Generator | None, temperature: float | None,
               normals: torch.Tensor | None) -> torch.Tensor: ...


class SupportMasker(Protocol):
    """What predict_on_subsets needs of a support gate: a segmenter (support.py) or the known fixtures
    (fixtures/)."""

    def support_mask(self, points: torch.Tensor, normals: torch.Tensor | None = None) -> torch.Tensor: ...

    def words(self) -> str: ...


def subsets_per_flow(subsets: int, flows: int) -> int:
    """Each flow's share of the subsets: all flows get as many, together at least `subsets`."""
    return max(1, math.ceil(subsets / flows))


@torch.no_grad()
def predict_on_subsets(flows: Sequence[SubsetSampler], points: torch.Tensor, text: torch.Tensor,
                       direction: torch.Tensor, steps: int | None = None, generator: torch.Generator | None = None,
                       temperature: float | None = None, normals: torch.Tensor | None = None,
                       calibrated: bool = True, support: SupportMasker | None = None) -> torch.Tensor:
    """(B, N) affordance: the mean over `flows` of their maps on random subsets (see the module doc). The
    first flow's config gives the subset size and count and the calibration (skipped if not `calibrated`), and
    a calibrated map is set to 0 where `support` (a support segmenter, support.py) sees support; a flow trained
    on the clouds its gate leaves (crop_fixtures) reads only the points off it. A cloud of at most that size is
    sampled whole by every flow."""
    if not flows:
        raise ValueError("predict_on_subsets needs at least one AFM")
    if support is not None and getattr(flows[0].cfg, "crop_fixtures", False):
        return _on_kept_points(flows, points, text, direction, steps, generator, temperature, normals, calibrated,
                               support.support_mask(points, normals))
    raw = _averaged(flows, points, text, direction, steps, generator, temperature, normals)
    if not calibrated:
        return raw
    maps = calibrate(raw, points, flows[0].cfg.calibration)
    return maps if support is None else maps.masked_fill(support.support_mask(points, normals), 0.0)


def _on_kept_points(flows: Sequence[SubsetSampler], points: torch.Tensor, text: torch.Tensor,
                    direction: torch.Tensor, steps: int | None, generator: torch.Generator | None,
                    temperature: float | None, normals: torch.Tensor | None, calibrated: bool,
                    gated: torch.Tensor) -> torch.Tensor:
    """An AFM trained on the clouds its gate leaves (AFMConfig.crop_fixtures) reads only the points off the gate's
    support, `gated` (B, N): its map there, calibrated among those points, and 0 on the rest. Rows sharing one
    mask (one cloud under several instructions) go in one batch."""
    out = torch.zeros(points.shape[:2], device=points.device, dtype=points.dtype)
    rows = [torch.arange(len(points), device=points.device)] if bool((gated == gated[:1]).all()) else \
        [torch.tensor([b], device=points.device) for b in range(len(points))]
    for r in rows:
        keep = (~gated[r[0]]).nonzero()[:, 0]
        kept = points[r][:, keep]
        kept_normals = None if normals is None else normals[r][:, keep]
        raw = _averaged(flows, kept, text[r], direction[r], steps, generator, temperature, kept_normals)
        out[r[:, None], keep[None]] = calibrate(raw, kept, flows[0].cfg.calibration) if calibrated else raw
    return out


def _averaged(flows: Sequence[SubsetSampler], points: torch.Tensor, text: torch.Tensor, direction: torch.Tensor,
              steps: int | None, generator: torch.Generator | None, temperature: float | None,
              normals: torch.Tensor | None) -> torch.Tensor:
    b, n, _ = points.shape
    m, k = flows[0].cfg.subset_points, flows[0].cfg.subsets
    if n <= m or k < 1:
        maps = [f.sample(points, text, direction, steps, generator, temperature, normals) for f in flows]
        return torch.stack(maps).mean(dim=0)
    share = subsets_per_flow(k, len(flows))
    k = share * len(flows)
    clouds, subs, sub_normals = random_subsets(points, normals, m, k, generator)
    # subset j of cloud i sits at row i k + j; flow f takes the subsets j = f share .. (f + 1) share - 1
    rows = torch.arange(b * k, device=points.device).view(b, len(flows), share)
    maps = torch.empty(b * k, m, device=points.device, dtype=points.dtype)
    for f, flow in enumerate(flows):
        r = rows[:, f].reshape(-1)
        maps[r] = flow.sample(subs[r], text.repeat_interleave(share, dim=0),
                              direction.repeat_interleave(share, dim=0), steps, generator, temperature,
                              None if sub_normals is None else sub_normals[r])
    return spread_mean(maps, clouds, subs, k)


def random_subsets(points: torch.Tensor, normals: torch.Tensor | None, size: int, count: int,
                   generator: torch.Generator | None) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor | None]:
    """(clouds (B count, N, 3): each cloud repeated, subsets (B count, size, 3), their normals or None):
    `count` subsets of `size` distinct random points of each cloud (B, N, 3); subset j of cloud i at row i count + j.
    `normals` (B, N, C) may carry more point features than the normals (AFMConfig.fixture_flags)."""
    b, n, _ = points.shape
    keys = torch.rand((b * count, n), generator=generator, device=points.device)
    pick = keys.argsort(dim=-1)[:, :size, None]
    clouds = points.repeat_interleave(count, dim=0)
    subs = torch.gather(clouds, 1, pick.expand(-1, -1, 3))
    sub_normals = None if normals is None else \
        torch.gather(normals.repeat_interleave(count, dim=0), 1, pick.expand(-1, -1, normals.shape[-1]))
    return clouds, subs, sub_normals


def spread_mean(values: torch.Tensor, clouds: torch.Tensor, subsets: torch.Tensor, count: int) -> torch.Tensor:
    """(B, N): per-subset-point values (B count, size) spread to every cloud point by its nearest subset point,
    then averaged over each cloud's `count` subsets (random_subsets' layout)."""
    nearest = nearest_subset_point(clouds, subsets)  # (B count, N)
    b = clouds.shape[0] // count
    return torch.gather(values, 1, nearest).view(b, count, clouds.shape[1]).mean(dim=1)


def nearest_subset_point(clouds: torch.Tensor, subsets: torch.Tensor) -> torch.Tensor:
    """(B, N) index of each cloud point's nearest point of its subset, clouds (B, N, 3), subsets (B, M, 3): by a
    k-d tree on a CPU (a 4096-point cloud's four subsets in about 12 ms on 2 cores, against about 75 ms for the
    full distance matrix), by the distance matrix on a GPU."""
    if clouds.device.type != "cpu":
        return torch.cdist(clouds, subsets).argmin(dim=-1)
    c, s = clouds.detach().numpy(), subsets.detach().numpy()
    workers = torch.get_num_threads()
    index = np.stack([cKDTree(sub).query(cloud, workers=workers)[1] for sub, cloud in zip(s, c, strict=True)])
    return torch.from_numpy(index).to(torch.int64)
