"""`afforddex tune-afm`, `afforddex combine-tunings` and `afforddex calibrate-afm`: choose an AFM's inference
settings on held-out categories (one fold or several), and write an AFM checkpoint that uses them; `afforddex calibrate-gfm`: a GFM checkpoint that samples
at another temperature."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import typer

from afforddex_ros.cli_outputs import check_output


def _floats(text: str, name: str) -> tuple[float, ...]:
    try:
        values = tuple(float(v) for v in text.split(",") if v.strip())
    except ValueError as e:
        raise typer.BadParameter(f"{name} must be comma-separated numbers, got {text!r}") from e
    if not values:
        raise typer.BadParameter(f"{name} is empty")
    return values


def _show(table: str, result: dict, out: Path | None) -> None:
    """Print a tuning's table and, with `out`, write the whole result there as JSON."""
    typer.echo(table)
    if out is not None:
        out.write_text(json.dumps(result, indent=1))
        typer.echo(f"wrote {out}")


def tune_afm(
    afm: Path = typer.Argument(..., help="AFM checkpoint (model.pt, last.pt or epoch_N.pt)"),
    data: Path = typer.Option(Path("dataset/scenes"), help="rebuilt scene directory"),
    split: str = typer.Option("open_set_a_dev", help="split whose unseen categories the AFM never trained on "
                              "(open_set_a_dev, open_set_a_dev2 or open_set_a_dev3 for Open Set A)"),
    objects: str = typer.Option("unseen", help="unseen | val (the split's seen-category test objects) | all (every "
                                "object of --data, e.g. scenes of your own held-out objects)"),
    stride: int = typer.Option(1, min=1, help="every n-th object"),
    temperatures: str = typer.Option("0.5", help="starting-noise temperatures to try (comma-separated)"),
    levels: str = typer.Option("0.3,0.35,0.4,0.45,0.5,0.55,0.6,0.65,0.7", help="calibration levels to try"),
    neighbours: str = typer.Option("0,8,16,32", help="smoothing neighbour counts to try"),
    seed: int = typer.Option(0),
    mean_map: bool = typer.Option(False, "--mean-map", help="score the one-step mean maps (one network pass from "
                                  "the noise) instead of the Euler samples"),
    otsu: bool = typer.Option(True, "--otsu/--no-otsu", help="also score each map's own Otsu level after each "
                              "smoothing"),
    out: Path = typer.Option(None, help="also write every setting's score as JSON here"),
) -> None:
    """Score AFM inference settings (temperature, map smoothing and calibration level) by Point IoU on a split's
    held-out categories; `calibrate-afm --from-tuning` writes a checkpoint with the best."""
    from afforddex_core.eval.afm_tuning import TuneConfig, tune, tuning_table

    try:
        check_output("--out", out)  # before the tuning, not after it
        ks = tuple(int(k) for k in _floats(neighbours, "--neighbours"))
        cfg = TuneConfig(data=str(data), split=split, objects=objects, stride=stride,
                         temperatures=_floats(temperatures, "--temperatures"), levels=_floats(levels, "--levels"),
                         neighbours=ks, seed=seed, mean_map=mean_map, otsu=otsu)
        if any(not 0.0 < lv < 1.0 for lv in cfg.levels) or any(k < 0 for k in ks) or any(t < 0 for t in cfg.temperatures):
            raise ValueError("levels must lie in (0, 1), neighbours and temperatures be >= 0")
        result = tune(cfg, afm, log=typer.echo)
    except (FileNotFoundError, ValueError, KeyError) as e:
        typer.echo(f"error: {e}", err=True)
        raise typer.Exit(2) from e
    _show(tuning_table(result), result, out)


def combine_tunings(
    tunings: list[Path] = typer.Argument(..., help="`tune-afm --out` JSONs: AFMs of one schedule on several "
                                         "development folds (open_set_a_dev, open_set_a_dev2, ...), seeds alike"),
    out: Path = typer.Option(None, help="write the combined tuning here (`calibrate-afm --from-tuning` takes it)"),
) -> None:
    """Average tunings over each split's AFMs, then over the splits, so that settings are chosen on several folds
    of held-out categories rather than fitted to one."""
    from afforddex_core.eval.tuning_folds import combine_tunings as combine
    from afforddex_core.eval.tuning_folds import folds_table

    try:
        result = combine([json.loads(t.read_text()) for t in tunings])
    except (FileNotFoundError, ValueError, KeyError, json.JSONDecodeError) as e:
        typer.echo(f"error: {e}", err=True)
        raise typer.Exit(2) from e
    _show(folds_table(result), result, out)


def calibrate_afm(
    afm: Path = typer.Argument(..., help="AFM checkpoint whose weights to keep (model.pt, last.pt or epoch_N.pt)"),
    out: Path = typer.Option(..., help="AFM checkpoint to write (with a card beside it)"),
    from_tuning: Path = typer.Option(None, help="a `tune-afm --out` JSON: take its best settings"),
    temperature: float = typer.Option(None, min=0.0, help="starting-noise temperature (overrides the tuning's)"),
    level: float = typer.Option(None, help="raw map level that becomes 0.5, in (0, 1)"),
    neighbours: int = typer.Option(None, min=0, help="smoothing over this many nearest points (0: none)"),
    mean_map: bool = typer.Option(None, "--mean-map/--flow-samples", help="the one-step mean map or the Euler "
                                  "samples (overrides the tuning's)"),
    otsu: bool = typer.Option(None, "--otsu/--fixed-level", help="each map's own Otsu level becomes 0.5 (--level "
                              "then only for a map with one value), or one level for every map"),
    support: Path = typer.Option(None, help="a support segmenter (`afforddex train support`) to embed: the map is "
                                 "then 0 on what it sees as shelf or table"),
    support_threshold: float = typer.Option(None, help="support probability above which the map is 0, in (0, 1) "
                                            "(default: the segmenter's own, 0.5)"),
    fixtures: str = typer.Option(None, help="set the map to 0 on the known fixtures found in the cloud by their "
                                 "shapes: all, none, or some of base,holder,stand (the dataset's cylindrical base, pen "
                                 "holder and headphone stand; default: keep the source's)"),
    chosen_on: str = typer.Option("", help="what settings given by hand were chosen on, for the card (with "
                                  "--from-tuning: said after the tuning)"),
) -> None:
    """Write an AFM checkpoint with other inference settings; every --afm (plan, eval, the nodes) takes it."""
    from afforddex_core.training.calibrated_file import InferenceSettings, recorded_calibration, write_calibrated
    from afforddex_core.training.cards import write_calibrated_card

    try:
        best, tuning_sampler = {}, None
        if from_tuning is not None:
            tuning = json.loads(from_tuning.read_text())
            tuning_sampler = tuning.get("mean_map")
            best = tuning["best"]
            chosen_on = "; ".join(filter(None, [
                f"`{from_tuning}`: Point IoU {best['point_iou']:.4f} on `{tuning['split']}` {tuning['objects']} "
                f"objects ({tuning['maps']} maps) with `{tuning['afm']}`", chosen_on]))
        settings = InferenceSettings(temperature if temperature is not None else best.get("temperature"),
                                     level if level is not None else best.get("level"),
                                     neighbours if neighbours is not None else best.get("neighbours"), chosen_on,
                                     mean_map if mean_map is not None else tuning_sampler,
                                     otsu if otsu is not None else (bool(best.get("otsu", False)) if best else None),
                                     None if support is None else str(support), support_threshold, fixtures)
        state = write_calibrated(afm, settings, out)
    except (FileNotFoundError, ValueError, KeyError, json.JSONDecodeError) as e:
        typer.echo(f"error: {e}", err=True)
        raise typer.Exit(2) from e
    card = write_calibrated_card(out, state, " ".join(["afforddex", *sys.argv[1:]]))
    c = state["calibration"]
    sampler = "one-step mean map" if c["mean_map"] else "flow samples"
    typer.echo(f"wrote {out} (temperature {c['temperature']:g}, {recorded_calibration(c).words()}, {sampler}) "
               f"and {card}")


def calibrate_gfm(
    gfm: Path = typer.Argument(..., help="GFM checkpoint whose weights to keep (flow objective)"),
    temperature: float = typer.Option(..., min=0.0, help="starting-noise scale of the flow sampler (1: the prior)"),
    out: Path = typer.Option(None, help="GFM checkpoint to write (default: replace GFM in place)"),
    chosen_on: str = typer.Option("", help="what the temperature was chosen on, for the card"),
) -> None:
    """Write a GFM checkpoint that samples at `temperature`; its card (new, or the one beside it) says so."""
    from afforddex_core.training.calibrated_file import write_gfm_temperature
    from afforddex_core.training.cards import note_gfm_temperature

    out = out or gfm
    try:
        state = write_gfm_temperature(gfm, temperature, chosen_on, out)
    except (FileNotFoundError, ValueError, KeyError) as e:
        typer.echo(f"error: {e}", err=True)
        raise typer.Exit(2) from e
    args = sys.argv[1:]
    if "--chosen-on" in args:  # the card gives it on its own
        i = args.index("--chosen-on")
        args = args[:i] + args[i + 2:]
    card = note_gfm_temperature(out, state, " ".join(["afforddex", *args]))
    typer.echo(f"wrote {out} (temperature {temperature:g}) and {card}")
