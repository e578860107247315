"""A node for the interface round-trip test: serves every afforddex_msgs service
and action and echoes what it was sent, so a second process can check that each
field survives serialisation. Run as its own process."""

from __future__ import annotations

import sys
import time

import rclpy
from rclpy.action import ActionServer
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node

from afforddex_msgs.action import ExecuteGrasp
from afforddex_msgs.srv import GenerateAffordance, ParseIntention, PlanGrasp


class Echo(Node):
    def __init__(self) -> None:
        super().__init__("interface_echo")
        self.create_service(ParseIntention, "/echo/parse_intention", self.parse)
        self.create_service(GenerateAffordance, "/echo/generate_affordance", self.affordance)
        self.create_service(PlanGrasp, "/echo/plan_grasp", self.plan)
        ActionServer(self, ExecuteGrasp, "/echo/execute_grasp", self.execute)
        print("echo ready", flush=True)

    def parse(self, req, res):
        res.success, res.message = True, req.command
        res.instruction.category = req.command.split()[-1]
        res.instruction.sentence = f"{req.image.width}x{req.image.height} {req.camera_pose.header.frame_id}"
        return res

    def affordance(self, req, res):
        res.success, res.message = True, req.instruction.sentence
        res.affordance = req.cloud
        return res

    def plan(self, req, res):
        res.success, res.message = True, req.command
        res.instruction = req.instruction
        res.grasps = [self._grasp(i) for i in range(req.num_grasps)]
        res.affordance = req.cloud
        res.stage_names, res.stage_seconds = ["intention", "afm"], [0.25, 0.5]
        return res

    @staticmethod
    def _grasp(i: int):
        from afforddex_msgs.msg import DexGrasp

        g = DexGrasp(hand_name="leap_right", score=float(i), joint_names=[f"j{i}"], joint_positions=[0.1 * i])
        g.header.frame_id = "world"
        return g

    def execute(self, goal):
        # Feedback is a volatile topic: sent before this side has discovered the client's subscription,
        # it is lost (on a loaded machine discovery can trail the goal). Wait for the subscriber first.
        deadline = time.monotonic() + 10.0
        while self.count_subscribers("/echo/execute_grasp/_action/feedback") < 1 and time.monotonic() < deadline:
            time.sleep(0.02)
        for phase, progress in (("approach", 0.3), ("grasp", 0.7)):
            goal.publish_feedback(ExecuteGrasp.Feedback(phase=phase, progress=progress))
        goal.succeed()
        g = goal.request.grasp
        return ExecuteGrasp.Result(success=True, message=f"{g.hand_name} {g.wrist_pose.position.x}",
                                   lifted=goal.request.lift, max_tracking_error=goal.request.lift_height)


def main() -> int:
    rclpy.init(args=sys.argv)
    node = Echo()
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    node.destroy_node()
    rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
