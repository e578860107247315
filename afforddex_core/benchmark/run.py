"""Run the benchmark's methods on a split's test scenes and collect every figure.

Scenes: the first scene of every `stride`-th test object (of the unseen categories where the split has
them), in name order. Each scene is one case: the group of its first grasp, its first sentence. Every
method's map comes from its AFM variant (or the ground truth, or none), its GFM samples `grasps` grasps,
and the affordance-guided optimisation refines them where the method has it. The random generators are
seeded per (seed, scene, what is sampled): a method's numbers do not depend on which others run with it.
Two references run on the same cases: the ground-truth grasps and random hand poses.
"""

from __future__ import annotations

import dataclasses
import time
import zlib
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import torch
from scipy.spatial.transform import Rotation
from tqdm import tqdm

from afforddex_core.affordance.metrics import point_iou
from afforddex_core.benchmark.methods import GROUND_TRUTH, METHODS, Method, model_path
from afforddex_core.benchmark.scene import Case, Grasps, Outcomes, load_case, score
from afforddex_core.data.scene_index import read_scene_index
from afforddex_core.eval.feature_metrics import GROUND_TRUTH as FEATURE_GT
from afforddex_core.eval.feature_metrics import FeatureMetrics
from afforddex_core.grasp.encoding import GraspCoder
from afforddex_core.grasp.optimize import OptimizeConfig, optimize_grasps
from afforddex_core.hand.config import load_hand_config
from afforddex_core.hand.model import HandModel
from afforddex_core.model_files import load_model, shipped_dir
from afforddex_core.text import get_text_encoder
from afforddex_core.training.data import split_objects

REFERENCES = {"ground_truth": "ground-truth grasps (reference)", "random": "random hand poses (reference)"}


@dataclass(frozen=True)
class BenchConfig:
    data: str = "dataset/scenes"
    release: str = "dataset/release"
    split: str = "open_set_a"  # whose test objects
    model_split: str | None = None  # whose trained models (None: the same split; one-shot compares two)
    models_root: str = "benchmark"
    stride: int = 2
    grasps: int = 4
    iterations: int = 200
    afm_steps: int = 10
    gfm_steps: int = 20
    # every flow GFM samples at this starting-noise scale, whatever its checkpoint says, so that the methods
    # compare alike (1: the training prior, the paper's protocol; the shipped GFMs sample at 0.5 elsewhere)
    gfm_temperature: float = 1.0
    seed: int = 0
    evaluator: str | None = None  # for FID and R-precision (None: the shipped one)


@dataclass
class _Tally:
    pen: list = field(default_factory=list)
    all6: list = field(default_factory=list)
    paper: list = field(default_factory=list)
    q1: list = field(default_factory=list)
    cd: list = field(default_factory=list)
    div: list = field(default_factory=list)
    seconds: list = field(default_factory=list)

    def add(self, o: Outcomes, seconds: float) -> None:
        self.pen += o.penetration.tolist()
        self.all6 += o.all_six.tolist()
        self.paper += o.paper.tolist()
        self.q1 += o.q1.tolist()
        self.cd += o.gt_chamfer.tolist()
        self.div.append(o.diversity)
        self.seconds.append(seconds)

    def summary(self) -> dict[str, float]:
        pen = np.asarray(self.pen)
        return {"grasps": len(pen), "sim_paper_pct": 100 * float(np.mean(self.paper)),
                "sim_all6_pct": 100 * float(np.mean(self.all6)), "q1": float(np.mean(self.q1)),
                "pen_mean_cm": 100 * float(pen.mean()), "pen_median_mm": 1000 * float(np.median(pen)),
                "cd_cm": 100 * float(np.mean(self.cd)),
                "dt_cm": float(np.mean([d.translation_cm for d in self.div])),
                "dr_deg": float(np.mean([d.rotation_deg for d in self.div])),
                "dq_deg": float(np.mean([d.joints_deg for d in self.div])),
                "seconds_per_case": float(np.mean(self.seconds))}


def benchmark_scenes(data: Path, split: str, stride: int) -> list[dict]:
    """The first scene with grasps of every stride-th test object (unseen categories where there are)."""
    _, seen_test, unseen_test = split_objects(Path(data), split)
    chosen = unseen_test or seen_test
    first: dict[str, dict] = {}
    for s in read_scene_index(data):
        if s["object"] in chosen and s["object"] not in first and s["grasps"] > 0:
            first[s["object"]] = s
    return [first[o] for o in sorted(first)][::stride]


def _generator(seed: int, scene: int, what: str) -> torch.Generator:
    return torch.Generator().manual_seed(seed * 1_000_003 + scene * 7919 + zlib.crc32(what.encode()))


def random_grasps(case: Case, hand: HandModel, count: int, seed: int) -> Grasps:
    """Random hand poses around the object: uniform rotations, the palm 3 cm outside the object's bounding
    sphere in a uniform direction, joints uniform within their limits."""
    rng = np.random.default_rng(seed)
    centre = 0.5 * (case.surface.min(0) + case.surface.max(0))
    radius = float(np.linalg.norm(case.surface - centre, axis=1).max())
    d = rng.normal(size=(count, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    lo, hi = hand.lower.double().numpy(), hand.upper.double().numpy()
    return (torch.from_numpy(Rotation.random(count, random_state=rng).as_matrix()),
            torch.from_numpy(centre + d * (radius + 0.03)), torch.from_numpy(rng.uniform(lo, hi, (count, len(lo)))))


class Benchmark:
    def __init__(self, cfg: BenchConfig, methods: list[Method]) -> None:
        self.cfg = cfg
        model_split = cfg.model_split or cfg.split
        paths = {k: model_path(k, model_split, Path(cfg.models_root)) for m in methods for k in m.models()}
        self.missing = {m.key: [k for k in m.models() if paths[k] is None] for m in methods}
        self.methods = [m for m in methods if not self.missing[m.key]]
        self.missing = {k: v for k, v in self.missing.items() if v}
        loaded = {k: load_model(p) for k, p in paths.items() if p is not None}
        self.models = {k: model for k, (model, _) in loaded.items()}
        self.map_kind = {k: meta["train_config"].get("target", "affordance") for k, (_, meta) in loaded.items()
                         if meta["kind"] == "afm"}
        hand_cfg = load_hand_config("leap_right")
        self.text = get_text_encoder("minilm")
        self.dense = HandModel(hand_cfg)
        self.light = HandModel(dataclasses.replace(hand_cfg, surface_points=512))
        self.coder = GraspCoder(self.light.lower, self.light.upper)
        evaluator = Path(cfg.evaluator) if cfg.evaluator else shipped_dir() / "evaluator.pt"
        self.features = FeatureMetrics(load_model(evaluator)[0], hand_cfg, self.text)
        self.optimize = dataclasses.replace(OptimizeConfig(), iterations=cfg.iterations)
        self.tallies = {k: _Tally() for k in [*REFERENCES, *(m.key for m in self.methods)]}
        self.ious: dict[str, dict[str, list[float]]] = {}

    def _map(self, source: str | None, case: Case, index: int) -> torch.Tensor:
        n = case.points.shape[1]
        if source is None:
            return torch.zeros(n)
        if source == GROUND_TRUTH:
            return torch.from_numpy(case.target("affordance")[0])
        afm = self.models[source]
        text = afm.sentence_features(self.text, case.sentence, case.category)
        pred = afm.predict(case.points, text, case.direction, self.cfg.afm_steps,
                           _generator(self.cfg.seed, index, source), normals=afm.cloud_normals(case.points))[0]
        iou = self.ious.setdefault(source, {"affordance": [], "own": []})
        iou["affordance"].append(float(point_iou(pred[None], torch.from_numpy(case.target("affordance")[0])[None])))
        iou["own"].append(max(float(point_iou(pred[None], torch.from_numpy(t)[None]))
                              for t in case.target(self.map_kind[source])))
        return pred

    def _add(self, key: str, case: Case, entry: int, grasps: Grasps, seconds: float) -> None:
        self.tallies[key].add(score(case, grasps, self.dense, self.light), seconds)
        self.features.add(key, entry, *grasps, case.points[0])

    def run_case(self, index: int, case: Case) -> None:
        text = self.text.encode([case.sentence])
        entries = [self.features.guidance(case.category, f"{h['part']}/{h['direction']}", h["sentences"][0])
                   for h in case.z["meta"]["groups"]]
        entry = entries[case.group]
        gt = case.gt_grasps(self.cfg.grasps)
        self.tallies["ground_truth"].add(score(case, gt, self.dense, self.light), 0.0)
        self.features.add(FEATURE_GT, entry, *gt, case.points[0])
        self._add("random", case, entry, random_grasps(case, self.light, self.cfg.grasps, self.cfg.seed + index), 0.0)
        maps = {src: self._map(src, case, index) for src in dict.fromkeys(m.maps for m in self.methods)}
        idx = torch.linspace(0, case.points.shape[1] - 1, 512).round().long()
        for key in dict.fromkeys(m.sample_key() for m in self.methods):
            source, gfm_key, sampler = key
            users = [m for m in self.methods if m.sample_key() == key]
            start = time.perf_counter()
            with torch.no_grad():
                x, origin = self.models[gfm_key].sample(
                    case.points[:, idx], maps[source][None, idx], text, case.direction, self.cfg.grasps,
                    self.cfg.gfm_steps, _generator(self.cfg.seed, index, f"{gfm_key}/{sampler}"), sampler=sampler,
                    temperature=self.cfg.gfm_temperature)
                raw = self.coder.decode(x, origin)
            sampled = time.perf_counter() - start
            refined, optimised = None, 0.0
            if any(m.optimise for m in users):
                start = time.perf_counter()
                out = optimize_grasps(self.light, *raw, case.points[0], maps[source], self.optimize)
                refined, optimised = (out.rotation, out.translation, out.joints), time.perf_counter() - start
            for m in users:
                self._add(m.key, case, entry, refined if m.optimise else raw,
                          sampled + (optimised if m.optimise else 0.0))

    def result(self, scenes: int) -> dict:
        feats = self.features.summary(self.cfg.seed)
        rows = {}
        for key, tally in self.tallies.items():
            if not tally.pen:
                continue
            row = tally.summary()
            label = FEATURE_GT if key == "ground_truth" else key
            row.update({k: v for k, v in feats.get(label, {}).items() if k != "grasps"})
            m = METHODS.get(key)
            if m is not None and m.maps in self.ious:
                row["map_iou"] = float(np.mean(self.ious[m.maps]["affordance"]))
                row["map_iou_own"] = float(np.mean(self.ious[m.maps]["own"]))
            rows[key] = row
        return {"split": self.cfg.split, "model_split": self.cfg.model_split or self.cfg.split, "scenes": scenes,
                "config": dataclasses.asdict(self.cfg), "methods": rows,
                "missing": {k: v for k, v in self.missing.items()}, "iou_threshold": 0.5}


def run_benchmark(cfg: BenchConfig, methods: list[Method], progress: Callable[[str], None] | None = None) -> dict:
    """Every figure of the methods (and the two references) on the split's test scenes, as a dict."""
    torch.manual_seed(cfg.seed)
    bench = Benchmark(cfg, methods)
    scenes = benchmark_scenes(Path(cfg.data), cfg.split, cfg.stride)
    if not scenes:
        raise ValueError(f"{cfg.data} has no test scenes for split {cfg.split}")
    label = f"{cfg.split} (models of {cfg.model_split})" if cfg.model_split else cfg.split
    for i, s in enumerate(tqdm(scenes, desc=f"benchmark {label}", disable=progress is None)):
        bench.run_case(i, load_case(Path(cfg.data), Path(cfg.release), s, bench.dense))
    return bench.result(len(scenes))


def merge_results(old: dict, new: dict) -> dict:
    """`new` with the method rows of `old` that it lacks, when both ran with the same configuration (the
    rows are independent of each other: the same seed gives a method the same numbers in any company).
    Rows come in the order references, then METHODS."""
    earlier = {"gfm_temperature": 1.0, **old.get("config", {})}  # results from before the option sampled at 1
    if earlier != new["config"] or old.get("split") != new["split"]:
        raise ValueError("the earlier result ran with another configuration; run without merging")
    rows = {**old["methods"], **new["methods"]}
    order = [*REFERENCES, *METHODS]
    merged = dict(new, methods={k: rows[k] for k in order if k in rows})
    merged["missing"] = {k: v for k, v in {**old.get("missing", {}), **new["missing"]}.items() if k not in rows}
    return merged
