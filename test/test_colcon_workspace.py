"""The ROS-workstation route: `colcon build` both packages, run an installed node from the install space."""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
VENV = Path(sys.prefix)
SKIP = shutil.ignore_patterns(".venv", ".stamps", "build", "install", "log", "*.egg-info", "__pycache__", ".git",
                              "msg_defs", ".pytest_cache")


@pytest.fixture(scope="module")
def workspace(tmp_path_factory) -> Path:
    colcon = VENV / "bin" / "colcon"
    if not colcon.exists():
        pytest.skip("colcon-common-extensions is not installed (pip install -e '.[test]')")
    ws = tmp_path_factory.mktemp("colcon_ws")
    shutil.copytree(REPO, ws / "src" / "afforddex", ignore=SKIP)
    shutil.copytree(REPO / "msg_defs", ws / "src" / "afforddex_msgs", ignore=shutil.ignore_patterns("build"))
    env = {**os.environ, "AMENT_PREFIX_PATH": str(VENV), "CMAKE_PREFIX_PATH": str(VENV), "VIRTUAL_ENV": str(VENV),
           "PATH": f"{VENV / 'bin'}{os.pathsep}{os.environ['PATH']}"}
    start = time.monotonic()
    res = subprocess.run([str(colcon), "build", "--base-paths", "src", "--event-handlers", "console_direct+"],
                         cwd=ws, env=env, capture_output=True, text=True, timeout=900)
    print(f"colcon build took {time.monotonic() - start:.1f} s")
    assert res.returncode == 0, res.stdout[-6000:] + res.stderr[-3000:]
    return ws


def sourced(ws: Path, command: str, **kw) -> subprocess.Popen:
    env = {**os.environ, "PATH": f"{VENV / 'bin'}{os.pathsep}{os.environ['PATH']}"}
    return subprocess.Popen(["bash", "-c", f". install/setup.bash && {command}"], cwd=ws, env=env, text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, start_new_session=True, **kw)


def test_installed_messages_come_from_the_workspace(workspace: Path):
    proc = sourced(workspace, 'python -c "import afforddex_msgs.msg as m; print(m.__file__); m.DexGrasp()"')
    out, _ = proc.communicate(timeout=60)
    assert proc.returncode == 0, out
    assert str(workspace / "install" / "afforddex_msgs") in out


def test_installed_share_files(workspace: Path):
    share = workspace / "install" / "afforddex" / "share" / "afforddex"
    for rel in ("package.xml", "launch/afforddex.launch.py", "launch/mock_hardware.yaml", "params/mock_hardware.yaml"):
        assert (share / rel).is_file(), rel
    assert (workspace / "install" / "afforddex" / "share" / "ament_index" / "resource_index" / "packages" / "afforddex").is_file()


def test_an_installed_console_script_runs(workspace: Path):
    exe = workspace / "install" / "afforddex" / "lib" / "afforddex" / "mock_gen3_driver"
    assert exe.is_file(), "ros2 run looks for executables in lib/<package>"
    proc = sourced(workspace, f"exec {exe}")
    lines = []
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        line = proc.stdout.readline()
        lines.append(line)
        if "mock Gen3 ready" in line or not line:
            break
    os.killpg(proc.pid, signal.SIGINT)
    proc.wait(timeout=20)
    assert any("mock Gen3 ready" in line for line in lines), "".join(lines)
