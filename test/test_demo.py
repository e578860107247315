"""The README's demo command runs to exit 0 and reports what it measured."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def test_demo_runs_and_passes():
    res = subprocess.run([sys.executable, "-m", "afforddex_ros.cli", "demo", "--drivers-only"], cwd=REPO, capture_output=True,
                         text=True, timeout=180)
    out = res.stdout + res.stderr
    assert res.returncode == 0, out[-5000:]
    assert "demo passed" in out and "max tracking error during motion" in out
    assert "[mock_gen3_driver]" in out and "[mock_leap_driver]" in out
    assert "all nodes stopped" in out
