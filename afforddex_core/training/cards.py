"""Model cards: what a shipped checkpoint was trained on, how, and what it scored."""

from __future__ import annotations

import csv
from pathlib import Path

from afforddex_core.training import checkpoint


def write_card(run: Path, command: str) -> Path:
    ck = checkpoint.load(run / "model.pt")
    cfg, metrics = ck["train_config"], ck.get("metrics", {})
    rows = list(csv.DictReader((run / "metrics.csv").open())) if (run / "metrics.csv").exists() else []
    kind = {"afm": "Affordance Flow Matching", "gfm": "Grasp Flow Matching",
            "evaluator": "Contrastive grasp-guidance evaluator"}[ck["kind"]]
    if ck["kind"] == "gfm" and not cfg.get("use_affordance", True):
        kind += " (language only: no affordance)"
    if cfg.get("target", "affordance") != "affordance":
        kind += f" ({cfg['target']} map instead of the affordance)"
    if cfg.get("objective", "flow") != "flow":
        kind += f" ({cfg['objective'].upper()} instead of flow matching)"
    if cfg.get("normals") or ck.get("model_config", {}).get("normals"):
        kind += " (the cloud's normals as point features)"
    if cfg.get("mask_category"):
        kind += " (the category named 'the object' in its sentences)"
    if cfg.get("penetration_loss"):
        kind += f" (trained with a penetration loss, weight {cfg['penetration_loss']:g})"
    lines = [f"# {kind}: {run.name}", "",
             f"- data: `{cfg['data']}` (data sha1 over the index and every scene file `{ck['data_hash'][:12]}`), split `{cfg['split']}` "
             "(trained on its training objects; validation = its seen-category test objects)",
             f"- hand: {cfg['hand']}; text encoder: {ck.get('sentence_encoder', 'minilm')} sentence features",
             f"- schedule: {cfg['epochs']} epochs, batch {cfg['batch']}, {cfg['points']} points, Adam "
             f"{cfg['lr']:g} -> {cfg['lr_min']:g} cosine, weight decay {cfg['weight_decay']:g}, seed {cfg['seed']}",
             f"- command: `{command}`",
             f"- training time: {ck.get('seconds', 0) / 60:.1f} min", "",
             "| epoch | " + " | ".join(k for k in (rows[0] if rows else {}) if k != "epoch") + " |",
             "|---" * (len(rows[0]) if rows else 1) + "|"]
    for r in rows:
        lines.append("| " + " | ".join(_fmt(v) for v in r.values()) + " |")
    lines += ["", "Final: " + ", ".join(f"{k} {_fmt(v)}" for k, v in metrics.items()), ""]
    path = run / "card.md"
    path.write_text("\n".join(lines))
    return path


def _fmt(v) -> str:
    try:
        f = float(v)
    except (TypeError, ValueError):
        return str(v)
    return f"{f:.4g}"
