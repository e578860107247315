"""Fixed-size point samples on a hand's link shapes, in link frames, with normals."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch
import trimesh

from afforddex_core.hand.link_geometry import LinkShape
from afforddex_core.hand.primitive_sdf import primitive_sdf


@dataclass(frozen=True)
class LinkPoints:
    link_index: np.ndarray  # (P,) index into the model's link list
    points: np.ndarray  # (P, 3) in the link frame
    normals: np.ndarray  # (P, 3) unit, outward, in the link frame


def _inside_other_shapes(points: np.ndarray, shapes: list[LinkShape], own: int, margin: float = 1e-4) -> np.ndarray:
    """Which points (link frame) lie inside another shape of the same link (hidden surface)."""
    hidden = np.zeros(len(points), dtype=bool)
    for i, s in enumerate(shapes):
        if i == own:
            continue
        inv = np.linalg.inv(s.pose)
        local = points @ inv[:3, :3].T + inv[:3, 3]
        d = primitive_sdf(s.kind, torch.from_numpy(local), torch.tensor(s.size, dtype=torch.float64)).numpy()
        hidden |= d < -margin
    return hidden


def _onto_round_surface(s: LinkShape, pts: np.ndarray, nrm: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Move points sampled on a tessellated capsule/cylinder/sphere onto the exact surface."""
    inv = np.linalg.inv(s.pose)
    local = pts @ inv[:3, :3].T + inv[:3, 3]
    r = s.size[0]
    half = s.size[1] if len(s.size) > 1 else 0.0
    axis_pt = np.zeros_like(local)
    if s.kind == "capsule":
        axis_pt[:, 2] = np.clip(local[:, 2], -half, half)
    elif s.kind == "cylinder":
        axis_pt[:, 2] = local[:, 2]
        on_cap = np.abs(np.abs(local[:, 2]) - half) < 1e-9
    radial = local - axis_pt
    length = np.linalg.norm(radial, axis=1, keepdims=True)
    unit = radial / np.maximum(length, 1e-12)
    new_local, new_n = axis_pt + unit * r, unit
    if s.kind == "cylinder":  # cap points keep their place and axial normal
        new_local[on_cap] = local[on_cap]
        new_n[on_cap] = np.sign(local[on_cap, 2:3]) * np.array([0.0, 0.0, 1.0])
    return new_local @ s.pose[:3, :3].T + s.pose[:3, 3], new_n @ s.pose[:3, :3].T


def sample_link_surfaces(shapes: list[LinkShape], link_names: list[str], count: int, seed: int = 0,
                         keep=None) -> LinkPoints:
    """`count` points spread by area over the visible surface of all shapes.

    `keep(link, points, normals) -> bool mask` optionally filters candidates
    (used for contact candidates on the pad side).
    """
    rng = np.random.default_rng(seed)
    by_link: dict[str, list[int]] = {}
    for i, s in enumerate(shapes):
        by_link.setdefault(s.link, []).append(i)
    pool_pts, pool_nrm, pool_link = [], [], []
    for i, s in enumerate(shapes):
        mesh: trimesh.Trimesh = s.trimesh()
        n = max(8, int(np.ceil(mesh.area * 4e5)))  # ~40 candidates per cm^2
        pts, faces = trimesh.sample.sample_surface(mesh, n, seed=int(rng.integers(2**31)))
        nrm = mesh.face_normals[faces]
        if s.mesh is None and s.kind != "box":
            pts, nrm = _onto_round_surface(s, pts, nrm)
        siblings = [shapes[j] for j in by_link[s.link]]
        visible = ~_inside_other_shapes(pts, siblings, by_link[s.link].index(i))
        if keep is not None:
            visible &= keep(s.link, pts, nrm)
        pool_pts.append(pts[visible])
        pool_nrm.append(nrm[visible])
        pool_link.append(np.full(int(visible.sum()), link_names.index(s.link)))
    pts, nrm, link = np.concatenate(pool_pts), np.concatenate(pool_nrm), np.concatenate(pool_link)
    if len(pts) < count:
        raise ValueError(f"only {len(pts)} surface candidates for {count} points; the shapes are too small")
    chosen = _farthest_points_per_link(pts, link, count, rng)
    return LinkPoints(link[chosen], pts[chosen], nrm[chosen] / np.linalg.norm(nrm[chosen], axis=1, keepdims=True))


def _farthest_points_per_link(pts: np.ndarray, link: np.ndarray, count: int, rng: np.random.Generator) -> np.ndarray:
    """Pick `count` indices, per link in proportion to its candidates, spread by farthest-point sampling."""
    links, sizes = np.unique(link, return_counts=True)
    quota = np.floor(sizes / sizes.sum() * count).astype(int)
    quota[np.argsort(-(sizes / sizes.sum() * count - quota))[: count - quota.sum()]] += 1
    out = []
    for lk, q in zip(links, quota, strict=True):
        idx = np.flatnonzero(link == lk)
        if q <= 0:
            continue
        chosen = [int(rng.integers(len(idx)))]
        dist = np.linalg.norm(pts[idx] - pts[idx[chosen[0]]], axis=1)
        for _ in range(q - 1):
            nxt = int(np.argmax(dist))
            chosen.append(nxt)
            dist = np.minimum(dist, np.linalg.norm(pts[idx] - pts[idx[nxt]], axis=1))
        out.append(idx[chosen])
    return np.concatenate(out)
