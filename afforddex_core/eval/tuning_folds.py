"""Choose AFM inference settings on several folds of held-out categories, not on one.

`tune-afm` scores a grid of settings for one AFM on one split. A setting fitted to one fold's five categories
can fit those five alone (docs/models.md), so this averages several tunings: first over the AFMs of each split
(seeds of one schedule), then over the splits, each fold weighing the same. The result has the fields of one
tuning (`best`, `own_settings`, `rows`), so `calibrate-afm --from-tuning` takes it; each row also gives its
per-fold figures and on how many folds it beats the AFMs' own settings, and `best` is the highest mean among
the settings that beat them on every fold (the own settings when none does).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from afforddex_core.eval.afm_tuning import level_words, sampler_words

SettingKey = tuple[float, int, float, bool]  # temperature, smoothing neighbours, calibration level, Otsu's level


def _key(row: dict) -> SettingKey:
    return float(row["temperature"]), int(row["neighbours"]), float(row["level"]), bool(row.get("otsu", False))


def _own_key(results: Sequence[dict]) -> SettingKey:
    owns = {_key(r["own_settings"]) for r in results}
    if len(owns) != 1:
        raise ValueError(f"the tunings' AFMs have different own settings {sorted(owns)}; combine AFMs set up alike")
    return owns.pop()


def combine_tunings(results: Sequence[dict]) -> dict:
    """Mean Point IoU of every setting that all `results` scored: over each split's AFMs, then over splits."""
    if not results:
        raise ValueError("no tunings to combine")
    objects = {r["objects"] for r in results}
    if len(objects) != 1:
        raise ValueError(f"the tunings scored different objects ({sorted(objects)}); combine one kind")
    samplers = {bool(r.get("mean_map", False)) for r in results}
    if len(samplers) != 1:
        raise ValueError("the tunings scored mean maps and flow samples; combine one sampler")
    own = _own_key(results)
    by_split: dict[str, list[dict]] = {}
    for r in results:
        by_split.setdefault(r["split"], []).append(r)
    common = set.intersection(*({_key(row) for row in r["rows"]} for r in results))
    if own not in common:
        raise ValueError("the tunings share no grid that includes the AFMs' own settings")
    per_split = {split: {k: float(np.mean([next(row["point_iou"] for row in r["rows"] if _key(row) == k)
                                           for r in rs])) for k in common}
                 for split, rs in by_split.items()}
    rows = []
    for k in common:
        folds = {split: scores[k] for split, scores in per_split.items()}
        rows.append({"temperature": k[0], "neighbours": k[1], "level": k[2], "otsu": k[3],
                     "point_iou": float(np.mean(list(folds.values()))), "folds": folds,
                     "folds_above_own": sum(v > per_split[s][own] for s, v in folds.items())})
    rows.sort(key=lambda r: (-r["point_iou"], _key(r)))
    mine = next(r for r in rows if _key(r) == own)
    # the best mean among the settings that beat the own settings on every fold (else the own settings)
    best = next((r for r in rows if r["folds_above_own"] == len(by_split)), mine)
    return {"afm": ", ".join(r["afm"] for r in results), "split": " + ".join(by_split), "objects": objects.pop(),
            "mean_map": samplers.pop(), "config": results[0].get("config", {}),
            "scenes": sum(max(r["scenes"] for r in rs) for rs in by_split.values()),
            "maps": sum(max(r["maps"] for r in rs) for rs in by_split.values()),
            "iou_threshold": results[0]["iou_threshold"], "folds": len(by_split),
            "afms_per_fold": {s: len(rs) for s, rs in by_split.items()},
            "best": best, "own_settings": mine, "rows": rows}


def folds_table(result: dict, top: int = 10) -> str:
    """Markdown: the best `top` settings with their per-fold figures, and the AFMs' own settings."""
    splits = list(result["afms_per_fold"])
    head = " | ".join(f"{s} ({n} AFM{'s' if n > 1 else ''})" for s, n in result["afms_per_fold"].items())
    b = result["best"]
    lines = [f"AFM inference settings over {result['folds']} folds of held-out categories ({result['maps']} maps), "
             f"Point IoU at {result['iou_threshold']}; {sampler_words(result)}", "",
             f"| temperature | smoothing neighbours | calibration level | {head} | mean | folds above own |",
             "|---|---|---|" + "---|" * len(splits) + "---|---|"]
    own = result["own_settings"]
    shown = result["rows"][:top]
    for r in shown + ([] if own in shown else [own]):
        cells = " | ".join(f"{r['folds'][s]:.4f}" for s in splits)
        mark = " (own)" if r is own else ""
        lines.append(f"| {r['temperature']:g}{mark} | {r['neighbours']} | {level_words(r)} | {cells} | "
                     f"{r['point_iou']:.4f} | {r['folds_above_own']} |")
    lines += ["", f"Best on every fold: temperature {b['temperature']:g}, {b['neighbours']} neighbours, level "
              f"{level_words(b)}: {b['point_iou']:.4f} (own settings {own['point_iou']:.4f})"]
    return "\n".join(lines)
