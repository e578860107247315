"""Choose an AFM's inference settings on categories it never trained on: the starting-noise temperature and
the map calibration (affordance/calibration.py: smoothing neighbours, the level that becomes 0.5: one for every
map, or each map's own Otsu level).

For each temperature the raw (uncalibrated) maps of the chosen scenes are predicted once; every calibration
of the grid is then scored on them by Point IoU at 0.5 against the ground truth, since a calibrated map is
>= 0.5 exactly where the smoothed raw map is >= the level. Meant for a split whose unseen categories are
held out for choosing models (open_set_a_dev), so that the test categories stay untouched.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from dataclasses import asdict, dataclass, replace
from pathlib import Path

import numpy as np
import torch
from scipy.spatial import cKDTree
from tqdm import tqdm

from afforddex_core.affordance.calibration import otsu_levels
from afforddex_core.affordance.metrics import IOU_THRESHOLD, point_iou
from afforddex_core.data.datasets import direction_one_hot, load_scene
from afforddex_core.eval.model_eval import eval_scenes
from afforddex_core.model_files import load_model
from afforddex_core.text import get_text_encoder

LEVELS = (0.3, 0.35, 0.4, 0.45, 0.5, 0.55, 0.6, 0.65, 0.7)
NEIGHBOURS = (0, 8, 16, 32)


@dataclass(frozen=True)
class TuneConfig:
    data: str
    split: str = "open_set_a_dev"
    objects: str = "unseen"
    stride: int = 1
    temperatures: tuple[float, ...] = (0.5,)
    levels: tuple[float, ...] = LEVELS
    neighbours: tuple[int, ...] = NEIGHBOURS
    steps: int = 10
    seed: int = 0
    mean_map: bool = False  # score the one-step mean maps (AFMConfig.mean_map) instead of the Euler samples
    otsu: bool = True  # also score each map's own Otsu level after each smoothing


@dataclass(frozen=True)
class SceneMaps:
    points: np.ndarray  # (N, 3)
    raw: torch.Tensor  # (G, N) uncalibrated AFM maps, one per group
    truth: torch.Tensor  # (G, N) ground-truth affordance
    support: torch.Tensor | None = None  # (N,) True where the AFM's support segmenter gates the map to 0
    cropped: bool = False  # the AFM reads only the points off `support` (crop_fixtures): calibrated among those


@dataclass(frozen=True)
class TuneRow:
    temperature: float
    neighbours: int
    level: float  # with `otsu`, only a constant map's level
    point_iou: float
    otsu: bool = False  # each map's own Otsu level


@dataclass(frozen=True)
class SceneInputs:
    """What the AFM reads of one scene, prepared once for every temperature."""

    points: torch.Tensor  # (1, N, 3)
    normals: torch.Tensor | None  # (1, N, 3), estimated from the cloud as at inference
    text: list[torch.Tensor]  # one (1, D) sentence feature per group
    direction: list[torch.Tensor]  # one (1, 6) one-hot per group
    truth: torch.Tensor  # (G, N) ground-truth affordance
    support: torch.Tensor | None = None  # (N,) where the AFM's support segmenter gates the map, if it has one


def scene_inputs(afm: torch.nn.Module, data: Path, scenes: Sequence[dict]) -> list[SceneInputs]:
    """Each scene's AFM inputs, one sentence per group (as eval/model_eval.py samples them)."""
    text = get_text_encoder("minilm")
    out = []
    for s in tqdm(scenes, desc="scenes and their normals"):
        z = load_scene(str(data / "scenes" / f"{s['scene']}.npz"))
        meta = z["meta"]
        pts = torch.from_numpy(z["points"])[None]
        groups = meta["groups"]
        normals = afm.cloud_normals(pts)
        out.append(SceneInputs(
            pts, normals,
            [afm.sentence_features(text, g["sentences"][0], meta["category"]) for g in groups],
            [direction_one_hot(g["direction"])[None] for g in groups],
            torch.from_numpy(z["affordance"].astype(np.float32)),
            None if afm.support is None else afm.support.support_mask(pts, normals)[0]))
    return out


def raw_maps(afm: torch.nn.Module, inputs: Sequence[SceneInputs], temperature: float, steps: int,
             seed: int) -> list[SceneMaps]:
    """Each scene's uncalibrated maps at one temperature (the generator restarts at `seed` for each)."""
    gen = torch.Generator().manual_seed(seed)
    out = []
    for s in tqdm(inputs, desc=f"maps at temperature {temperature:g}"):
        maps = [afm.predict(s.points, feats, direction, steps, gen, temperature, s.normals, calibrated=False)[0]
                for feats, direction in zip(s.text, s.direction, strict=True)]
        cropped = afm.cfg.crop_fixtures and s.support is not None
        out.append(SceneMaps(s.points[0].numpy(), torch.stack(maps), s.truth, s.support, cropped))
    return out


def marked(scene: SceneMaps, hits: torch.Tensor) -> torch.Tensor:
    """(G, N) float: the points a calibrated map marks (`hits`, bool), none on the scene's gated support."""
    return (hits if scene.support is None else hits & ~scene.support).float()


def smoothings(scene: SceneMaps, neighbours: Sequence[int]) -> Iterator[tuple[int, torch.Tensor]]:
    """(k, the scene's raw maps averaged over each point's k nearest points) for each k (0 or 1: unsmoothed),
    from one k-d tree query, as calibration.smooth computes them."""
    keep = kept_points(scene)
    widest = min(max(neighbours), len(keep))  # as calibration.smooth: no more neighbours than points
    near = None if widest <= 1 else keep[cKDTree(scene.points[keep]).query(scene.points[keep], k=widest)[1]]
    for k in neighbours:
        if k <= 1 or near is None:
            yield k, scene.raw
            continue
        smoothed = scene.raw.clone()
        smoothed[:, keep] = scene.raw[:, torch.from_numpy(near[:, :k])].mean(dim=-1)
        yield k, smoothed


def kept_points(scene: SceneMaps) -> np.ndarray:
    """The points a map is calibrated among: a cropped AFM's (crop_fixtures) off its gate, else all."""
    if scene.cropped and scene.support is not None:
        return np.flatnonzero(~scene.support.numpy())
    return np.arange(len(scene.points))


def score_grid(scenes: Sequence[SceneMaps], levels: Sequence[float], neighbours: Sequence[int]) -> dict[tuple[int, float], float]:
    """Mean Point IoU over all maps of every (neighbours, level) calibration."""
    ious: dict[tuple[int, float], list[float]] = {(k, lv): [] for k in neighbours for lv in levels}
    for s in scenes:
        for k, maps in smoothings(s, neighbours):
            for lv in levels:  # calibrated >= 0.5 exactly where the smoothed raw map >= lv
                ious[(k, lv)] += point_iou(marked(s, maps >= lv), s.truth, IOU_THRESHOLD).tolist()
    return {key: float(np.mean(v)) for key, v in ious.items()}


def score_otsu(scenes: Sequence[SceneMaps], neighbours: Sequence[int], fallback: float) -> dict[int, float]:
    """Mean Point IoU over all maps of each smoothing with each map's own Otsu level."""
    ious: dict[int, list[float]] = {k: [] for k in neighbours}
    for s in scenes:
        keep = kept_points(s)
        for k, maps in smoothings(s, neighbours):
            levels = otsu_levels(maps[:, keep], fallback)
            ious[k] += point_iou(marked(s, maps >= levels), s.truth, IOU_THRESHOLD).tolist()
    return {k: float(np.mean(v)) for k, v in ious.items()}


def tune(cfg: TuneConfig, afm_path: Path, log: Callable[[str], None] = print) -> dict:
    """Every grid setting's Point IoU on `cfg`'s scenes, best first, and the AFM's own settings' score."""
    afm, _ = load_model(afm_path, kind="afm", role="tune-afm scores an AFM")
    own = afm.cfg
    afm.cfg = replace(own, mean_map=cfg.mean_map)  # the sampler scored; the own settings' row keeps own calibration
    scenes = eval_scenes(cfg.data, cfg.split, cfg.objects, cfg.stride)  # refuses an empty choice itself
    temperatures = tuple(dict.fromkeys((*cfg.temperatures, own.temperature)))
    levels = tuple(sorted({*cfg.levels, own.calibration_level}))
    neighbours = tuple(sorted({*cfg.neighbours, own.smoothing_neighbours}))
    rows: list[TuneRow] = []
    maps_scored = 0
    inputs = scene_inputs(afm, Path(cfg.data), scenes)
    for temp in temperatures:
        maps = raw_maps(afm, inputs, temp, cfg.steps, cfg.seed)
        maps_scored = sum(len(m.raw) for m in maps)
        grid = score_grid(maps, levels, neighbours)
        rows += [TuneRow(temp, k, lv, iou) for (k, lv), iou in grid.items()]
        if cfg.otsu or own.otsu_level:
            otsu = score_otsu(maps, neighbours, own.calibration_level)
            rows += [TuneRow(temp, k, own.calibration_level, iou, otsu=True) for k, iou in otsu.items()]
        scored = [r.point_iou for r in rows if r.temperature == temp]
        log(f"temperature {temp:g}: best {max(scored):.4f} over {len(scored)} calibrations")
    rows.sort(key=lambda r: -r.point_iou)
    mine = next(r for r in rows if r.temperature == own.temperature and r.neighbours == own.smoothing_neighbours
                and r.level == own.calibration_level and r.otsu == own.otsu_level)
    return {"afm": str(afm_path), "split": cfg.split, "objects": cfg.objects, "mean_map": cfg.mean_map,
            "support_gate": afm.support is not None,
            "scenes": len(scenes), "maps": maps_scored, "iou_threshold": IOU_THRESHOLD, "config": asdict(cfg),
            "best": asdict(rows[0]), "own_settings": asdict(mine), "rows": [asdict(r) for r in rows]}


def tuning_table(result: dict, top: int = 10) -> str:
    """Markdown: the best `top` settings and the AFM's own."""
    lines = [f"AFM inference settings on `{result['split']}` {result['objects']} objects: {result['scenes']} scenes, "
             f"{result['maps']} maps, Point IoU at {result['iou_threshold']}; {sampler_words(result)}", "",
             "| temperature | smoothing neighbours | calibration level | Point IoU |", "|---|---|---|---|"]
    for r in result["rows"][:top]:
        lines.append(f"| {r['temperature']:g} | {r['neighbours']} | {level_words(r)} | {r['point_iou']:.4f} |")
    o = result["own_settings"]
    lines += ["", f"The AFM's own settings (temperature {o['temperature']:g}, {o['neighbours']} neighbours, level "
              f"{level_words(o)}): {o['point_iou']:.4f}"]
    return "\n".join(lines)


def level_words(row: dict) -> str:
    """A row's level: the number, or each map's Otsu level."""
    return "each map's Otsu" if row.get("otsu") else f"{row['level']:g}"


def sampler_words(result: dict) -> str:
    """How a tuning's maps were made: the one-step mean map or the Euler samples."""
    if result.get("mean_map"):
        return "one-step mean maps"
    steps = result.get("config", {}).get("steps")
    return f"{steps}-step flow samples" if steps else "flow samples"
