"""Model cards: what a shipped checkpoint was trained on, how, and what it scored."""

from __future__ import annotations

import csv
from collections.abc import Sequence
from pathlib import Path

from afforddex_core.affordance.fixtures import FixtureConfig
from afforddex_core.training import checkpoint
from afforddex_core.training.calibrated_file import recorded_calibration


def write_card(run: Path, command: str) -> Path:
    ck = checkpoint.load(run / "model.pt")
    cfg, metrics = ck["train_config"], ck.get("metrics", {})
    rows = list(csv.DictReader((run / "metrics.csv").open())) if (run / "metrics.csv").exists() else []
    kind = {"afm": "Affordance Flow Matching", "gfm": "Grasp Flow Matching",
            "evaluator": "Contrastive grasp-guidance evaluator",
            "support": "Support segmenter (shelf or table against object)"}[ck["kind"]]
    if ck["kind"] == "gfm" and not cfg.get("use_affordance", True):
        kind += " (language only: no affordance)"
    if cfg.get("target", "affordance") != "affordance":
        kind += f" ({cfg['target']} map instead of the affordance)"
    if cfg.get("objective", "flow") != "flow":
        kind += f" ({cfg['objective'].upper()} instead of flow matching)"
    if cfg.get("normals") or ck.get("model_config", {}).get("normals"):
        kind += " (the cloud's normals as point features)"
    if cfg.get("estimated_normals"):
        kind += " (trained on normals estimated from each cloud, as the planner estimates them)"
    if cfg.get("crop_fixtures"):
        kind += " (trained on the clouds without the known fixtures the gate finds)"
    if cfg.get("fixture_flags"):
        kind += " (the known-fixture gate's flag as a point feature)"
    if cfg.get("mask_category"):
        kind += " (the category named 'the object' in its sentences)"
    if cfg.get("augment"):
        kind += " (training clouds turned and stretched at random)"
    if cfg.get("dropout"):
        kind += f" (trained with dropout {cfg['dropout']:g})"
    if cfg.get("penetration_loss"):
        kind += f" (trained with a penetration loss, weight {cfg['penetration_loss']:g})"
    lines = [f"# {kind}: {run.name}", "",
             f"- data: `{cfg['data']}` (data sha1 over the index and every scene file `{ck['data_hash'][:12]}`), split `{cfg['split']}` "
             "(trained on its training objects; validation = its seen-category test objects)",
             *([f"- support scenes: `{cfg['support_scenes']}` (sha1 `{ck.get('support_scenes_hash', '?')[:12]}`): the swapped "
                "scenes of the training objects and any shelf-alone scenes joined the training set"]
               if cfg.get("support_scenes") else []),
             f"- hand: {cfg['hand']}; text encoder: {ck.get('sentence_encoder', 'minilm')} sentence features",
             f"- schedule: {cfg['epochs']} epochs, batch {cfg['batch']}, {cfg['points']} points, Adam "
             f"{cfg['lr']:g} -> {cfg['lr_min']:g} cosine, weight decay {cfg['weight_decay']:g}, seed {cfg['seed']}",
             *([f"- weights: the mean over the last {cfg['average_last']:g} of the steps "
                f"({metrics.get('averaged_steps', '?')} steps; the last step's own weights: model_unaveraged.pt)"]
               if cfg.get("average_last") else []),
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


def write_ensemble_card(out: Path, members: Sequence[Path], state: dict, command: str) -> Path:
    """The card of an AFM ensemble (`afforddex ensemble-afm`): its members' configs, schedules and metrics."""
    cfg = state["train_config"]
    lines = [f"# Affordance Flow Matching ensemble of {len(members)} AFMs: {out.stem}", "",
             f"- data: `{cfg['data']}` (data sha1 `{state['data_hash'][:12]}`), split `{cfg['split']}`, "
             f"hand {cfg['hand']}; the members' maps are averaged (each takes its share of the random subsets)",
             f"- command: `{command}`",
             f"- training time of the members together: {state['seconds'] / 60:.1f} min", "",
             "| member | seed | epochs | final validation Point IoU (training's own) | training time (min) |",
             "|---|---|---|---|---|"]
    for path, m in zip(members, state["members"], strict=True):
        iou = m.get("metrics", {}).get("val_point_iou", float("nan"))
        lines.append(f"| `{path}` | {m['train_config']['seed']} | {m['train_config']['epochs']} | {_fmt(iou)} | "
                     f"{float(m.get('seconds', 0.0)) / 60:.1f} |")
    card = out.with_suffix(".md")
    card.write_text("\n".join(lines + [""]))
    return card


def write_calibrated_card(out: Path, state: dict, command: str) -> Path:
    """The card of an AFM with chosen inference settings (`afforddex calibrate-afm`)."""
    cfg, cal = state["train_config"], state["calibration"]
    metrics = state.get("metrics", {})
    lines = [f"# Affordance Flow Matching with chosen inference settings: {out.stem}", "",
             f"- weights: `{cal['source']}` (epoch {state.get('epoch', '?')} of a {cfg['epochs']}-epoch schedule, "
             f"seed {cfg['seed']}, split `{cfg['split']}`, data sha1 `{state['data_hash'][:12]}`, normals "
             f"{bool(cfg.get('normals'))}, category masked {bool(cfg.get('mask_category'))})",
             f"- maps: {'the one-step mean map at t = 0' if cal.get('mean_map') else 'Euler flow samples'}; "
             f"starting-noise temperature {cal['temperature']:g}; map calibration: "
             f"{recorded_calibration(cal).words()} "
             "(affordance/calibration.py)",
             f"- settings chosen on: {cal['chosen_on'] or 'given by hand'}",
             *_support_lines(state),
             f"- command: `{command}`",
             f"- training time of the weights: {float(state.get('seconds', 0.0)) / 60:.1f} min",
             "", "Training's own metrics at that epoch: " + ", ".join(f"{k} {_fmt(v)}" for k, v in metrics.items()), ""]
    card = out.with_suffix(".md")
    card.write_text("\n".join(lines))
    return card


def _support_lines(state: dict) -> list[str]:
    """The card's line on the AFM file's gate: an embedded support segmenter (affordance/support.py) or the known
    fixtures (affordance/fixtures/), if it has one."""
    cropped = state.get("model_config", {}).get("crop_fixtures", False)
    if "fixtures" in state:
        fixtures = FixtureConfig.from_dict(state["fixtures"])
        return [f"- fixture gate: the map is 0 on the known fixtures found in the cloud by their shapes "
                f"({fixtures.words()}; affordance/fixtures/), less the points within "
                f"{fixtures.object_margin * 1e3:g} mm of the rest"
                + ("; trained on clouds without them, the AFM reads only the points the gate keeps" if cropped else "")]
    if state.get("model_config", {}).get("fixture_flags") and "fixtures" not in state:
        return ["- reads the known-fixture gate's flags (the default shapes: cylindrical base, pen holder, headphone "
                "stand) as a point feature; this file has no fixture gate, so its map is not set to 0 on them"]
    if cropped:
        return ["- trained on clouds without their known fixtures, but this file has no fixture gate "
                "(`calibrate-afm --fixtures all` gives it one): it reads the whole cloud"]
    if "support" not in state:
        return []
    sup = state["support"]
    cfg, metrics = sup.get("train_config", {}), sup.get("metrics", {})
    return [f"- support gate: the map is 0 where the support segmenter `{sup['source']}` (split `{cfg.get('split')}`, "
            f"{cfg.get('epochs')} epochs, seed {cfg.get('seed')}; validation support IoU "
            f"{_fmt(metrics.get('val_support_iou', 'n/a'))}) sees shelf or table, support probability above "
            f"{sup['model_config'].get('threshold', 0.5):g} (affordance/support.py)"]


def note_gfm_temperature(out: Path, state: dict, command: str) -> Path:
    """Say on `out`'s card (a new one, or a line added to the card already there, e.g. a shipped GFM's) at what
    temperature it samples and where that came from (`afforddex calibrate-gfm`)."""
    cal = state["calibration"]
    line = (f"- sampling temperature {cal['temperature']:g} (the flow sampler's starting-noise scale; weights of "
            f"`{cal['source']}`), chosen on: {cal['chosen_on'] or 'given by hand'}; command: `{command}`")
    card = out.with_suffix(".md")
    if card.is_file():
        card.write_text(card.read_text().rstrip("\n") + "\n\n" + line + "\n")
    else:
        card.write_text(f"# Grasp Flow Matching with a chosen sampling temperature: {out.stem}\n\n{line}\n")
    return card


def _fmt(v) -> str:
    try:
        f = float(v)
    except (TypeError, ValueError):
        return str(v)
    return f"{f:.4g}"
