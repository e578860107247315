"""The web viewer (`afforddex view`) in headless Chromium: the 3D canvas shows the cloud in affordance colours
and the selected grasp's hand, from a plan file and live from the topics; bad plan files are refused."""

from __future__ import annotations

import io
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from PIL import Image
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import PointCloud2
from visualization_msgs.msg import MarkerArray

from afforddex_core.viewer.colours import affordance_colours
from afforddex_core.viewer.plan_file import PlanView, save_plan
from afforddex_core.viewer.scene import HAND_COLOUR
from ros_fixtures import wait_for

REPO = Path(__file__).resolve().parents[1]
CHROMIUM = Path("/usr/bin/chromium")
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--use-angle=swiftshader", "--enable-unsafe-swiftshader"]  # WebGL in software: no GPU here
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
pytestmark = pytest.mark.skipif(not CHROMIUM.exists(), reason="needs Debian's chromium (make test installs it)")


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _plan() -> PlanView:
    """A cylinder of points whose affordance rises with height, and two open hands beside it."""
    rng = np.random.default_rng(0)
    a = rng.uniform(0, 2 * np.pi, 3000)
    z = rng.uniform(0.0, 0.1, 3000)
    points = np.stack([0.04 * np.cos(a), 0.04 * np.sin(a), z], 1).astype(np.float32)
    rot = np.stack([np.eye(3), np.eye(3)])
    return PlanView(points, (z / 0.1).astype(np.float32), rot, np.array([[0.0, -0.12, 0.05], [0.0, 0.12, 0.05]]),
                    np.zeros((2, 16)), np.array([0.9, 0.1]), "use the test cylinder by its top")


def _screenshot(port: int, wait_text: str, hand: bool) -> tuple[np.ndarray, str]:
    """The page once the canvas shows what _check_canvas looks for, or after 40 s (software WebGL on a loaded
    machine can take longer than a few frames)."""
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=str(CHROMIUM), args=FLAGS, headless=True)
        try:
            page = browser.new_page(viewport={"width": 1000, "height": 700})
            page.goto(f"http://127.0.0.1:{port}", wait_until="load", timeout=60_000)
            page.wait_for_selector("canvas", timeout=60_000)
            page.get_by_text(wait_text).first.wait_for(timeout=60_000)
            time.sleep(4.0)  # the scene's messages arrive and software WebGL draws a few frames
            png, deadline = page.screenshot(), time.monotonic() + 40.0
            while not _drawn(_canvas_figures(_rgb(png)), hand) and time.monotonic() < deadline:
                time.sleep(1.0)
                png = page.screenshot()
            values = page.locator("input").evaluate_all("els => els.map(e => e.value)")  # the selector's value
            text = page.inner_text("body") + "\n" + "\n".join(str(v) for v in values)
        finally:
            browser.close()
    return _rgb(png), text


def _rgb(png: bytes) -> np.ndarray:
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"))


def _near(img: np.ndarray, colour, tol: float = 40.0) -> int:
    return int((np.abs(img.astype(float) - np.asarray(colour, float)).sum(-1) < tol).sum())


def _canvas_figures(img: np.ndarray) -> dict:
    scene = img[220:650, 200:650]  # the middle of the canvas: below the side panel and the notices
    bright = affordance_colours(np.array([0.9]))[0]
    return {"std": float(scene.std()), "colours": int(len(np.unique(scene.reshape(-1, 3), axis=0))),
            "high_affordance_px": _near(scene, bright), "hand_px": _near(scene, HAND_COLOUR, 90.0)}


def _drawn(found: dict, hand: bool) -> bool:
    return found["std"] > 10 and found["colours"] > 100 and found["high_affordance_px"] > 30 and (
        not hand or found["hand_px"] > 200)


def _check_canvas(img: np.ndarray, what: str, hand: bool) -> dict:
    found = _canvas_figures(img)
    print(f"{what}: {found}")
    assert found["std"] > 10 and found["colours"] > 100, f"the 3D canvas looks blank: {found}"
    assert found["high_affordance_px"] > 30, f"no high-affordance colour on the canvas: {found}"
    if hand:
        assert found["hand_px"] > 200, f"the selected grasp's hand is not drawn: {found}"
    return found


def _serve(args: list[str], tmp_path: Path) -> tuple[subprocess.Popen, int]:
    port = _free_port()
    log = open(tmp_path / "viewer.log", "w")
    proc = subprocess.Popen([sys.executable, "-m", "afforddex_ros.cli", "view", *args, "--port", str(port)],
                            cwd=REPO, stdout=log, stderr=subprocess.STDOUT)
    wait_for(lambda: proc.poll() is not None or "viewer at" in (tmp_path / "viewer.log").read_text(), 90,
             "the viewer to serve")
    assert proc.poll() is None, (tmp_path / "viewer.log").read_text()
    return proc, port


def test_a_plan_file_shows_the_affordance_and_the_selected_grasp(tmp_path):
    path = save_plan(tmp_path / "plan.npz", _plan())
    proc, port = _serve([str(path)], tmp_path)
    try:
        img, text = _screenshot(port, "use the test cylinder", hand=True)
    finally:
        proc.terminate()
        proc.wait(timeout=20)
    Image.fromarray(img).save(tmp_path / "viewer.png")
    assert "use the test cylinder by its top" in text and "3000 points" in text and "2 grasps" in text, text
    assert "1: score 0.900" in text, text  # the grasp selector, best grasp first
    _check_canvas(img, "plan file", hand=True)


def test_live_mode_shows_what_the_topics_carry(tmp_path, probe):
    from afforddex_core.hand.config import load_hand_config
    from afforddex_core.hand.model import HandModel
    from afforddex_core.planner import PlannedGrasp
    from afforddex_core.types import DexGrasp
    from afforddex_ros.planner_msgs import affordance_cloud, grasp_markers

    plan = _plan()
    hand = HandModel(load_hand_config("leap_right"))
    grasps = [PlannedGrasp(DexGrasp("leap_right", r, t, q, hand.joint_names, "world"), q, float(s), 0.0, 0.5)
              for r, t, q, s in zip(plan.rotations, plan.translations, plan.joints, plan.scores, strict=True)]
    cloud_pub = probe.node.create_publisher(PointCloud2, "/afforddex/affordance", LATCHED)
    marker_pub = probe.node.create_publisher(MarkerArray, "/afforddex/grasp_markers", LATCHED)
    cloud_pub.publish(affordance_cloud(plan.points, plan.affordance, "world"))
    marker_pub.publish(grasp_markers(grasps, hand, "world", probe.node.get_clock().now().to_msg()))
    proc, port = _serve(["--live"], tmp_path)
    try:
        img, text = _screenshot(port, "live:", hand=False)
    finally:
        proc.terminate()
        code = proc.wait(timeout=60)  # under the full suite's load on two cores it has taken over 20 s
    assert code == 0, (tmp_path / "viewer.log").read_text()  # SIGTERM stops the live viewer cleanly
    assert "3000 points" in text and "2 grasps" in text, text
    _check_canvas(img, "live", hand=False)


@pytest.mark.parametrize("content", [b"", b"not a zip file", None, "array"])
def test_bad_plan_files_are_refused_clearly(tmp_path, content):
    path = tmp_path / "bad.npz"
    if content is None:
        np.savez(path, points=np.zeros((3, 3)))  # a real .npz without the plan's arrays
    elif content == "array":
        path = tmp_path / "cloud.npy"
        np.save(path, np.zeros((5, 3)))  # one array, no archive
    else:
        path.write_bytes(content)
    res = subprocess.run([sys.executable, "-m", "afforddex_ros.cli", "view", str(path), "--port", str(_free_port())],
                         cwd=REPO, capture_output=True, text=True, timeout=120)
    assert res.returncode == 2 and "is not a plan file" in res.stderr, res.stderr
