"""`afforddex eval --split ... --methods ...` (the benchmark tables), `afforddex eval train` (its models) and
`afforddex bench stages` (the timing table and latency plots)."""

from __future__ import annotations

import json
from pathlib import Path

import typer


def _fail(message: str) -> None:
    typer.echo(f"error: {message}", err=True)
    raise typer.Exit(2)


def run_tables(split_name: str, methods_text: str, data: Path, release: Path, stride: int, grasps: int,
               iterations: int, seed: int, out: Path, models_root: Path, merge: bool = False,
               gfm_temperature: float = 1.0) -> None:
    from afforddex_core.benchmark.charts import bar_charts
    from afforddex_core.benchmark.methods import parse_methods, parse_split
    from afforddex_core.benchmark.run import BenchConfig, merge_results, run_benchmark
    from afforddex_core.benchmark.tables import SPLIT_NAMES, ablation_table, generalisation_table, main_table
    from afforddex_core.data.scene_index import read_scene_index

    try:
        split, methods = parse_split(split_name), parse_methods(methods_text)
    except ValueError as e:
        _fail(str(e))
    try:
        read_scene_index(data)  # before any output folder is made
    except (FileNotFoundError, ValueError) as e:
        _fail(str(e))
    out.mkdir(parents=True, exist_ok=True)
    base = BenchConfig(data=str(data), release=str(release), split=split, models_root=str(models_root),
                       stride=stride, grasps=grasps, iterations=iterations, seed=seed,
                       gfm_temperature=gfm_temperature)
    import dataclasses

    earlier = json.loads((out / f"{split}.json").read_text()) if merge and (out / f"{split}.json").is_file() else None

    def merged(new: dict, key: str | None = None) -> dict:
        if earlier is None:
            return new
        return merge_results(earlier[key] if key else earlier, new)

    try:
        if split == "one_shot_a":  # zero-shot (Open Set A's models) against one-shot, on the same objects
            zero = merged(run_benchmark(dataclasses.replace(base, model_split="open_set_a"), methods,
                                        progress=typer.echo), "zero_shot")
            one = merged(run_benchmark(base, methods, progress=typer.echo), "one_shot")
            result = {"zero_shot": zero, "one_shot": one}
            text = ["# Generalisation: zero-shot against one-shot", "", generalisation_table(zero, one)]
            charts = [bar_charts(one, out / f"{split}_bars.png", f"{SPLIT_NAMES[split]}, one-shot models")]
        else:
            result = merged(run_benchmark(base, methods, progress=typer.echo))
            text = [f"# Benchmark on {SPLIT_NAMES[split]}", "", main_table(result), "", "## Ablations", "",
                    ablation_table(result)]
            charts = [bar_charts(result, out / f"{split}_bars.png", SPLIT_NAMES[split])]
    except (ValueError, FileNotFoundError) as e:
        _fail(str(e))
    (out / f"{split}.md").write_text("\n".join(text) + "\n")
    (out / f"{split}.json").write_text(json.dumps(result, indent=1))
    typer.echo("\n".join(text))
    typer.echo(f"wrote {out / f'{split}.md'}, {out / f'{split}.json'}, " + ", ".join(str(c) for c in charts))


def eval_train(
    split: str = typer.Option("A", help="A | B | close | one-shot (one_shot_a)"),
    methods: str = typer.Option("all", help="'all' or method keys: the models they need"),
    # measured on 2 cores: one training on both threads takes about 17 min, two at once on one thread each
    # 45-55 min for the pair, so one at a time is the default
    jobs: int = typer.Option(1, min=1, help="trainings at a time"),
    threads: int = typer.Option(2, min=1, help="torch CPU threads per training"),
    data: Path = typer.Option(Path("dataset/scenes"), help="rebuilt scene directory"),
    models_root: Path = typer.Option(Path("benchmark"), help="where benchmark models live (ROOT/SPLIT/KEY/)"),
) -> None:
    """Train the models the benchmark's methods need on a split (those not yet trained; each resumable)."""
    from afforddex_core.benchmark.methods import parse_methods, parse_split
    from afforddex_core.benchmark.train_queue import train_missing

    try:
        split_key, chosen = parse_split(split), parse_methods(methods)
    except ValueError as e:
        _fail(str(e))
    keys = list(dict.fromkeys(k for m in chosen for k in m.models()))
    splits = ["open_set_a", "one_shot_a"] if split_key == "one_shot_a" else [split_key]
    failed = 0
    for s in splits:
        codes = train_missing(keys, s, models_root, jobs, threads, data, log=typer.echo)
        failed += sum(1 for c in codes.values() if c != 0)
    raise typer.Exit(1 if failed else 0)


def bench_stages(
    out: Path = typer.Option(Path("benchmark/results"), help="folder for timing.md, timing.json and the plots"),
    repeats: int = typer.Option(5, min=1, help="timed repeats per figure (median)"),
    points: str = typer.Option("1024,2048,4096,8192", help="cloud sizes of the latency plot"),
    grasps: str = typer.Option("1,4,8,16,32", help="grasp counts of the latency plot"),
    ddpm: Path = typer.Option(None, help="a DDPM GFM checkpoint (default: benchmark/open_set_a/gfm_ddpm if "
                              "trained, else an untrained network of the same size)"),
) -> None:
    """The timing table (AFM, GFM with flow matching, DDPM and DDIM, the optimisation) and latency plots."""
    from afforddex_core.benchmark.methods import model_path
    from afforddex_core.benchmark.timing import CATEGORY, SENTENCE, StageTimer, TimingConfig, write_timing
    from afforddex_core.model_files import load_model
    from afforddex_core.text import get_text_encoder

    try:
        sizes = [int(v) for v in points.split(",")]
        counts = [int(v) for v in grasps.split(",")]
    except ValueError:
        _fail("--points and --grasps are comma-separated integers")
    if min(sizes) < 256 or min(counts) < 1:
        _fail("cloud sizes must be >= 256 and grasp counts >= 1")
    ddpm = ddpm or model_path("gfm_ddpm", "open_set_a")
    afm, encoder = load_model(model_path("afm", "open_set_a"))[0], get_text_encoder("minilm")
    timer = StageTimer(afm, load_model(model_path("gfm", "open_set_a"))[0], load_model(ddpm)[0] if ddpm else None,
                       encoder.encode([SENTENCE]), afm.sentence_features(encoder, SENTENCE, CATEGORY))
    out.mkdir(parents=True, exist_ok=True)
    lines, files = write_timing(timer, TimingConfig(repeats=repeats), sizes, counts, out)
    typer.echo("\n".join(lines))
    typer.echo("wrote " + ", ".join(str(f) for f in files))
