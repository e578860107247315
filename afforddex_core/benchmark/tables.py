"""Markdown tables of benchmark results, shaped like the paper's: the main table (Tables 1-2), the
ablation table (intermediate representation, generative model, optimisation) and the generalisation
table (zero-shot against one-shot)."""

from __future__ import annotations

import math

from afforddex_core.benchmark.methods import METHODS, MODELS, SPLITS
from afforddex_core.benchmark.run import REFERENCES

# (key, header, format); arrows say which way is better
COLUMNS = (("fid", "FID ↓", "{:.3f}"), ("cd_cm", "CD (cm) ↓", "{:.2f}"), ("top1", "R@1 ↑", "{:.3f}"),
           ("top2", "R@2 ↑", "{:.3f}"), ("top3", "R@3 ↑", "{:.3f}"), ("sim_paper_pct", "success (%) ↑", "{:.1f}"),
           ("sim_all6_pct", "all six (%) ↑", "{:.1f}"), ("q1", "Q1 ↑", "{:.4f}"),
           ("pen_mean_cm", "pen (cm) ↓", "{:.3f}"), ("dt_cm", "δt (cm)", "{:.2f}"), ("dr_deg", "δr (°)", "{:.1f}"),
           ("dq_deg", "δq (°)", "{:.1f}"))
SPLIT_NAMES = {"open_set_a": "Open Set A", "open_set_b": "Open Set B", "close_set": "the close set",
               "one_shot_a": "the one-shot set (Open Set A's unseen categories)"}
GENERALISATION = (("fid", "FID ↓"), ("top1", "R@1 ↑"), ("cd_cm", "CD (cm) ↓"), ("sim_paper_pct", "success (%) ↑"),
                  ("pen_mean_cm", "pen (cm) ↓"))


def _cell(row: dict, key: str, fmt: str) -> str:
    v = row.get(key)
    return "–" if v is None or (isinstance(v, float) and math.isnan(v)) else fmt.format(v)


def _label(key: str) -> str:
    return REFERENCES.get(key) or METHODS[key].label


def _header(extra: tuple[str, ...] = ()) -> list[str]:
    heads = ["method", *extra, *(h for _, h, _ in COLUMNS)]
    return ["| " + " | ".join(heads) + " |", "|" + "---|" * len(heads)]


def _missing(result: dict) -> list[str]:
    if not result["missing"]:
        return []
    split = next((k for k, v in SPLITS.items() if v == result["model_split"]), result["model_split"])
    out = ["", f"Not trained yet, so not in the table (`afforddex eval train --split {split}` trains them):"]
    for key, models in result["missing"].items():
        out.append(f"- {METHODS[key].label}: " + ", ".join(f"`{m}` ({' '.join(MODELS[m].options) or 'defaults'})"
                                                            for m in models))
    return out


def _preamble(result: dict) -> list[str]:
    cfg = result["config"]
    which = SPLIT_NAMES.get(result["split"], result["split"])
    models = "" if result["model_split"] == result["split"] else f", models trained on `{result['model_split']}`"
    every = "every test object" if cfg["stride"] == 1 else f"1 test object in {cfg['stride']}"
    return [f"Test scenes of {which}: {result['scenes']} ({every}{models}); "
            f"{cfg['grasps']} grasps a scene and method; seed {cfg['seed']}; AFM {cfg['afm_steps']} steps, GFM "
            f"{cfg['gfm_steps']} steps (starting-noise temperature {cfg.get('gfm_temperature', 1.0):g}), "
            f"{cfg['iterations']} optimisation iterations.", ""]


def main_table(result: dict) -> str:
    lines = _preamble(result) + _header()
    for key, row in result["methods"].items():
        lines.append(f"| {_label(key)} | " + " | ".join(_cell(row, k, f) for k, _, f in COLUMNS) + " |")
    return "\n".join(lines + _missing(result))


def ablation_table(result: dict) -> str:
    if not any(k in METHODS for k in result["methods"]):
        return "No method of the ablations is trained on this split yet."
    lines = _header(("map IoU",))
    for block in ("representation", "generative", "optimisation"):
        keys = [k for k in result["methods"] if k in METHODS and (METHODS[k].table == block or k == "ours")]
        if len(keys) < 2:
            continue
        lines.append(f"| **{block}** |" + " |" * (len(COLUMNS) + 1))
        for key in keys:
            row = result["methods"][key]
            lines.append(f"| {_label(key)} | {_cell(row, 'map_iou', '{:.3f}')} | "
                         + " | ".join(_cell(row, k, f) for k, _, f in COLUMNS) + " |")
    return "\n".join(lines)


def generalisation_table(zero: dict, one: dict) -> str:
    heads = ["method", *(f"{h} zero-shot" for _, h in GENERALISATION), *(f"{h} one-shot" for _, h in GENERALISATION)]
    lines = _preamble(one) + ["| " + " | ".join(heads) + " |", "|" + "---|" * len(heads)]
    for key in [k for k in one["methods"] if k in zero["methods"]]:
        cells = [_cell(r["methods"][key], k, "{:.3f}" if k in ("fid", "top1", "pen_mean_cm") else "{:.1f}"
                       if k == "sim_paper_pct" else "{:.2f}") for r in (zero, one) for k, _ in GENERALISATION]
        lines.append(f"| {_label(key)} | " + " | ".join(cells) + " |")
    return "\n".join(lines + _missing(one))
