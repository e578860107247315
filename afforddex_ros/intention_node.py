"""Node `intention`: the ParseIntention service and the latest Instruction on a latched topic."""

from __future__ import annotations

import time

from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from afforddex_core.intention.instruction import Instruction
from afforddex_core.intention.mllm import MllmConfig, MllmParser
from afforddex_core.intention.offline import OfflineParser
from afforddex_core.intention.validation import CommandError
from afforddex_core.perception.ros_formats import FrameError
from afforddex_msgs.msg import Instruction as InstructionMsg
from afforddex_msgs.srv import ParseIntention
from afforddex_ros.instruction_conversions import instruction_to_msg, optional_camera_pose, optional_image
from afforddex_ros.node_main import run_node
from afforddex_ros.params import declare

LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)


class IntentionNode(Node):
    def __init__(self) -> None:
        super().__init__("intention")
        backend = declare(self, "backend", "rule", "rule (offline parser) or mllm (OpenAI-compatible server)")
        topic = declare(self, "instruction_topic", "/afforddex/instruction", "Latest Instruction (latched)")
        service = declare(self, "service_name", "/afforddex/parse_intention", "ParseIntention service name")
        preload = declare(self, "preload_text_encoder", True, "Load MiniLM at start so the first call is fast")
        config = MllmConfig(
            base_url=declare(self, "mllm.base_url", MllmConfig.base_url, "OpenAI-compatible API base URL"),
            model=declare(self, "mllm.model", MllmConfig.model, "Model name on that server"),
            timeout_s=declare(self, "mllm.timeout_s", MllmConfig.timeout_s, "Request timeout (s)", low=0.1, high=600.0),
            api_key_env=declare(self, "mllm.api_key_env", MllmConfig.api_key_env,
                                "Environment variable holding the API key (the key itself is never a parameter)"),
        )
        offline = OfflineParser()
        if backend == "mllm":
            self.parser = MllmParser(config, fallback=offline)
            where = f"{config.model} at {config.base_url}"
        elif backend == "rule":
            self.parser = offline
            where = "offline parser"
        else:
            raise ValueError(f"parameter backend must be 'rule' or 'mllm', got {backend!r}")
        if preload:
            offline.parse("I am thirsty")  # loads the text encoder and the prototype features
        self.pub = self.create_publisher(InstructionMsg, topic, LATCHED)
        self.create_service(ParseIntention, service, self.on_parse)
        self.get_logger().info(f"intention ready ({where}): service {self.resolve_service_name(service)}, "
                               f"latest instruction on {topic}")

    def on_parse(self, request: ParseIntention.Request, response: ParseIntention.Response) -> ParseIntention.Response:
        start = time.perf_counter()
        try:
            image = optional_image(request.image)
            pose = optional_camera_pose(request.camera_pose)
            result = self._parse(request.command, pose, image)
        except (CommandError, FrameError) as err:
            response.success, response.message = False, f"{getattr(err, 'kind', 'error')}: {err}"
            self.get_logger().warning(f"ParseIntention refused: {response.message}")
            return response
        except Exception as err:  # never let one request take the node down
            response.success, response.message = False, f"internal error: {type(err).__name__}: {err}"
            self.get_logger().error(f"ParseIntention failed: {response.message}")
            return response
        response.instruction = instruction_to_msg(result)
        response.success = True
        response.message = f"{result.sentence} ({result.source}, {1000 * (time.perf_counter() - start):.1f} ms)" + (
            f"; {result.note}" if result.note else "")
        self.pub.publish(response.instruction)
        return response

    def _parse(self, command: str, pose, image) -> Instruction:
        if isinstance(self.parser, OfflineParser):
            return self.parser.parse(command, pose)
        return self.parser.parse(command, pose, image)


def main(args: list[str] | None = None) -> int:
    return run_node(IntentionNode, args)
