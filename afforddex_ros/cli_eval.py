"""`afforddex eval ...`: benchmarks that print figures."""

from __future__ import annotations

from pathlib import Path

import typer

eval_app = typer.Typer(no_args_is_help=True, help="Evaluate AffordDex components and print the figures.")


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
