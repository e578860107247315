"""Write an AFM checkpoint with other inference settings (`afforddex calibrate-afm`): the starting-noise
temperature and the map calibration (affordance/calibration.py), as chosen by `afforddex tune-afm`, and a gate
that sets the map to 0 off the object: a support segmenter (affordance/support.py) or the known fixtures
(affordance/fixtures/); and a GFM
checkpoint with another starting-noise temperature (`afforddex calibrate-gfm`).

The weights, train config and data hash are the source's (model.pt, last.pt or an epoch checkpoint, kept in
half precision as model.pt is); the model config gets the new settings and `calibration` records where they
came from, so the card and the planner can say so.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from afforddex_core.affordance.calibration import MapCalibration
from afforddex_core.affordance.fixtures import FixtureConfig
from afforddex_core.training import checkpoint


@dataclass(frozen=True)
class InferenceSettings:
    temperature: float | None = None  # None: keep the source's
    level: float | None = None
    neighbours: int | None = None
    chosen_on: str = ""  # what the settings were chosen on (a tuning JSON, a split), for the card
    mean_map: bool | None = None  # the one-step mean map (AFMConfig.mean_map); None: keep the source's
    otsu: bool | None = None  # each map's Otsu level (AFMConfig.otsu_level); None: keep the source's
    support: str | None = None  # a support segmenter checkpoint to embed (affordance/support.py); None: keep the source's
    support_threshold: float | None = None  # the gate's support-probability level; None: the segmenter's own
    # the known-fixture gate (affordance/fixtures/): "all", "none" or some of "base,holder,stand"; None: keep the source's
    fixtures: str | None = None


def _inference_copy(source: dict, kind: str, refusal: str, source_path: str) -> tuple[dict, dict]:
    """(inference state of `source`, a copy of its model config to change), or ValueError for another kind."""
    if source.get("kind") != kind:
        raise ValueError(f"{source_path} is a {source.get('kind')!r} checkpoint; {refusal}")
    state = checkpoint.inference_state(source)
    return state, dict(state["model_config"])


def _temperature(value: float) -> float:
    if not value >= 0.0:
        raise ValueError(f"temperature must be >= 0, got {value}")
    return float(value)


def calibrated_state(source: dict, settings: InferenceSettings, source_path: str) -> dict:
    """The checkpoint of `source` (a loaded AFM checkpoint) with `settings` in its model config."""
    state, cfg = _inference_copy(source, "afm", "calibrate-afm takes an AFM", source_path)
    if settings.temperature is not None:
        cfg["temperature"] = _temperature(settings.temperature)
    if settings.level is not None:
        cfg["calibration_level"] = float(settings.level)
    if settings.neighbours is not None:
        cfg["smoothing_neighbours"] = int(settings.neighbours)
    if settings.mean_map is not None:
        cfg["mean_map"] = bool(settings.mean_map)
    if settings.otsu is not None:
        cfg["otsu_level"] = bool(settings.otsu)
    earlier = source.get("calibration") or {}
    retuned = any(v is not None for v in (settings.temperature, settings.level, settings.neighbours,
                                          settings.mean_map, settings.otsu))
    # the weights' own file and what the settings were chosen on carry over when only a gate changes
    record = {"source": earlier.get("source", source_path),
              "chosen_on": settings.chosen_on if retuned or not earlier else earlier.get("chosen_on", ""),
              "temperature": cfg.get("temperature"), "level": cfg.get("calibration_level", 0.5),
              "neighbours": cfg.get("smoothing_neighbours", 0), "mean_map": cfg.get("mean_map", False),
              "otsu": cfg.get("otsu_level", False)}
    recorded_calibration(record)  # refuses bad values
    if settings.support is not None:
        state["support"] = support_entry(checkpoint.load(Path(settings.support)), settings.support)
    if settings.support_threshold is not None:
        state["support"] = _with_threshold(state.get("support"), settings.support_threshold)
    if settings.fixtures is not None:
        state.pop("fixtures", None)
        chosen = FixtureConfig.of_shapes(settings.fixtures)
        if chosen.fixtures():
            state["fixtures"] = chosen.to_dict()
    if "fixtures" in state and "support" in state:
        raise ValueError("an AFM file gates by a support segmenter or by the known fixtures, not both: "
                         + ("give --fixtures none with --support" if settings.support is not None
                            else "this one carries a support segmenter; start from a file without one"))
    record["support"] = state["support"]["source"] if "support" in state else None
    record["fixtures"] = "fixtures" in state
    if "support" in state:
        record["support_threshold"] = state["support"]["model_config"]["threshold"]
    state["model_config"], state["calibration"] = cfg, record
    return state


def support_entry(source: dict, source_path: str) -> dict:
    """What an AFM file keeps of a support segmenter checkpoint (weights in half precision, config, provenance)."""
    if source.get("kind") != "support":
        raise ValueError(f"{source_path} is a {source.get('kind')!r} checkpoint; --support takes a support "
                         "segmenter (`afforddex train support`)")
    state = checkpoint.inference_state(source)
    return {"source": source_path, **{k: state[k] for k in ("model", "model_config", "train_config", "data_hash",
                                                             "metrics") if k in state}}


def _with_threshold(entry: dict | None, threshold: float) -> dict:
    """A copy of an embedded support segmenter entry gating at support probability `threshold`."""
    if entry is None:
        raise ValueError("--support-threshold needs a support segmenter: give --support, or an AFM file that "
                         "carries one")
    if not 0.0 < threshold < 1.0:
        raise ValueError(f"support threshold must lie in (0, 1), got {threshold}")
    return {**entry, "model_config": {**entry["model_config"], "threshold": float(threshold)}}


def recorded_calibration(record: dict) -> MapCalibration:
    """The map calibration a checkpoint's `calibration` record (calibrated_state) says it uses."""
    return MapCalibration(record["level"], record["neighbours"], record.get("otsu", False))


def write_calibrated(source: Path, settings: InferenceSettings, out: Path) -> dict:
    state = calibrated_state(checkpoint.load(Path(source)), settings, str(source))
    checkpoint.save_atomic(state, Path(out))
    return state


def gfm_state_with_temperature(source: dict, temperature: float, chosen_on: str, source_path: str) -> dict:
    """The checkpoint of `source` (a loaded GFM checkpoint, flow objective) sampling at `temperature`."""
    state, cfg = _inference_copy(source, "gfm", "calibrate-gfm takes a GFM", source_path)
    temperature = _temperature(temperature)
    if cfg.get("objective", "flow") != "flow":
        raise ValueError(f"{source_path} is a {cfg['objective']} GFM: only the flow sampler has a temperature")
    cfg["temperature"] = temperature
    state["model_config"] = cfg
    state["calibration"] = {"source": source_path, "chosen_on": chosen_on, "temperature": temperature}
    return state


def write_gfm_temperature(source: Path, temperature: float, chosen_on: str, out: Path) -> dict:
    state = gfm_state_with_temperature(checkpoint.load(Path(source)), temperature, chosen_on, str(source))
    checkpoint.save_atomic(state, Path(out))
    return state
