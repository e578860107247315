"""The code base passes ruff (pyflakes, pycodestyle, isort, bugbear, pyupgrade; ruff.toml)."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]


def test_ruff_is_clean():
    ruff = Path(sys.prefix) / "bin" / "ruff"
    if not ruff.exists() and not shutil.which("ruff"):
        pytest.skip("ruff is not installed (pip install -e '.[test]')")
    res = subprocess.run([str(ruff if ruff.exists() else "ruff"), "check", "afforddex_core", "afforddex_ros", "test",
                          "launch", "setup.py", "tools"], cwd=REPO, capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stdout[-4000:]
