"""`afforddex eval ...`: benchmarks that print figures."""

from __future__ import annotations

from pathlib import Path

import typer

from afforddex_ros.cli_benchmark import eval_train, run_tables
from afforddex_ros.cli_outputs import check_output

eval_app = typer.Typer(help="Evaluate AffordDex components and print the figures; with --split, the benchmark.")
eval_app.command("train")(eval_train)


@eval_app.callback(invoke_without_command=True)
def eval_benchmark(
    ctx: typer.Context,
    split: str = typer.Option(None, help="the benchmark on A | B | close | one-shot (zero-shot against one-shot)"),
    methods: str = typer.Option("all", help="'all' or comma-separated: ours, language, contact, part, "
                                "gt_affordance, ddpm, ddim, no_opt, pen_loss"),
    data: Path = typer.Option(Path("dataset/scenes"), help="rebuilt scene directory"),
    release: Path = typer.Option(Path("dataset/release"), help="the release the scenes came from"),
    stride: int = typer.Option(2, min=1, help="every n-th test object"),
    grasps: int = typer.Option(4, min=1, help="grasps a scene and method"),
    iterations: int = typer.Option(200, min=0, help="optimisation iterations"),
    gfm_temperature: float = typer.Option(1.0, min=0.0, help="starting-noise scale of every flow GFM (1: the "
                                          "paper's protocol), whatever each checkpoint samples at elsewhere"),
    seed: int = typer.Option(0),
    out: Path = typer.Option(Path("benchmark/results"), help="folder for SPLIT.md, SPLIT.json, SPLIT_bars.png"),
    models_root: Path = typer.Option(Path("benchmark"), help="benchmark models (ROOT/SPLIT/KEY/model.pt)"),
    merge: bool = typer.Option(False, "--merge", help="keep the rows of other methods from OUT/SPLIT.json (run with "
                               "the same settings): add methods without re-running the rest"),
) -> None:
    """`afforddex eval --split A --methods all`: the paper's tables for our methods and baselines."""
    if ctx.invoked_subcommand is not None:
        return
    if split is None:
        typer.echo(ctx.get_help())
        raise typer.Exit(0)
    run_tables(split, methods, data, release, stride, grasps, iterations, seed, out, models_root, merge,
               gfm_temperature)


@eval_app.command("intention")
def eval_intention(
    backend: str = typer.Option("rule", help="rule | mllm | all"),
    corpus: Path = typer.Option(None, help="labelled commands (.tsv, see the packaged data/commands.tsv)"),
    heldout: bool = typer.Option(True, help="also score the packaged held-out commands"),
    base_url: str = typer.Option(None, help="OpenAI-compatible server for the mllm backend"),
    model: str = typer.Option("gpt-4o", help="model name on that server"),
    timeout_s: float = typer.Option(20.0, help="request timeout of the mllm backend (s)"),
    api_key_env: str = typer.Option("OPENAI_API_KEY", help="environment variable holding the API key"),
    errors: bool = typer.Option(False, "--errors", help="list every wrong slot"),
) -> None:
    """Per-slot accuracy (category, intention, part, direction) of each intention backend."""
    from importlib import resources

    from afforddex_core.intention.corpus import load_corpus
    from afforddex_core.intention.report import evaluate_mllm, evaluate_offline, format_report

    if backend not in ("rule", "mllm", "all"):
        typer.echo("error: --backend must be rule, mllm or all", err=True)
        raise typer.Exit(2)
    sets = {"corpus": corpus}
    if corpus is None:
        sets = {"commands.tsv": None}
        if heldout:
            sets["commands_heldout.tsv"] = resources.files("afforddex_core.intention").joinpath("data/commands_heldout.tsv")
    try:
        loaded = {name: load_corpus(path) for name, path in sets.items()}
    except (OSError, ValueError) as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(2) from exc
    for name, items in loaded.items():
        typer.echo(f"== {name}: {len(items)} commands")
        if backend in ("rule", "all"):
            _print(format_report(report := evaluate_offline(items)), report, errors)
        if backend in ("mllm", "all"):
            if not base_url:
                typer.echo("backend mllm: skipped (give --base-url of an OpenAI-compatible server)")
                continue
            from afforddex_core.intention.mllm import MllmConfig, MllmParser

            parser = MllmParser(MllmConfig(base_url=base_url, model=model, timeout_s=timeout_s,
                                           api_key_env=api_key_env))
            report = evaluate_mllm(items, parser, progress=lambda i, n: typer.echo(f"  {i}/{n}", err=True)
                                   if i % 25 == 0 or i == n else None)
            _print(format_report(report), report, errors)


def _print(lines: list[str], report, errors: bool) -> None:
    for line in lines:
        typer.echo(line)
    if errors:
        for item, slot, want, got in report.errors:
            typer.echo(f"    line {item.line} {slot}: expected {want!r}, got {got!r}  <- {item.command}")


@eval_app.command("models")
def eval_models(
    data: Path = typer.Option(Path("dataset/scenes"), help="rebuilt scene directory"),
    release: Path = typer.Option(Path("dataset/release"), help="the release the scenes came from (object records)"),
    split: str = typer.Option("open_set_a", help="open_set_a | open_set_b | open_set_a_dev[2|3] (choose models on their unseen)"),
    afm: Path = typer.Option(None, help="AFM checkpoint (default: the shipped one)"),
    gfm: Path = typer.Option(None, help="GFM checkpoint (default: the shipped one)"),
    language_only: Path = typer.Option(None, help="language-only GFM (default: the shipped one)"),
    stride: int = typer.Option(2, min=1, help="every n-th unseen test object"),
    offset: int = typer.Option(0, min=0, help="from the n-th (below --stride; --stride 2 --offset 1: the other half)"),
    grasps: int = typer.Option(4, min=1, help="grasps sampled per group"),
    iterations: int = typer.Option(200, min=0, help="optimisation iterations"),
    objects: str = typer.Option("unseen", help="unseen: unseen-category test objects; val: seen-category ones; all: "
                                "every object of --data (e.g. scenes of your own objects)"),
    afm_temperature: float = typer.Option(None, min=0.0, help="AFM starting-noise scale (default: the model's)"),
    gfm_temperature: float = typer.Option(None, min=0.0, help="GFMs' starting-noise scale (default: each model's)"),
    affordance_only: bool = typer.Option(False, "--affordance-only", help="only the AFM Point IoU"),
    evaluator: Path = typer.Option(None, help="evaluator checkpoint for FID and R-precision (default: the shipped "
                                   "one where there is one)"),
    out: Path = typer.Option(None, help="also write the result as JSON here"),
    seed: int = typer.Option(0),
    compiled: bool = typer.Option(False, "--compile", help="torch.compile the GFMs and the optimisation, as "
                                  "`afforddex plan --compile` and the grasp_generation node's compile parameter"),
) -> None:
    """AFM Point IoU, and GFM (with and without affordance) grasps raw and optimised: penetration,
    simulated success (both criteria), how far the optimisation moved the hand; on unseen categories."""
    import json

    from afforddex_core.eval.model_eval import EvalConfig, evaluate, table
    from afforddex_core.model_files import shipped_dir

    d = shipped_dir()
    if objects not in ("unseen", "val", "all"):
        typer.echo("error: --objects must be unseen, val or all", err=True)
        raise typer.Exit(2)
    if offset >= stride:
        typer.echo(f"error: --offset must be below --stride ({stride})", err=True)
        raise typer.Exit(2)
    cfg = EvalConfig(data=str(data), release=str(release), split=split, stride=stride, offset=offset, grasps=grasps,
                     iterations=iterations, seed=seed, objects=objects, afm_temperature=afm_temperature,
                     gfm_temperature=gfm_temperature, affordance_only=affordance_only, compiled=compiled)
    evaluator = evaluator or (d / "evaluator.pt" if (d / "evaluator.pt").is_file() else None)
    try:
        check_output("--out", out)  # before the evaluation, not after it
        result = evaluate(cfg, afm or d / "afm.pt", {"GFM (affordance)": gfm or d / "gfm.pt",
                                                     "GFM (language only)": language_only or d / "gfm_language_only.pt"},
                          evaluator_path=evaluator)
    except (FileNotFoundError, ValueError) as e:  # no dataset, an unknown split, a checkpoint of the wrong kind
        typer.echo(f"error: {e}", err=True)
        raise typer.Exit(2) from e
    typer.echo(table(result))
    if out is not None:
        out.write_text(json.dumps(result, indent=1))
        typer.echo(f"wrote {out}")
