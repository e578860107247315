"""Bar charts of benchmark results (matplotlib, no display needed)."""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (after the backend is chosen)

PANELS = (("fid", "FID (lower is better)"), ("top1", "R-precision top-1"), ("cd_cm", "CD to ground truth (cm)"),
          ("sim_paper_pct", "sim success, >= 1 of 6 and pen < 5 mm (%)"), ("q1", "Q1"),
          ("pen_mean_cm", "mean max penetration (cm)"))


def bar_charts(result: dict, path: Path, title: str) -> Path:
    """One figure of bar panels (methods along x) for the main metrics; written to `path` (PNG)."""
    keys = list(result["methods"])
    fig, axes = plt.subplots(2, 3, figsize=(15, 8), constrained_layout=True)
    for ax, (metric, name) in zip(axes.ravel(), PANELS, strict=False):
        values = [result["methods"][k].get(metric, math.nan) for k in keys]
        colours = ["#888888" if k in ("ground_truth", "random") else "#d95f02" if k == "ours" else "#1b9e77"
                   for k in keys]
        ax.bar(range(len(keys)), [0.0 if math.isnan(v) else v for v in values], color=colours)
        ax.set_xticks(range(len(keys)), keys, rotation=40, ha="right", fontsize=8)
        ax.set_title(name, fontsize=10)
        ax.grid(axis="y", alpha=0.3)
    fig.suptitle(title)
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def line_chart(xs: list[int], series: dict[str, list[float]], xlabel: str, path: Path, title: str) -> Path:
    """Latency (s) against a size, one line per stage."""
    fig, ax = plt.subplots(figsize=(7, 4.5), constrained_layout=True)
    for name, ys in series.items():
        ax.plot(xs, ys, marker="o", label=name)
    ax.set_xlabel(xlabel)
    ax.set_ylabel("median latency (s)")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path
