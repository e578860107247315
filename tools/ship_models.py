"""Copy trained runs into the shipped checkpoint folder with their cards (run from the repository root).

    python tools/ship_models.py models/afm_open_set_a models/gfm_open_set_a models/gfm_language_only_open_set_a
"""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

from afforddex_core.model_files import shipped_dir

NAMES = {"afm": "afm", "gfm": "gfm"}


def main(runs: list[str]) -> None:
    out = Path("afforddex_core/checkpoints") / shipped_dir().name
    out.mkdir(parents=True, exist_ok=True)
    for run in map(Path, runs):
        name = "gfm_language_only" if "language_only" in run.name else run.name.split("_")[0]
        shutil.copy(run / "model.pt", out / f"{name}.pt")
        shutil.copy(run / "card.md", out / f"{name}.md")
        shutil.copy(run / "metrics.csv", out / f"{name}.csv")
        print(f"{run} -> {out / name}.pt ({(out / f'{name}.pt').stat().st_size / 1e6:.1f} MB)")


if __name__ == "__main__":
    main(sys.argv[1:])
