"""Message classes from type names ('sensor_msgs/msg/Image')."""

from __future__ import annotations

import importlib


def message_class(msgtype: str):
    parts = msgtype.split("/")
    if len(parts) != 3 or parts[1] != "msg":
        raise ValueError(f"not a message type name: '{msgtype}'")
    try:
        return getattr(importlib.import_module(f"{parts[0]}.msg"), parts[2])
    except (ImportError, AttributeError) as exc:
        raise ValueError(f"message type {msgtype} is not installed: {exc}") from exc
