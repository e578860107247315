"""PlanGrasp and GenerateAffordance across processes: intention, affordance and grasp_generation nodes
end to end from a command and a cloud, the bad inputs, and concurrent requests (no deadlock)."""

from __future__ import annotations

import threading

import numpy as np
import pytest
from sensor_msgs.msg import JointState, PointCloud2

from afforddex_core.arm.arm_model import ArmModel
from afforddex_core.data.objects.catalog import sample_object
from afforddex_core.robots.gen3 import GEN3_HOME
from afforddex_msgs.msg import Instruction as InstructionMsg
from afforddex_msgs.srv import GenerateAffordance, PlanGrasp
from afforddex_ros.planner_msgs import affordance_from_cloud
from afforddex_ros.pointcloud import to_pointcloud2
from ros_fixtures import driver, start_launch, write_launch

PLAN = "/afforddex/plan_grasp"
AFFORD = "/afforddex/generate_affordance"
ITERATIONS = 40  # optimisation steps in these tests (200 by default): CI's two cores run three nodes


def mug_cloud(count: int = 4096) -> np.ndarray:
    pts, _, _ = sample_object("mug", 0, seed=0).surface(count, seed=1)
    return (pts + np.array([0.5, 0.0, 0.0]) - np.array([0.0, 0.0, pts[:, 2].min()])).astype(np.float32)


def cloud_msg(points: np.ndarray, frame: str = "world") -> PointCloud2:
    return to_pointcloud2({"xyz": points}, frame)


@pytest.fixture(scope="module")
def nodes(tmp_path_factory):
    """The three nodes, started once for the module (loading the models takes a while)."""
    tmp = tmp_path_factory.mktemp("planner_nodes")
    launch_file = write_launch(tmp / "planner.yaml", [
        driver("intention"), driver("affordance"),
        driver("grasp_generation", optimize_iterations=ITERATIONS, service_timeout_s=120.0)])
    proc = start_launch(launch_file, tmp / "planner.log")
    yield proc
    print(f"--- planner.log (exit {proc.stop()}) ---\n{proc.output()}")


def plan(probe, command: str = "", cloud: PointCloud2 | None = None, n: int = 4, instruction=None,
         timeout: float = 240.0):
    req = PlanGrasp.Request(command=command, num_grasps=n)
    if cloud is not None:
        req.cloud = cloud
    if instruction is not None:
        req.instruction = instruction
    return probe.call(PlanGrasp, PLAN, req, timeout=timeout, attempts=1)


def test_plan_grasp_from_a_command_and_a_cloud(probe, nodes):
    arm = probe.node.create_publisher(JointState, "/joint_states", 10)  # an arm at home, for the execution check
    planned = threading.Event()

    def publish_arm() -> None:
        while not planned.wait(0.05):
            arm.publish(JointState(name=list(ArmModel().arm.names), position=list(GEN3_HOME)))

    threading.Thread(target=publish_arm, daemon=True).start()
    try:
        res = plan(probe, "use the mug by its handle", cloud_msg(mug_cloud()))
    finally:
        planned.set()
    assert "no arm state" not in res.message and "home pose" not in res.message, res.message  # planned from it
    assert res.success, res.message
    assert res.instruction.category == "mug" and res.instruction.part == "handle"
    assert len(res.grasps) == 4 and all(g.hand_name == "leap_right" and len(g.joint_positions) == 16
                                        for g in res.grasps)
    scores = [g.score for g in res.grasps]
    assert scores == sorted(scores, reverse=True)
    assert res.grasps[0].header.frame_id == "world"
    pts, aff = affordance_from_cloud(res.affordance)
    assert pts.shape == (4096, 3) and aff.min() >= 0.0 and aff.max() <= 1.0
    assert {"intention", "afm", "gfm", "optimize"} <= set(res.stage_names)
    # the grasps sit at the object (the cloud is at x = 0.5 m), not at the origin of the training frame
    centre = np.array([[g.wrist_pose.position.x, g.wrist_pose.position.y] for g in res.grasps]).mean(0)
    assert np.linalg.norm(centre - [0.5, 0.0]) < 0.2, centre
    # 1.05 m from the arm's base (grasp_dispatch's default pose, x = -0.55 m): beyond the Gen3's 0.89 m reach
    assert "4 of 4 grasps cannot be executed by the arm (ranked last): 4 out of reach" in res.message, res.message
    # each grasp carries its own verdict
    assert all(g.execution == g.EXECUTION_REFUSED and "reach" in g.execution_note for g in res.grasps)


def test_generate_affordance_service(probe, nodes):
    ins = InstructionMsg(category="mug", intention="use", part="handle", sentence="use the mug by contacting the handle")
    res = probe.call(GenerateAffordance, AFFORD, GenerateAffordance.Request(instruction=ins, cloud=cloud_msg(mug_cloud())),
                     timeout=120, attempts=1)
    assert res.success, res.message
    pts, aff = affordance_from_cloud(res.affordance)
    assert len(pts) == 4096 and np.isfinite(aff).all()


def test_the_fixture_a_map_skips_is_named_by_both_services(probe, nodes):
    """A hammer on its base: the affordance service's reply and PlanGrasp's (the map from that service) both say
    that the map is 0 on the base."""
    from afforddex_core.data.scenes.cloud import render_scene
    from afforddex_core.data.scenes.placement import place

    obj = sample_object("hammer", 3, 0)
    placement = place(obj, 0)
    cloud = cloud_msg(render_scene(obj, placement.scene_from_object, placement.support, 0).points)
    ins = InstructionMsg(category="hammer", intention="hold", part="handle", sentence="hold the hammer by its handle")
    res = probe.call(GenerateAffordance, AFFORD, GenerateAffordance.Request(instruction=ins, cloud=cloud),
                     timeout=120, attempts=1)
    assert res.success and "cylindrical base" in res.message, res.message
    planned = plan(probe, cloud=cloud, instruction=ins, n=2)
    assert planned.success and "cylindrical base" in planned.message, planned.message


@pytest.mark.parametrize("case", ["empty", "nan", "flat", "wrong_frame", "no_command"])
def test_bad_inputs_give_a_reason(probe, nodes, case):
    clouds = {"empty": np.zeros((0, 3), np.float32), "nan": np.full((500, 3), np.nan, np.float32),
              "flat": np.c_[np.random.default_rng(0).uniform(-0.2, 0.2, (2000, 2)), np.zeros(2000)].astype(np.float32),
              "wrong_frame": mug_cloud(), "no_command": mug_cloud()}
    cloud = cloud_msg(clouds[case], "camera_link" if case == "wrong_frame" else "world")
    if case == "empty":
        cloud.width = 0  # an empty request cloud means "use the latest fused cloud": none has been received
    res = plan(probe, "" if case == "no_command" else "hold the mug", cloud, timeout=120)
    assert not res.success and res.message
    expected = {"empty": "no scene cloud has been received yet (waited 5 s)", "nan": "usable points", "flat": "flat", "wrong_frame": "frame",
                "no_command": "no sentence"}[case]
    assert expected in res.message, res.message


def test_nan_points_are_dropped_with_a_note(probe, nodes):
    pts = mug_cloud()
    pts[::10] = np.nan
    res = plan(probe, "lift the mug", cloud_msg(pts))
    assert res.success, res.message
    assert "NaN" in res.message
    # no arm publishes here (the first test's stopped): the execution check says where it planned from
    assert "no arm state within 1 s on /joint_states: the execution check planned from the home pose" in res.message


def test_unknown_category_is_a_stated_limitation(probe, nodes):
    res = plan(probe, "grab the zorblax by its body", cloud_msg(mug_cloud()))
    assert res.message
    if res.success:
        assert "category" in res.message or "not a dataset category" in res.message, res.message


def test_ten_million_points_are_thinned(probe, nodes):
    base = mug_cloud(100_000)
    rng = np.random.default_rng(0)
    big = (base[rng.integers(0, len(base), 10_000_000)] + rng.normal(0, 5e-4, (10_000_000, 3))).astype(np.float32)
    res = plan(probe, "lift the mug", cloud_msg(big), n=2)
    assert res.success, res.message
    assert "thinned" in res.message
    assert res.affordance.width == 4096


def test_concurrent_requests_do_not_deadlock(probe, nodes):
    results: list = [None, None]

    def worker(i: int) -> None:
        results[i] = plan(probe, "hand over the mug", cloud_msg(mug_cloud()), n=2)

    threads = [threading.Thread(target=worker, args=(i,)) for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(300)
    assert all(r is not None and r.success for r in results), [getattr(r, "message", None) for r in results]
