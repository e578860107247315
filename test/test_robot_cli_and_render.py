"""The robot-facing commands: render-hand, export-robot, bench-hand; the Gen3+LEAP mount; renders."""

from __future__ import annotations

import math
import subprocess
import sys

import matplotlib.image as mpimg
import mujoco
import numpy as np
import pytest

from afforddex_core.robots.description import Pose
from afforddex_core.robots.gen3_leap import gen3_with_leap
from afforddex_core.robots.mjcf import to_mjcf
from afforddex_core.robots.shadow_hand import SHADOW_CANONICAL, coupling_violation


def cli(*args: str, timeout: float = 300) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "afforddex_ros.cli", *args], capture_output=True, text=True,
                          timeout=timeout)


@pytest.mark.parametrize("hand", ["leap", "shadow"])
def test_render_hand_writes_a_picture_of_the_hand(tmp_path, hand):
    out = tmp_path / f"{hand}.png"
    res = cli("render-hand", "--hand", hand, "--pose", "open", "--out", str(out))
    assert res.returncode == 0, res.stderr
    img = mpimg.imread(out)[..., :3]
    assert img.shape[0] > 500 and img.shape[1] > 500
    dark = (img.mean(-1) < 0.6).mean()  # hand pixels against the light background
    assert 0.03 < dark < 0.6, f"{dark:.3f} of the picture is hand"


def test_render_hand_rejects_an_unknown_hand_or_pose(tmp_path):
    res = cli("render-hand", "--hand", "allegro", "--out", str(tmp_path / "x.png"))
    assert res.returncode == 2 and "unknown hand 'allegro'" in res.stderr
    res = cli("render-hand", "--hand", "leap", "--pose", "fist", "--out", str(tmp_path / "x.png"))
    assert res.returncode == 2 and "no pose 'fist'" in res.stderr


@pytest.mark.parametrize("robot, fmt", [("gen3_leap", "mjcf"), ("leap_right", "urdf"), ("shadow", "mjcf")])
def test_export_robot(tmp_path, robot, fmt):
    out = tmp_path / f"{robot}.{fmt}"
    res = cli("export-robot", robot, "--format", fmt, "--out", str(out))
    assert res.returncode == 0, res.stderr
    text = out.read_text()
    if fmt == "mjcf":
        model = mujoco.MjModel.from_xml_string(text)
        assert model.nu == model.njnt
    else:
        assert text.count('type="revolute"') == 16
    assert cli("export-robot", "kuka").returncode == 2


def test_bench_hand_prints_its_table():
    res = cli("bench-hand", "--hand", "leap", "--repeats", "1", timeout=600)
    assert res.returncode == 0, res.stderr
    for case in ("FK (all links)", "surface points + object SDF grid, forward+backward", "signed distance to hand"):
        assert case in res.stdout


def test_mount_transform_is_a_parameter():
    def palm_z(mount: Pose) -> float:
        model = mujoco.MjModel.from_xml_string(to_mjcf(gen3_with_leap(mount)))
        data = mujoco.MjData(model)
        mujoco.mj_kinematics(model, data)
        return float(data.body("palm").xpos[2])

    low = palm_z(Pose.from_rpy((0, 0, 0.0), (0, -math.pi / 2, 0)))
    high = palm_z(Pose.from_rpy((0, 0, 0.05), (0, -math.pi / 2, 0)))
    assert high - low == pytest.approx(0.05, abs=1e-9)  # straight-up arm: the flange z is world z


def test_shadow_coupling_is_reported():
    assert coupling_violation(np.zeros(22)).max() == 0.0
    q = np.array(SHADOW_CANONICAL)
    assert coupling_violation(q)[0] > 0.3  # DexGraspNet's canonical pose breaks the FF tendon (J1 0.6, J0 0)


def test_render_scene_with_affordance_colours(tmp_path):
    from afforddex_core.render.scene_png import render_scene

    pts = np.random.default_rng(0).normal(size=(500, 3)) * 0.05
    out = render_scene(tmp_path / "cloud.png", points=pts, values=np.linspace(0, 1, 500))
    img = mpimg.imread(out)[..., :3]
    assert img.std() > 0.05
    with pytest.raises(ValueError, match=r"\(N, 3\)"):
        render_scene(tmp_path / "bad.png", points=np.zeros((5, 2)))
