"""Forward kinematics of a RobotDescription in numpy: one configuration (nodes and tools) or many at once (the
arm planner's collision checks along a path)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from afforddex_core.geometry.rotations import axis_angle_to_matrix, transform
from afforddex_core.robots.description import RobotDescription


def link_poses(desc: RobotDescription, q: Sequence[float] | Mapping[str, float],
               base: np.ndarray | None = None) -> dict[str, np.ndarray]:
    """World transform (4x4) of every link for joint values q (in actuated-joint order, or by name)."""
    actuated = desc.actuated_joints
    if isinstance(q, Mapping):
        missing = [j.name for j in actuated if j.name not in q]
        if missing:
            raise KeyError(f"{desc.name}: joint values missing for {missing}")
        values = {j.name: float(q[j.name]) for j in actuated}
    else:
        arr = np.asarray(q, dtype=float)
        if arr.shape != (len(actuated),) or not np.all(np.isfinite(arr)):
            raise ValueError(f"{desc.name}: need {len(actuated)} finite joint values, got shape {arr.shape}")
        values = {j.name: float(v) for j, v in zip(actuated, arr, strict=True)}
    poses = {desc.root: np.eye(4) if base is None else np.asarray(base, dtype=float)}

    def visit(link: str) -> None:
        for j in desc.children(link):
            t = poses[link] @ j.origin.matrix
            if j.actuated:
                t = t @ transform(axis_angle_to_matrix(np.asarray(j.axis) * values[j.name]), (0.0, 0.0, 0.0))
            poses[j.child] = t
            visit(j.child)

    visit(desc.root)
    return poses


def link_poses_batch(desc: RobotDescription, q: np.ndarray, base: np.ndarray | None = None) -> dict[str, np.ndarray]:
    """World transforms (K, 4, 4) of every link for K configurations q (K, actuated joints), as link_poses."""
    actuated = desc.actuated_joints
    q = np.asarray(q, dtype=float)
    if q.ndim != 2 or q.shape[1] != len(actuated) or not np.all(np.isfinite(q)):
        raise ValueError(f"{desc.name}: need (K, {len(actuated)}) finite joint values, got shape {q.shape}")
    column = {j.name: i for i, j in enumerate(actuated)}
    root = np.eye(4) if base is None else np.asarray(base, dtype=float)
    poses = {desc.root: np.broadcast_to(root, (len(q), 4, 4))}

    def visit(link: str) -> None:
        for j in desc.children(link):
            t = poses[link] @ j.origin.matrix
            if j.actuated:
                t = t @ _axis_rotations(np.asarray(j.axis, dtype=float), q[:, column[j.name]])
            poses[j.child] = t
            visit(j.child)

    visit(desc.root)
    return poses


def _axis_rotations(axis: np.ndarray, angles: np.ndarray) -> np.ndarray:
    """(K, 4, 4) rotations by `angles` (K,) about `axis` times its length (as axis_angle_to_matrix of axis * angle)."""
    length = float(np.linalg.norm(axis))
    k = axis / length
    kx = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    theta = angles * length
    out = np.broadcast_to(np.eye(4), (len(angles), 4, 4)).copy()
    out[:, :3, :3] += np.sin(theta)[:, None, None] * kx + (1.0 - np.cos(theta))[:, None, None] * (kx @ kx)
    return out


def site_position(desc: RobotDescription, poses: dict[str, np.ndarray], site: str) -> np.ndarray:
    s = next((s for s in desc.sites if s.name == site), None)
    if s is None:
        raise KeyError(f"{desc.name} has no site '{site}'")
    return poses[s.link][:3, :3] @ np.asarray(s.pos) + poses[s.link][:3, 3]
