"""The benchmark's methods and the models they need (the paper's Tables 1-3 and supplement B).

A model is trained by `afforddex train` with the options of its ModelSpec, on the split's training objects,
all with the shipped models' schedules (AFM 5 epochs, GFM 8 epochs). A method is a pipeline: where its
per-point map comes from (an AFM variant, the ground truth, or none), the GFM that samples the grasps, its
sampler, and whether the affordance-guided optimisation runs.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from afforddex_core.model_files import shipped_dir

BENCHMARK_DIR = Path("benchmark")  # benchmark/<split>/<model key>/model.pt, relative to the working directory
SPLITS = {"A": "open_set_a", "B": "open_set_b", "close": "close_set", "one-shot": "one_shot_a"}
GROUND_TRUTH = "ground_truth"  # a method's map source: the scene's true affordance


@dataclass(frozen=True)
class ModelSpec:
    key: str
    model: str  # afm | gfm
    options: tuple[str, ...]  # `afforddex train` options beyond the schedule
    epochs: int
    shipped: str | None = None  # the file of the shipped Open Set A checkpoint trained the same way

    def command(self, split: str, out: Path) -> list[str]:
        return ["train", self.model, "--split", split, "--out", str(out), "--epochs", str(self.epochs),
                *self.options]


MODELS = {m.key: m for m in (
    ModelSpec("afm", "afm", (), 5, "afm.pt"),
    ModelSpec("gfm", "gfm", (), 8, "gfm.pt"),
    ModelSpec("gfm_language_only", "gfm", ("--language-only",), 8, "gfm_language_only.pt"),
    ModelSpec("afm_contact", "afm", ("--target", "contact"), 5),
    ModelSpec("gfm_contact", "gfm", ("--target", "contact"), 8),
    ModelSpec("afm_part", "afm", ("--target", "part"), 5),
    ModelSpec("gfm_part", "gfm", ("--target", "part"), 8),
    ModelSpec("gfm_ddpm", "gfm", ("--objective", "ddpm"), 8),
    ModelSpec("gfm_pen", "gfm", ("--penetration-loss", "10"), 8),
)}


@dataclass(frozen=True)
class Method:
    key: str
    label: str
    maps: str | None  # an AFM model key, GROUND_TRUTH, or None (no map: language only)
    gfm: str
    sampler: str  # euler | ddpm | ddim
    optimise: bool
    table: str  # the ablation block it belongs to: representation | generative | optimisation

    def models(self) -> list[str]:
        return [k for k in (self.maps, self.gfm) if k in MODELS]

    def sample_key(self) -> tuple:
        """Methods with the same key share their GFM samples (they differ only in the stage reported)."""
        return (self.maps, self.gfm, self.sampler)


METHODS = {m.key: m for m in (
    Method("ours", "AffordDex: AFM + GFM + optimisation", "afm", "gfm", "euler", True, "representation"),
    Method("language", "language only (no affordance)", None, "gfm_language_only", "euler", True, "representation"),
    Method("contact", "contact map instead of affordance", "afm_contact", "gfm_contact", "euler", True,
           "representation"),
    Method("part", "part mask instead of affordance", "afm_part", "gfm_part", "euler", True, "representation"),
    Method("gt_affordance", "ground-truth affordance (oracle)", GROUND_TRUTH, "gfm", "euler", True,
           "representation"),
    Method("ddpm", "DDPM instead of flow matching (100 steps)", "afm", "gfm_ddpm", "ddpm", True, "generative"),
    Method("ddim", "DDIM instead of flow matching (20 steps)", "afm", "gfm_ddpm", "ddim", True, "generative"),
    Method("no_opt", "without optimisation", "afm", "gfm", "euler", False, "optimisation"),
    Method("pen_loss", "penetration loss in training instead of optimisation", "afm", "gfm_pen", "euler", False,
           "optimisation"),
)}


def parse_methods(text: str) -> list[Method]:
    """'all' or comma-separated method keys."""
    if text.strip() == "all":
        return list(METHODS.values())
    keys = [k.strip() for k in text.split(",") if k.strip()]
    unknown = [k for k in keys if k not in METHODS]
    if unknown or not keys:
        raise ValueError(f"unknown methods {unknown or text!r}; known: all, {', '.join(METHODS)}")
    return [METHODS[k] for k in dict.fromkeys(keys)]


def parse_split(text: str) -> str:
    if text in SPLITS:
        return SPLITS[text]
    if text in SPLITS.values():
        return text
    raise ValueError(f"unknown split {text!r}; known: {', '.join(SPLITS)}")


def model_path(key: str, split: str, root: Path = BENCHMARK_DIR) -> Path | None:
    """The trained checkpoint of a benchmark model on a split, or None when it has not been trained yet.
    Open Set A's AFM and GFMs are the shipped checkpoints unless the benchmark directory holds its own."""
    own = root / split / key / "model.pt"
    if own.is_file():
        return own
    spec = MODELS[key]
    if split == "open_set_a" and spec.shipped and (shipped_dir() / spec.shipped).is_file():
        return shipped_dir() / spec.shipped
    return None
