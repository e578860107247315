"""Hand configs: what the rest of the system needs to know about a hand, as YAML.

    name: leap_right
    model: {builtin: leap_right}        # or {urdf: file.urdf} / {mjcf: file.xml}, relative to this file
    root_link: palm                     # the frame a grasp's pose places
    joints: [if_abd, ...]               # the joint order of every grasp of this hand
    fingertips: {index: {link: if_ds, offset: [0, -0.048, 0.015]}, ...}
    surface_points: 2048                # fixed size of the hand surface cloud
    contact: {links: {if_ds: [-1, 0, 0], ...}, max_angle_deg: 50, count: 256}  # link: pad side, link frame
    self_penetration:                   # either explicit spheres [link, x, y, z, radius] ...
      spheres: [[if_ds, 0, -0.03, 0.015, 0.009], ...]
      # ... or inscribed spheres of the collision boxes: from_collision: {min_radius: 0.004}
      exclude_adjacent: true            # skip parent-child pairs and the model's touching pairs
    poses: {open: [...], pregrasp: [...]}
    driver_offset: 3.14159              # optional: driver angle = model angle + offset
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

CONFIG_DIR = Path(__file__).with_name("configs")


class HandConfigError(ValueError):
    """A hand config is malformed; the message names the file and the field."""


@dataclass(frozen=True)
class Fingertip:
    link: str
    offset: tuple[float, float, float]


@dataclass(frozen=True)
class HandConfig:
    name: str
    model: dict[str, str]
    root_link: str
    joints: tuple[str, ...]
    fingertips: dict[str, Fingertip]
    surface_points: int = 2048
    contact_links: dict[str, tuple[float, float, float]] = field(default_factory=dict)  # link -> pad direction
    contact_max_angle_deg: float = 70.0
    contact_count: int = 256
    spheres: tuple[tuple[str, float, float, float, float], ...] = ()
    spheres_from_collision: float | None = None  # min radius, when spheres are derived from boxes
    exclude_adjacent: bool = True
    exclude_pairs: tuple[tuple[str, str], ...] = ()
    poses: dict[str, tuple[float, ...]] = field(default_factory=dict)
    driver_offset: float | None = None
    source: Path | None = None

    def pose(self, name: str) -> tuple[float, ...]:
        if name not in self.poses:
            raise KeyError(f"hand {self.name} has no pose '{name}'; it has {sorted(self.poses)}")
        return self.poses[name]


def _need(data: dict, key: str, where: str) -> Any:
    if key not in data:
        raise HandConfigError(f"{where}: missing '{key}'")
    return data[key]


def parse_hand_config(data: Any, base: Path, where: str = "hand config") -> HandConfig:
    if not isinstance(data, dict):
        raise HandConfigError(f"{where}: expected a mapping")
    model = dict(_need(data, "model", where))
    if len(model) != 1 or next(iter(model)) not in ("builtin", "urdf", "mjcf"):
        raise HandConfigError(f"{where}: 'model' must be one of {{builtin: NAME}}, {{urdf: FILE}}, {{mjcf: FILE}}")
    kind, value = next(iter(model.items()))
    if kind != "builtin":
        path = Path(value) if Path(value).is_absolute() else (base / value)
        if not path.is_file():
            raise HandConfigError(f"{where}: model file {path} does not exist")
        model = {kind: str(path.resolve())}
    joints = tuple(str(j) for j in _need(data, "joints", where))
    tips = {}
    for name, tip in dict(_need(data, "fingertips", where)).items():
        if not isinstance(tip, dict) or "link" not in tip:
            raise HandConfigError(f"{where}: fingertip '{name}' needs a link (and an offset)")
        offset = tuple(float(v) for v in tip.get("offset", (0.0, 0.0, 0.0)))
        if len(offset) != 3:
            raise HandConfigError(f"{where}: fingertip '{name}' offset must have 3 values")
        tips[str(name)] = Fingertip(str(tip["link"]), offset)
    contact = data.get("contact", {}) or {}
    spen = data.get("self_penetration", {}) or {}
    spheres = tuple((str(s[0]), *(float(v) for v in s[1:])) for s in spen.get("spheres", []))
    if any(len(s) != 5 for s in spheres):
        raise HandConfigError(f"{where}: each self-penetration sphere is [link, x, y, z, radius]")
    from_collision = spen.get("from_collision")
    poses = {str(k): tuple(float(x) for x in v) for k, v in (data.get("poses", {}) or {}).items()}
    for k, v in poses.items():
        if len(v) != len(joints):
            raise HandConfigError(f"{where}: pose '{k}' has {len(v)} values for {len(joints)} joints")
    count = int(data.get("surface_points", 2048))
    if count < 16:
        raise HandConfigError(f"{where}: surface_points must be at least 16")
    return HandConfig(
        name=str(_need(data, "name", where)), model=model, root_link=str(_need(data, "root_link", where)),
        joints=joints, fingertips=tips, surface_points=count,
        contact_links={str(k): tuple(float(x) for x in v) for k, v in (contact.get("links", {}) or {}).items()},
        contact_max_angle_deg=float(contact.get("max_angle_deg", 70.0)), contact_count=int(contact.get("count", 256)),
        spheres=spheres,
        spheres_from_collision=float(from_collision["min_radius"]) if isinstance(from_collision, dict) else None,
        exclude_adjacent=bool(spen.get("exclude_adjacent", True)),
        exclude_pairs=tuple(tuple(p) for p in spen.get("exclude", [])),
        poses=poses, driver_offset=data.get("driver_offset"),
    )


def load_hand_config(name_or_path: str | Path) -> HandConfig:
    """A built-in config by hand name ('leap', 'leap_right', 'shadow') or a YAML file."""
    builtin = {"leap": "leap_right", "leap_right": "leap_right", "shadow": "shadow"}
    path = CONFIG_DIR / f"{builtin[str(name_or_path)]}.yaml" if str(name_or_path) in builtin else Path(name_or_path)
    if not path.is_file():
        raise HandConfigError(f"unknown hand '{name_or_path}': not a built-in hand ({sorted(builtin)}) "
                              "and no such config file")
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        raise HandConfigError(f"{path}: not valid YAML: {exc}") from exc
    cfg = parse_hand_config(data, path.parent, str(path))
    return HandConfig(**{**cfg.__dict__, "source": path})
