"""`afforddex record`: write live topics to a rosbag2 MCAP bag (raw CDR, as received)."""

from __future__ import annotations

import threading
import time
from pathlib import Path

import rclpy
from rclpy.executors import SingleThreadedExecutor
from rosbags.rosbag2 import StoragePlugin, Writer

from afforddex_core.perception.bags import TYPESTORE
from afforddex_ros.msg_types import message_class


def record(bag: Path, topics: list[str], duration: float = 0.0, discover_s: float = 10.0) -> int:
    if bag.exists():
        print(f"error: {bag} exists; choose a new bag folder")
        return 2
    rclpy.init()
    node = rclpy.create_node("afforddex_recorder")
    lock = threading.Lock()
    counts = dict.fromkeys(topics, 0)
    writer = Writer(bag, version=9, storage_plugin=StoragePlugin.MCAP)
    writer.open()
    conns = {}
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    spin = threading.Thread(target=executor.spin, daemon=True)
    spin.start()
    code = 0
    try:
        deadline = time.monotonic() + discover_s
        pending = set(topics)
        while pending and time.monotonic() < deadline:
            for name, types in node.get_topic_names_and_types():
                if name in pending:
                    msgtype = types[0]
                    if msgtype not in TYPESTORE.types:
                        print(f"warning: {name} has type {msgtype}, which the Jazzy typestore lacks; not recorded")
                        pending.discard(name)
                        continue
                    conns[name] = writer.add_connection(name, msgtype, typestore=TYPESTORE)

                    def on_raw(raw: bytes, topic=name) -> None:
                        with lock:
                            writer.write(conns[topic], time.time_ns(), raw)
                            counts[topic] += 1

                    node.create_subscription(message_class(msgtype), name, on_raw, 100, raw=True)
                    pending.discard(name)
            time.sleep(0.1)
        if pending:
            print(f"warning: no publisher seen within {discover_s:.0f} s for {sorted(pending)}")
        print(f"recording {sorted(conns)} to {bag}" + (f" for {duration:.1f} s" if duration else " (Ctrl-C stops)"))
        end = time.monotonic() + duration if duration > 0 else float("inf")
        while time.monotonic() < end:
            time.sleep(0.05)
    except KeyboardInterrupt:
        pass
    finally:
        executor.shutdown()
        spin.join(timeout=5.0)
        with lock:
            writer.close()
        node.destroy_node()
        rclpy.try_shutdown()
    print("recorded " + ", ".join(f"{t}: {n}" for t, n in counts.items()))
    return code
