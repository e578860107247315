"""Recording live topics to a rosbag2 MCAP bag (raw CDR, as received): `afforddex record`, and the demo's
record of its run (TopicRecorder on a node of its own)."""

from __future__ import annotations

import os
import threading
import time
from pathlib import Path

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rosbags.rosbag2 import StoragePlugin, Writer

from afforddex_core.perception.bags import TYPESTORE
from afforddex_ros.msg_types import message_class
from afforddex_ros.stop_signals import rclpy_init_without_signals, stop_signals


class TopicRecorder:
    """Writes every message of `topics` that `node` receives to a new MCAP bag. Topics are subscribed once a
    publisher shows their type (`discover`, called until it returns nothing pending); `close` ends the bag."""

    def __init__(self, node: Node, bag: Path, topics: list[str]) -> None:
        if bag.exists():
            raise FileExistsError(f"{bag} exists; choose a new bag folder")
        self.node, self.bag = node, bag
        self.lock = threading.Lock()
        self.counts = dict.fromkeys(topics, 0)
        self.pending = set(topics)
        self.skipped: dict[str, str] = {}  # topic -> why it is not recorded
        self.writer = Writer(bag, version=9, storage_plugin=StoragePlugin.MCAP)
        self.writer.open()
        self.conns: dict[str, object] = {}
        self.closed = False

    def discover(self) -> set[str]:
        """Subscribe the topics whose type is now known; the topics still pending."""
        for name, types in self.node.get_topic_names_and_types():
            if name not in self.pending:
                continue
            self.pending.discard(name)
            msgtype = types[0]
            if msgtype not in TYPESTORE.types:
                self.skipped[name] = f"type {msgtype} is not in the Jazzy typestore"
                continue
            with self.lock:
                self.conns[name] = self.writer.add_connection(name, msgtype, typestore=TYPESTORE)
            self.node.create_subscription(message_class(msgtype), name,
                                          lambda raw, topic=name: self._write(topic, raw), 100, raw=True)
        return set(self.pending)

    def _write(self, topic: str, raw: bytes) -> None:
        with self.lock:
            if not self.closed:
                self.writer.write(self.conns[topic], time.time_ns(), raw)
                self.counts[topic] += 1

    def flush(self) -> None:
        """Put the messages rosbags holds in its open chunk (up to 1 MB) into the file and on disk, so that a killed
        recorder loses only what came since (`afforddex recover-bag` reads the rest). Uses the pinned rosbags'
        MCAP writer, which has no public flush."""
        with self.lock:
            storage = getattr(self.writer, "storage", None)
            chunk = getattr(storage, "chunk", None)
            if self.closed or chunk is None or not chunk.msgs:  # a chunk without messages would get no time range
                return
            storage.close_chunk()
            storage.bio.flush()
            os.fsync(storage.bio.fileno())

    def close(self) -> None:
        with self.lock:
            if not self.closed:
                self.closed = True
                self.writer.close()


def record(bag: Path, topics: list[str], duration: float = 0.0, discover_s: float = 10.0, flush_s: float = 1.0) -> int:
    """Record until `duration` s have passed (0: none) or SIGINT / SIGTERM comes; either way the bag is closed,
    so its metadata is written and it replays. Every `flush_s` the messages so far go to disk."""
    if bag.exists():
        print(f"error: {bag} exists; choose a new bag folder")
        return 2
    stop = threading.Event()  # set by SIGINT / SIGTERM; a flag, not an exception, so no write is cut in two
    with stop_signals(lambda _signum: stop.set()):
        return _record(bag, topics, duration, discover_s, flush_s, stop)


def _record(bag: Path, topics: list[str], duration: float, discover_s: float, flush_s: float,
            stop: threading.Event) -> int:
    rclpy_init_without_signals()
    node = rclpy.create_node("afforddex_recorder")
    recorder = TopicRecorder(node, bag, topics)
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    spin = threading.Thread(target=_spin, args=(executor,), daemon=True)
    spin.start()
    try:
        deadline = time.monotonic() + discover_s
        while recorder.discover() and time.monotonic() < deadline and not stop.wait(0.1):
            pass
        for name, why in recorder.skipped.items():
            print(f"warning: {name}: {why}; not recorded")
        if recorder.pending and not stop.is_set():
            print(f"warning: no publisher seen within {discover_s:.0f} s for {sorted(recorder.pending)}")
        print(f"recording {sorted(recorder.conns)} to {bag}" + (f" for {duration:.1f} s" if duration else
                                                                " (Ctrl-C or SIGTERM stops)"), flush=True)
        end = time.monotonic() + duration if duration > 0 else float("inf")
        flushed = time.monotonic()
        while not stop.wait(min(0.05, max(end - time.monotonic(), 0.0))) and time.monotonic() < end:
            if time.monotonic() - flushed >= flush_s:
                recorder.flush()
                flushed = time.monotonic()
    finally:
        executor.shutdown()
        spin.join(timeout=5.0)
        recorder.close()
        node.destroy_node()
        rclpy.try_shutdown()
    print("recorded " + ", ".join(f"{t}: {n}" for t, n in recorder.counts.items()) + f" to {bag}")
    return 0


def _spin(executor: SingleThreadedExecutor) -> None:
    try:
        executor.spin()
    except ExternalShutdownException:  # the context went down first: nothing more to record
        pass
