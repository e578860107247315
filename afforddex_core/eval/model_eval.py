"""Evaluate trained AFM and GFMs on a split's test objects of unseen categories.

Affordance: Point IoU (threshold 0.5) of AFM predictions (AffordanceFlow.predict: samples on random
subsets of the training cloud size, averaged) against the ground truth on full 4096-point scene clouds,
one sentence per group. Grasps: for each evaluated scene, the group of its first grasp; the
pipeline's own AFM affordance conditions GFM; `grasps` samples per group, raw and after the
affordance-guided optimisation; max penetration (object surface samples), simulation success (both
criteria), Q1 (eval/force_closure.py), the hand chamfer to the nearest ground-truth grasp (all four per
grasp by benchmark/scene.score), the share of grasps whose hand reaches more than 1 mm under the table top (the
scenes' z = 0; the simulation has no table, so it can count such grasps as held), the diversity of the group's samples and the hand chamfer moved by the
optimisation. Objects are taken in name order, every
`stride`-th from the `offset`-th, so that runs are reproducible and sized to fit.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import torch
from tqdm import tqdm

from afforddex_core.affordance.metrics import point_iou
from afforddex_core.benchmark.scene import Outcomes, load_case, score
from afforddex_core.data.datasets import direction_one_hot, load_scene
from afforddex_core.data.scene_index import read_scene_index
from afforddex_core.eval.feature_metrics import GROUND_TRUTH, FeatureMetrics
from afforddex_core.eval.grasp_metrics import hand_chamfer
from afforddex_core.grasp.encoding import GraspCoder
from afforddex_core.grasp.optimize import OptimizeConfig, optimize_grasps
from afforddex_core.hand.config import load_hand_config
from afforddex_core.hand.model import HandModel
from afforddex_core.model_files import load_model
from afforddex_core.text import get_text_encoder
from afforddex_core.training.data import split_objects

SCENE_TABLE_Z = 0.0  # m: the dataset's scenes stand their object on a table top at z = 0
UNDER_TABLE_M = 0.001  # a hand deeper than this under the table top counts as under it


@dataclass
class EvalConfig:
    data: str
    release: str
    split: str = "open_set_a"
    stride: int = 2  # every stride-th unseen test object
    offset: int = 0  # from the offset-th (0 <= offset < stride)
    grasps: int = 4  # samples per group
    iterations: int = 200
    afm_steps: int = 10
    gfm_steps: int = 20
    seed: int = 0
    objects: str = "unseen"  # unseen: the split's unseen-category test objects; val: its seen-category ones; all
    afm_temperature: float | None = None  # AFM starting-noise scale (None: the checkpoint's)
    gfm_temperature: float | None = None  # GFMs' starting-noise scale (None: each checkpoint's)
    affordance_only: bool = False  # only the AFM Point IoU (no grasps)
    compiled: bool = False  # torch.compile the GFMs' networks and the optimisation (as PlannerConfig.compiled)


@dataclass
class MethodResult:
    name: str
    raw: dict[str, list] = field(default_factory=lambda: {"pen": [], "all6": [], "paper": [], "q1": [], "cd": [],
                                                          "div": [], "table": []})
    opt: dict[str, list] = field(default_factory=lambda: {"pen": [], "all6": [], "paper": [], "q1": [], "cd": [],
                                                          "div": [], "table": [], "moved": []})

    def add(self, stage: str, o: Outcomes) -> None:
        d = getattr(self, stage)
        d["pen"] += o.penetration.tolist()
        d["all6"] += o.all_six.tolist()
        d["paper"] += o.paper.tolist()
        d["q1"] += o.q1.tolist()
        d["cd"] += o.gt_chamfer.tolist()
        d["div"].append(o.diversity)

    def summary(self) -> dict[str, float]:
        out = {}
        for stage, d in (("raw", self.raw), ("opt", self.opt)):
            pen = np.asarray(d["pen"])
            out[f"{stage}_median_pen_mm"] = float(np.median(pen) * 1e3) if len(pen) else float("nan")
            out[f"{stage}_mean_pen_mm"] = float(pen.mean() * 1e3) if len(pen) else float("nan")
            out[f"{stage}_sim_paper_pct"] = float(100 * np.mean(d["paper"])) if d["paper"] else float("nan")
            out[f"{stage}_sim_all6_pct"] = float(100 * np.mean(d["all6"])) if d["all6"] else float("nan")
            out[f"{stage}_q1"] = float(np.mean(d["q1"])) if d["q1"] else float("nan")
            out[f"{stage}_gt_chamfer_cm"] = float(100 * np.mean(d["cd"])) if d["cd"] else float("nan")
            out[f"{stage}_under_table_pct"] = (float(100 * np.mean(np.asarray(d["table"]) > UNDER_TABLE_M))
                                               if d["table"] else float("nan"))
            for key, attr in (("dt_cm", "translation_cm"), ("dr_deg", "rotation_deg"), ("dq_deg", "joints_deg")):
                out[f"{stage}_{key}"] = float(np.mean([getattr(v, attr) for v in d["div"]])) if d["div"] else float("nan")
        if self.opt["moved"]:
            out["opt_moved_chamfer_cm"] = float(np.mean(self.opt["moved"]) * 100)
        out["grasps"] = len(self.raw["pen"])
        return out


def eval_scenes(data: str | Path, split: str, objects: str, stride: int, offset: int = 0) -> list[dict]:
    """The first scene of each chosen object of `split` ("unseen": its unseen-category test objects; "val": its
    seen-category ones; "all": every object of `data`, e.g. a scene directory of one's own held-out objects), in
    object-name order, every `stride`-th from the `offset`-th (so `stride` 2, `offset` 1 is the half that
    `stride` 2 alone leaves out)."""
    if objects not in ("unseen", "val", "all"):
        raise ValueError(f"objects must be 'unseen', 'val' or 'all', got {objects!r}")
    if not 0 <= offset < stride:
        raise ValueError(f"offset must lie in [0, stride), got offset {offset} with stride {stride}")
    index = read_scene_index(data)
    if objects == "all":
        chosen = {s["object"] for s in index}
    else:
        _, val, unseen = split_objects(Path(data), split)
        chosen = unseen if objects == "unseen" else val
    first = {}
    for s in index:  # the first scene of each chosen object
        if s["object"] in chosen and s["object"] not in first and s["grasps"] > 0:
            first[s["object"]] = s
    chosen_scenes = [first[o] for o in sorted(first)][offset::stride]
    if not chosen_scenes:
        what = {"unseen": "unseen-category test", "val": "seen-category test", "all": ""}[objects]
        raise ValueError(f"{data} holds no scene with grasps of {split}'s {what} objects".replace("  ", " ")
                         + (f" ({len(chosen)} such objects)" if objects != "all" else "")
                         + ("; --objects all evaluates every object of a scene directory" if objects != "all" else ""))
    return chosen_scenes


def evaluate(cfg: EvalConfig, afm_path: Path, gfms: dict[str, Path], log: Callable[[str], None] = print,
             optimize: OptimizeConfig | None = None, evaluator_path: Path | None = None) -> dict:
    """`evaluator_path`: a trained evaluator, for FID and R-precision (None: without them)."""
    torch.manual_seed(cfg.seed)
    scenes = eval_scenes(cfg.data, cfg.split, cfg.objects, cfg.stride, cfg.offset)  # before any model is loaded
    afm, _ = load_model(afm_path, kind="afm", role="the AFM")
    nets = {} if cfg.affordance_only else {name: load_model(p, kind="gfm", role=name)[0] for name, p in gfms.items()}
    text = get_text_encoder("minilm")
    hand_cfg = load_hand_config("leap_right")
    features = None
    if evaluator_path is not None and not cfg.affordance_only:
        features = FeatureMetrics(load_model(evaluator_path)[0], hand_cfg, text)
    light = HandModel(dataclasses.replace(hand_cfg, surface_points=512))
    dense = HandModel(hand_cfg)
    coder = GraspCoder(light.lower, light.upper)
    base = optimize or OptimizeConfig()
    ocfg = dataclasses.replace(base, iterations=cfg.iterations, compiled=cfg.compiled or base.compiled)
    if cfg.compiled:
        for net in nets.values():
            net.compile_velocity()
    ious: list[float] = []
    part_ious: list[float] = []  # the ground-truth part mask as a predictor: an oracle reference
    map_groups: list[tuple[str, str]] = []  # each map's category and part, for the per-category figures
    results = {name: MethodResult(name) for name in nets}
    gen = torch.Generator().manual_seed(cfg.seed)
    for s in tqdm(scenes, desc="scenes"):
        z = load_scene(str(Path(cfg.data, "scenes", f"{s['scene']}.npz")))
        meta = z["meta"]
        pts = torch.from_numpy(z["points"])[None]
        normals = afm.cloud_normals(pts)  # as the planner makes them
        # affordance IoU: one sentence per group
        for g, group in enumerate(meta["groups"]):
            feats = afm.sentence_features(text, group["sentences"][0], meta["category"])
            pred = afm.predict(pts, feats, direction_one_hot(group["direction"])[None], cfg.afm_steps, gen,
                               cfg.afm_temperature, normals)[0]
            gt = torch.from_numpy(z["affordance"][g].astype(np.float32))[None]
            ious.append(float(point_iou(pred[None], gt)))
            part_ious.append(float(point_iou(torch.from_numpy(z["part_mask"][g].astype(np.float32))[None], gt)))
            map_groups.append((meta["category"], group["part"]))
        if cfg.affordance_only:
            continue
        # grasps for the group of the scene's first grasp, on the predicted affordance
        case = load_case(Path(cfg.data), Path(cfg.release), s, dense, z)
        g, group = case.group, meta["groups"][case.group]
        if features is not None:  # every group's guidance joins the pools; the ground truth of group g
            entries = [features.guidance(meta["category"], f"{h['part']}/{h['direction']}", h["sentences"][0])
                       for h in meta["groups"]]
            features.add(GROUND_TRUTH, entries[g], *case.gt_grasps(cfg.grasps), pts[0])
        feats, onehot = text.encode([group["sentences"][0]]), case.direction
        afm_feats = afm.sentence_features(text, group["sentences"][0], meta["category"])
        affordance = afm.predict(pts, afm_feats, onehot, cfg.afm_steps, gen, cfg.afm_temperature, normals)[0]
        idx = np.round(np.linspace(0, pts.shape[1] - 1, 512)).astype(int)
        for name, net in nets.items():
            with torch.no_grad():
                x, origin = net.sample(pts[:, idx], affordance[None, idx], feats, onehot, cfg.grasps, cfg.gfm_steps, gen,
                                        temperature=cfg.gfm_temperature)
                r, t, q = coder.decode(x, origin)
            refined = optimize_grasps(light, r, t, q, pts[0], affordance, ocfg)
            opt = (refined.rotation, refined.translation, refined.joints)
            for stage, grasps in (("raw", (r, t, q)), ("opt", opt)):
                results[name].add(stage, score(case, grasps, dense, light))
                with torch.no_grad():
                    getattr(results[name], stage)["table"] += light.depth_below(light.forward(*grasps),
                                                                                SCENE_TABLE_Z).tolist()
                if features is not None:
                    features.add(f"{name}/{stage}", entries[g], *grasps, pts[0])
            with torch.no_grad():
                raw_pose, opt_pose = (dense.forward(*(a.double() for a in grasp)) for grasp in ((r, t, q), opt))
                results[name].opt["moved"] += hand_chamfer(dense, raw_pose, opt_pose).numpy().tolist()
    return {"split": cfg.split, "objects": cfg.objects, "scenes": len(scenes), "affordance_items": len(ious),
            "point_iou": float(np.mean(ious)) if ious else float("nan"), "iou_threshold": 0.5,
            "afm_temperature": afm.cfg.temperature if cfg.afm_temperature is None else cfg.afm_temperature,
            "gfm_temperatures": {n: net.cfg.temperature if cfg.gfm_temperature is None else cfg.gfm_temperature
                                 for n, net in nets.items()},
            "afm_inference": f"{afm.cfg.subsets} random {afm.cfg.subset_points}-point subsets, averaged"
                             + ("" if afm.cfg.calibration.identity else
                                f"; calibrated: {afm.cfg.calibration.words()}")
                             + ("" if afm.support is None else f"; {afm.support.words()}"),
            "part_mask_oracle_iou": float(np.mean(part_ious)) if part_ious else float("nan"),
            "point_iou_by_category": iou_by_key([c for c, _ in map_groups], ious, part_ious),
            "point_iou_by_part": iou_by_key([f"{c}/{p}" for c, p in map_groups], ious, part_ious),
            "config": dataclasses.asdict(cfg), "optimize": dataclasses.asdict(ocfg), "methods": {n: r.summary() for n, r in results.items()},
            "feature_metrics": {} if features is None else features.summary(cfg.seed)}


def iou_by_key(keys: list[str], ious: list[float], oracle: list[float]) -> dict[str, dict]:
    """Per key (a category, or "category/part"): its maps, the AFM's mean Point IoU and the part-mask oracle's, in
    name order."""
    groups: dict[str, list[int]] = {}
    for i, k in enumerate(keys):
        groups.setdefault(k, []).append(i)
    return {k: {"maps": len(pick), "point_iou": float(np.mean([ious[i] for i in pick])),
                "part_mask_oracle_iou": float(np.mean([oracle[i] for i in pick]))} for k, pick in sorted(groups.items())}


def breakdown_table(result: dict, key: str) -> str:
    """A Markdown table of an evaluate() result's Point IoU per category ("category") or per category and part
    ("part"); "" for a result without it."""
    rows = result.get(f"point_iou_by_{key}") or {}
    if not rows:
        return ""
    lines = [f"| {'category/part' if key == 'part' else key} | maps | AFM Point IoU | part-mask oracle |",
             "|---|---|---|---|"]
    lines += [f"| {c} | {r['maps']} | {r['point_iou']:.3f} | {r['part_mask_oracle_iou']:.3f} |" for c, r in rows.items()]
    return "\n".join(lines)


def table(result: dict) -> str:
    """A Markdown table of an evaluate() result."""
    which = {"unseen": "unseen categories", "val": "seen-category test objects", "all": "objects (all of the scene "
             "directory)"}.get(result.get("objects", "unseen"), "objects")
    lines = [f"Evaluation on `{result['split']}` {which}: {result['scenes']} scenes, "
             f"AFM Point IoU (threshold {result['iou_threshold']}) {result['point_iou']:.3f} over "
             f"{result['affordance_items']} maps (the ground-truth part mask as a predictor, an oracle: "
             f"{result['part_mask_oracle_iou']:.3f}); AFM noise temperature {result.get('afm_temperature', 1.0)}; "
             f"GFM noise temperatures {result.get('gfm_temperatures', 'not recorded')}; "
             f"AFM inference: {result.get('afm_inference', 'not recorded')}",
             "", *[f"{t}\n" for t in (breakdown_table(result, "category"), breakdown_table(result, "part")) if t],
             "| method | stage | median max-pen (mm) | mean max-pen (mm) | sim success, paper (%) | "
             "sim success, all six (%) | Q1 | CD to the nearest ground truth (cm) | dt (cm) | dr (deg) | dq (deg) | "
             "hand moved by optimisation (cm) | hand under the table top (%) |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for name, m in result["methods"].items():
        for stage in ("raw", "opt"):
            moved = f"{m['opt_moved_chamfer_cm']:.2f}" if stage == "opt" and "opt_moved_chamfer_cm" in m else ""
            lines.append(f"| {name} | {'GFM' if stage == 'raw' else 'GFM + optimisation'} | "
                         f"{m[f'{stage}_median_pen_mm']:.2f} | {m[f'{stage}_mean_pen_mm']:.2f} | "
                         f"{m[f'{stage}_sim_paper_pct']:.1f} | {m[f'{stage}_sim_all6_pct']:.1f} | "
                         f"{m.get(f'{stage}_q1', float('nan')):.4f} | {m.get(f'{stage}_gt_chamfer_cm', float('nan')):.2f} | "
                         f"{m.get(f'{stage}_dt_cm', float('nan')):.2f} | "
                         f"{m.get(f'{stage}_dr_deg', float('nan')):.2f} | {m.get(f'{stage}_dq_deg', float('nan')):.2f} | "
                         f"{moved} | {m.get(f'{stage}_under_table_pct', float('nan')):.1f} |")
    fm = result.get("feature_metrics") or {}
    if fm:
        lines += ["", "In the evaluator's feature space (FID against the ground-truth grasps; R-precision in pools of 32):",
                  "", "| grasps | FID | top-1 | top-2 | top-3 |", "|---|---|---|---|---|"]
        for label, m in fm.items():
            fid = f"{m['fid']:.3f}" if "fid" in m else ""
            lines.append(f"| {label} | {fid} | {m['top1']:.3f} | {m['top2']:.3f} | {m['top3']:.3f} |")
    return "\n".join(lines)
