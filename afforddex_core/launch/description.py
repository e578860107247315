"""Launch descriptions: which nodes to start, each as its own process.

A launch file is YAML:

    nodes:
      - name: mock_gen3_driver          # ROS node name (also the output prefix)
        executable: mock_gen3_driver    # a console script of an installed package
        namespace: ""                   # optional
        parameters: [../params/mock_hardware.yaml, {rate_hz: 200.0}]
        remappings: {/joint_states: /arm/joint_states}
        respawn: false                  # restart it when it dies
        respawn_delay_s: 1.0
        max_respawns: 5                 # 0 = no limit
        exit_ends_launch: false         # when it exits, stop the launch with its status
        env: {SOME_VAR: value}
        when: {hardware: mock}          # start only when the launch argument has this value (or one of a list)
    arguments: {hardware: mock}         # launch arguments and their defaults (`name:=value` overrides)

Relative parameter files are relative to the launch file's folder.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

_NODE_KEYS = {
    "name", "executable", "namespace", "parameters", "remappings", "respawn",
    "respawn_delay_s", "max_respawns", "exit_ends_launch", "env", "args", "when",
}


class LaunchFileError(ValueError):
    """The launch description is malformed; the message names the node and field."""


@dataclass(frozen=True)
class NodeSpec:
    name: str
    executable: str
    namespace: str = ""
    parameter_files: tuple[Path, ...] = ()
    inline_parameters: dict[str, Any] = field(default_factory=dict)
    remappings: tuple[tuple[str, str], ...] = ()
    respawn: bool = False
    respawn_delay_s: float = 1.0
    max_respawns: int = 5
    exit_ends_launch: bool = False
    env: dict[str, str] = field(default_factory=dict)
    args: tuple[str, ...] = ()
    warnings: tuple[str, ...] = ()  # what the launcher says before it starts the node (a parameter file without its section)


@dataclass(frozen=True)
class LaunchDescription:
    nodes: tuple[NodeSpec, ...]
    source: Path | None = None


def _selected(raw: dict, arguments: dict[str, str], where: str) -> bool:
    when = raw.get("when", {}) or {}
    if not isinstance(when, dict):
        raise LaunchFileError(f"{where}: 'when' must map launch arguments to values")
    for key, wanted in when.items():
        if key not in arguments:
            raise LaunchFileError(f"{where}: 'when' names {key!r}, which is not among the arguments {sorted(arguments)}")
        allowed = [str(w) for w in wanted] if isinstance(wanted, list) else [str(wanted)]
        if arguments[key] not in allowed:
            return False
    return True


def _node(raw: Any, index: int, base: Path) -> NodeSpec:
    where = f"nodes[{index}]"
    if not isinstance(raw, dict):
        raise LaunchFileError(f"{where} must be a mapping, got {type(raw).__name__}")
    extra = set(raw) - _NODE_KEYS
    if extra:
        raise LaunchFileError(f"{where}: unknown keys {sorted(extra)}; allowed: {sorted(_NODE_KEYS)}")
    for key in ("name", "executable"):
        if not isinstance(raw.get(key), str) or not raw[key]:
            raise LaunchFileError(f"{where}: '{key}' must be a non-empty string")
    where = f"node '{raw['name']}'"
    params = raw.get("parameters", [])
    params = [params] if isinstance(params, (str, dict)) else params
    if not isinstance(params, list):
        raise LaunchFileError(f"{where}: 'parameters' must be a file, a mapping or a list of them")
    files: list[Path] = []
    warnings: list[str] = []
    inline: dict[str, Any] = {}
    for p in params:
        if isinstance(p, str):
            path = (base / p).resolve() if not Path(p).is_absolute() else Path(p)
            if not path.is_file():
                raise LaunchFileError(f"{where}: parameter file {path} does not exist")
            unused = check_parameter_file(path, raw["name"], str(raw.get("namespace", "") or ""), where)
            warnings += [unused] if unused else []
            files.append(path)
        elif isinstance(p, dict):
            inline.update(p)
        else:
            raise LaunchFileError(f"{where}: parameter entry {p!r} is neither a file nor a mapping")
    remaps = raw.get("remappings", {}) or {}
    if not isinstance(remaps, dict) or not all(isinstance(k, str) and isinstance(v, str) for k, v in remaps.items()):
        raise LaunchFileError(f"{where}: 'remappings' must map topic names to topic names")
    env = raw.get("env", {}) or {}
    if not isinstance(env, dict):
        raise LaunchFileError(f"{where}: 'env' must be a mapping")
    args = raw.get("args", []) or []
    if not isinstance(args, list):
        raise LaunchFileError(f"{where}: 'args' must be a list")
    delay = raw.get("respawn_delay_s", 1.0)
    max_respawns = raw.get("max_respawns", 5)
    if not isinstance(delay, (int, float)) or delay < 0:
        raise LaunchFileError(f"{where}: 'respawn_delay_s' must be a number >= 0")
    if not isinstance(max_respawns, int) or max_respawns < 0:
        raise LaunchFileError(f"{where}: 'max_respawns' must be an integer >= 0")
    return NodeSpec(
        name=raw["name"],
        executable=raw["executable"],
        namespace=str(raw.get("namespace", "") or ""),
        parameter_files=tuple(files),
        inline_parameters=inline,
        remappings=tuple(remaps.items()),
        respawn=bool(raw.get("respawn", False)),
        respawn_delay_s=float(delay),
        max_respawns=max_respawns,
        exit_ends_launch=bool(raw.get("exit_ends_launch", False)),
        env={str(k): str(v) for k, v in env.items()},
        args=tuple(str(a) for a in args),
        warnings=tuple(warnings),
    )


def parse_launch(data: Any, base: Path, overrides: dict[str, str] | None = None) -> LaunchDescription:
    if not isinstance(data, dict) or not isinstance(data.get("nodes"), list) or not data["nodes"]:
        raise LaunchFileError("a launch file needs a non-empty 'nodes' list")
    defaults = data.get("arguments", {}) or {}
    if not isinstance(defaults, dict):
        raise LaunchFileError("'arguments' must map argument names to default values")
    arguments = {str(k): str(v) for k, v in defaults.items()}
    unknown = sorted(set(overrides or {}) - set(arguments))
    if unknown:
        raise LaunchFileError(f"unknown launch arguments {unknown}; this file takes {sorted(arguments)}")
    arguments.update(overrides or {})
    nodes = tuple(_node(raw, i, base) for i, raw in enumerate(data["nodes"])
                  if _selected(raw if isinstance(raw, dict) else {}, arguments, f"nodes[{i}]"))
    if not nodes:
        raise LaunchFileError(f"no node is selected by the arguments {arguments}")
    names = [n.namespace + "/" + n.name for n in nodes]
    dupes = sorted({n for n in names if names.count(n) > 1})
    if dupes:
        raise LaunchFileError(f"node names must be unique, repeated: {dupes}")
    return LaunchDescription(nodes=nodes)


def check_parameter_file(path: Path, name: str, namespace: str, where: str) -> str:
    """Refuse a parameter file rcl could not read (the node would stop at start on its parse error); return a
    warning when it has no section for the node (`/**`, the node's name or full name, or a pattern with `*`): ROS
    then starts the node without the file's values and says nothing, the mark of a mistyped section name. (A file
    shared by several nodes may lack some of them on purpose, so this is a warning, not an error.)"""
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        raise LaunchFileError(f"{where}: parameter file {path} is not valid YAML: {exc}") from exc
    if not isinstance(data, dict) or not data:
        raise LaunchFileError(f"{where}: parameter file {path} must map node names to sections (NODE: {{ros__parameters: "
                              "{...}}, or /** for every node)")
    sections = _node_sections(data, "", path, where)
    full = f"/{namespace.strip('/')}/{name}" if namespace.strip("/") else f"/{name}"
    if any("*" in section or section.strip("/") in (name, full.strip("/")) for section in sections):
        return ""
    return (f"parameter file {path} has no section for this node, so none of its values reach it (its sections: "
            f"{sorted(sections)}; this node's is {name!r}, or /** for every node)")


def _node_sections(data: dict, prefix: str, path: Path, where: str) -> list[str]:
    """The node names of a parameter file's sections: keys over a ros__parameters mapping, nested keys (namespaces,
    as rcl reads them) joined with '/'."""
    names = []
    for key, body in data.items():
        name = f"{prefix}/{str(key).strip('/')}" if prefix else str(key)
        if isinstance(body, dict) and "ros__parameters" in body:
            names.append(name)
        elif isinstance(body, dict) and body and all(isinstance(v, dict) for v in body.values()):
            names += _node_sections(body, name, path, where)
        else:
            raise LaunchFileError(f"{where}: parameter file {path}: section {name!r} needs a ros__parameters mapping "
                                  "under it")
    return names


def load_launch_file(path: str | Path, overrides: dict[str, str] | None = None) -> LaunchDescription:
    path = Path(path)
    if not path.is_file():
        raise LaunchFileError(f"launch file {path} does not exist")
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        raise LaunchFileError(f"launch file {path} is not valid YAML: {exc}") from exc
    desc = parse_launch(data, path.parent.resolve(), overrides)
    return LaunchDescription(nodes=desc.nodes, source=path.resolve())
