"""Recovering an MCAP bag whose recording was never closed (the recorder killed, a power cut): it has no
metadata.yaml and no summary, and its last chunk may be cut short, so rosbag2 readers refuse it. Every complete
record is read in file order (the `mcap` library's stream reader) and the messages are written to a new, closed
bag; the source is left as it is."""

from __future__ import annotations

import shutil
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

from mcap.exceptions import EndOfFile, McapError
from mcap.records import Channel, Message, Schema
from mcap.stream_reader import StreamReader
from rosbags.rosbag2 import StoragePlugin, Writer

from afforddex_core.perception.bags import TYPESTORE, BagError


@dataclass(frozen=True)
class Recovery:
    source: Path  # the .mcap file read
    out: Path  # the new bag folder
    messages: dict[str, int]  # topic -> messages recovered
    skipped: dict[str, str] = field(default_factory=dict)  # topic -> why its messages were left out
    cut_short: str = ""  # why reading stopped before the file's end record; empty when the file was whole

    @property
    def total(self) -> int:
        return sum(self.messages.values())


def mcap_file(bag: Path) -> Path:
    """The one .mcap file of a bag folder, or `bag` itself when it is an .mcap file."""
    if bag.is_file():
        return bag
    if not bag.is_dir():
        raise BagError(f"{bag} does not exist")
    files = sorted(bag.glob("*.mcap"))
    if len(files) != 1:
        raise BagError(f"{bag} holds {len(files)} .mcap files; name the one to recover")
    return files[0]


def recover_bag(bag: str | Path, out: str | Path) -> Recovery:
    """Copy the complete messages of `bag` (a folder or its .mcap) into the new bag folder `out`."""
    source, out = mcap_file(Path(bag)), Path(out)
    if out.exists():
        raise BagError(f"{out} exists; choose a new bag folder")
    if not out.parent.is_dir():
        raise BagError(f"there is no folder {out.parent} to write {out.name} in")
    schemas: dict[int, Schema] = {}
    channels: dict[int, Channel] = {}
    conns: dict[int, object] = {}
    counts: Counter[str] = Counter()
    skipped: dict[str, str] = {}
    cut_short = ""
    writer = Writer(out, version=9, storage_plugin=StoragePlugin.MCAP)
    writer.open()
    try:
        with source.open("rb") as stream:
            try:
                for record in StreamReader(stream).records:
                    if isinstance(record, Schema):
                        schemas[record.id] = record
                    elif isinstance(record, Channel):
                        channels[record.id] = record
                    elif isinstance(record, Message):
                        conn = _connection(writer, record.channel_id, channels, schemas, conns, skipped)
                        if conn is not None:
                            writer.write(conn, record.log_time, record.data)
                            counts[channels[record.channel_id].topic] += 1
            except EndOfFile:
                cut_short = "the file ends inside a record (the recording was cut off there)"
            except (McapError, ValueError, OSError) as exc:  # a spoilt record, or bytes that are not MCAP
                cut_short = f"{type(exc).__name__}: {exc}"
    finally:
        writer.close()
    if not channels and cut_short:
        shutil.rmtree(out)  # the empty bag made above: nothing of the source is in it
        raise BagError(f"{source} holds no readable MCAP records ({cut_short}); nothing to recover")
    return Recovery(source, out, dict(counts), skipped, cut_short)


def _connection(writer: Writer, channel_id: int, channels: dict[int, Channel], schemas: dict[int, Schema],
                conns: dict[int, object], skipped: dict[str, str]) -> object | None:
    """The new bag's connection for a channel, made at its first message; None when it cannot be written."""
    if channel_id in conns:
        return conns[channel_id]
    channel = channels.get(channel_id)
    if channel is None:  # a message before its channel: not a file rosbag2 writes
        skipped[f"channel {channel_id}"] = "its channel record was not found before its messages"
        conns[channel_id] = None
        return None
    schema = schemas.get(channel.schema_id)
    msgtype = schema.name if schema is not None else "?"
    if msgtype not in TYPESTORE.types:
        skipped[channel.topic] = f"type {msgtype} is not in the Jazzy typestore"
        conns[channel_id] = None
        return None
    conns[channel_id] = writer.add_connection(channel.topic, msgtype, typestore=TYPESTORE)
    return conns[channel_id]
