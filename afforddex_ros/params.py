"""Declare ROS parameters with full descriptors (type, description, range)."""

from __future__ import annotations

import difflib
from collections.abc import Sequence
from typing import Any

import numpy as np
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor, ParameterType
from rclpy.node import Node

from afforddex_core.geometry.rotations import xyz_rpy_to_matrix

_TYPES = {
    bool: ParameterType.PARAMETER_BOOL,
    int: ParameterType.PARAMETER_INTEGER,
    float: ParameterType.PARAMETER_DOUBLE,
    str: ParameterType.PARAMETER_STRING,
}
_ARRAY_TYPES = {
    bool: ParameterType.PARAMETER_BOOL_ARRAY,
    int: ParameterType.PARAMETER_INTEGER_ARRAY,
    float: ParameterType.PARAMETER_DOUBLE_ARRAY,
    str: ParameterType.PARAMETER_STRING_ARRAY,
}


def _type_of(default: Any, element: type | None) -> int:
    if isinstance(default, (list, tuple)):
        kind = element or (type(default[0]) if default else float)
        return _ARRAY_TYPES[kind]
    return _TYPES[type(default)]


def _plain(value: Any) -> Any:
    """numpy scalars (and lists of them) as the Python types ROS parameters take."""
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value.item() if hasattr(value, "item") and not isinstance(value, (str, bytes)) else value


def declare(
    node: Node,
    name: str,
    default: Any,
    description: str,
    *,
    low: float | int | None = None,
    high: float | int | None = None,
    read_only: bool = True,
    element: type | None = None,
) -> Any:
    """Declare `name` with a typed descriptor and an optional [low, high] range; return its value.

    Read-only by default: the nodes read their parameters once at start, so a
    later change would silently do nothing; read-only makes ROS refuse it.
    """
    default = _plain(default)
    ptype = _type_of(default, element)
    desc = ParameterDescriptor(name=name, type=ptype, description=description, read_only=read_only)
    if low is not None and high is not None:
        if ptype == ParameterType.PARAMETER_INTEGER:
            desc.integer_range = [IntegerRange(from_value=int(low), to_value=int(high), step=0)]
        elif ptype == ParameterType.PARAMETER_DOUBLE:
            desc.floating_point_range = [FloatingPointRange(from_value=float(low), to_value=float(high), step=0.0)]
    value = list(default) if isinstance(default, tuple) else default
    return node.declare_parameter(name, value, desc).value


def float_list(values: Sequence[float]) -> list[float]:
    return [float(v) for v in values]


def declare_pose(node: Node, name: str, default: Sequence[float], description: str) -> np.ndarray:
    """Declare an x y z roll pitch yaw (m, rad) parameter; return it as a (4, 4) transform."""
    values = declare(node, name, list(default), description)
    if len(values) != 6:
        raise ValueError(f"{name} needs 6 values (x y z roll pitch yaw), got {len(values)}")
    return xyz_rpy_to_matrix(values)


# The keys of params/robot.yaml: the launch routes give that file to every node that reads any of them, so a
# node that reads some of them is handed the others too, and is not told of it.
SHARED_ROBOT_PARAMETERS = frozenset({"base_pose", "table_top_z", "approach_distance"})


def unknown_parameters(node: Node, shared: frozenset[str] = SHARED_ROBOT_PARAMETERS) -> list[str]:
    """Names given to the node (command line, parameter files) that it never declared: typos, or another
    node's parameters. ROS ignores them silently; the node should say so."""
    given = getattr(node, "_parameter_overrides", {})  # rclpy keeps the overrides here (no public getter)
    return sorted(name for name in given if name not in shared and not node.has_parameter(name))


def warn_unknown_parameters(node: Node) -> list[str]:
    """Log one warning per parameter given but not declared, with the nearest declared name; return them."""
    unknown = unknown_parameters(node)
    declared = node.list_parameters([], 0).names
    for name in unknown:
        close = difflib.get_close_matches(name, declared, n=1, cutoff=0.7)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        node.get_logger().warning(f"parameter {name!r} was given, but {node.get_name()} has no such parameter: it is "
                                  f"ignored{hint}")
    return unknown
