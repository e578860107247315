"""The batched, differentiable hand model (torch + pytorch-kinematics).

A hand pose is (root rotation, root translation, joint angles) of the config's
root link in the world frame. Rotations enter as the 6D representation
(`rot6d`, the first two columns of R; see geometry/torch_rotations.py) or as
3x3 matrices. Everything returned is a torch tensor that carries gradients
back to all three.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytorch_kinematics as pk
import pytorch_kinematics.mjcf as pk_mjcf
import torch
import trimesh

from afforddex_core.geometry.torch_rotations import rot6d_to_matrix
from afforddex_core.hand.active_backward import NearPenetration, SphereOverlap, pair_signed_distance
from afforddex_core.hand.config import HandConfig, HandConfigError, load_hand_config
from afforddex_core.hand.link_geometry import LinkShape, from_description, from_mjcf_file, from_urdf_file
from afforddex_core.hand.link_points import LinkPoints, move_points
from afforddex_core.hand.primitive_sdf import primitive_sdf
from afforddex_core.hand.self_collision import inscribed_spheres, sphere_pair_mask
from afforddex_core.hand.surface import sample_link_surfaces
from afforddex_core.robots.description import bounding_radius
from afforddex_core.robots.mjcf import to_mjcf
from afforddex_core.robots.registry import get_robot

# pytorch-kinematics 0.10 keys its MJCF joint map by numpy ints that MuJoCo 4 no longer returns.
pk_mjcf.JOINT_TYPE_MAP = {int(k): v for k, v in pk_mjcf.JOINT_TYPE_MAP.items()}


@dataclass
class HandPose:
    """Forward kinematics of a batch: world transforms of the root and of every link."""

    root: torch.Tensor  # (B, 4, 4)
    links: torch.Tensor  # (B, L, 4, 4), in HandModel.link_names order
    joints: torch.Tensor  # (B, J), in the config's joint order

    @property
    def batch(self) -> int:
        return self.root.shape[0]


def _chain_and_shapes(cfg: HandConfig) -> tuple[pk.Chain, list[LinkShape], set[tuple[str, str]]]:
    kind, value = next(iter(cfg.model.items()))
    if kind == "builtin":
        desc = get_robot(value)
        chain = pk.build_chain_from_mjcf(to_mjcf(desc, actuators=False))
        touching = {tuple(sorted((j.parent, j.child))) for j in desc.joints} | set(desc.collision_exclusions)
        return chain, from_description(desc), touching
    path = Path(value)
    if kind == "urdf":
        chain = pk.build_chain_from_urdf(path.read_bytes())
        return chain, from_urdf_file(path), set()
    assets = {str(p.relative_to(path.parent)): p.read_bytes() for p in path.parent.rglob("*")
              if p.is_file() and p.suffix.lower() in (".stl", ".obj", ".msh", ".png")}
    chain = pk.build_chain_from_mjcf(path.read_text(), assets=assets)
    return chain, from_mjcf_file(path), set()


def _adjacent_pairs(chain: pk.Chain) -> set[tuple[str, str]]:
    pairs: set[tuple[str, str]] = set()

    def walk(frame, parent_link):
        name = frame.link.name
        if parent_link is not None:
            pairs.add(tuple(sorted((parent_link, name))))
        for child in frame.children:
            walk(child, name)

    walk(chain._root, None)
    return pairs


def _rigid_inverse(m: torch.Tensor) -> torch.Tensor:
    """Inverse of rigid transforms (..., 4, 4): [R^T, -R^T t]."""
    out = m.clone()
    rt = m[..., :3, :3].transpose(-1, -2)
    out[..., :3, :3] = rt
    out[..., :3, 3] = -(rt @ m[..., :3, 3:]).squeeze(-1)
    return out


@dataclass
class ShapeCandidates:
    """Per point, the hand shapes its distance is taken to (HandModel.nearest_shapes)."""

    shapes: torch.Tensor  # (B, N, k) shape indices
    kind: torch.Tensor  # (B, N, k) index into HandModel.shape_kinds
    size: torch.Tensor  # (B, N, k, 3) the shape's size, zero padded


class HandModel:
    def __init__(self, config: HandConfig | str | Path, device: str | torch.device = "cpu",
                 dtype: torch.dtype = torch.float32, seed: int = 0) -> None:
        cfg = config if isinstance(config, HandConfig) else load_hand_config(config)
        if dtype not in (torch.float32, torch.float64):
            raise TypeError(f"HandModel dtype must be float32 or float64, got {dtype}")
        self.config, self.device, self.dtype = cfg, torch.device(device), dtype
        chain, shapes, touching = _chain_and_shapes(cfg)
        self.chain = chain.to(dtype=dtype, device=self.device)
        chain_joints = self.chain.get_joint_parameter_names()
        if sorted(chain_joints) != sorted(cfg.joints):
            raise HandConfigError(f"hand {cfg.name}: config joints {list(cfg.joints)} differ from the model's "
                                  f"{chain_joints}")
        self._to_chain = torch.tensor([cfg.joints.index(j) for j in chain_joints], device=self.device)
        frames = set(self.chain.get_frame_names(exclude_fixed=False))
        needed = {s.link for s in shapes} | {t.link for t in cfg.fingertips.values()} | {cfg.root_link}
        needed |= set(cfg.contact_links)
        missing = sorted(needed - frames)
        if missing:
            raise HandConfigError(f"hand {cfg.name}: links {missing} are not in the model")
        self.link_names = sorted(needed, key=lambda n: (n != cfg.root_link, n))
        self._link_frames = torch.as_tensor(self.chain.get_frame_indices(*self.link_names), device=self.device)
        self.shapes = shapes
        self.lower, self.upper = self._limits()
        self._build_samples(seed)
        self._build_spheres(touching | _adjacent_pairs(self.chain))
        self._build_sdf_tables()
        # what the grasp optimisation reads each step, gathered at once: contacts, fingertips, sphere centres
        self._body_link = torch.cat([self.contact_link, self.tip_link, self.sphere_link])
        self._body_local = torch.cat([self.contact_local, self.tip_local, self.sphere_local])
        self._root_inverse = self._fixed_root_inverse()
        self._bottom_row = torch.tensor([[[0.0, 0.0, 0.0, 1.0]]], dtype=dtype, device=self.device)

    # ----- construction -----
    def _limits(self) -> tuple[torch.Tensor, torch.Tensor]:
        lo, hi = self.chain.get_joint_limits()
        names = self.chain.get_joint_parameter_names()
        order = [names.index(j) for j in self.config.joints]
        return (torch.tensor(lo, dtype=self.dtype, device=self.device)[order],
                torch.tensor(hi, dtype=self.dtype, device=self.device)[order])

    def _fixed_root_inverse(self) -> torch.Tensor | None:
        """The inverse of the root link's chain frame when no joint moves it (then one product per pose
        less), else None."""
        q = torch.stack([(self.lower + self.upper) / 2, self.lower + 0.3 * (self.upper - self.lower)])
        frames = self.chain.forward_kinematics_tensor(q[:, self._to_chain]).index_select(0, self._link_frames[:1])
        if not torch.allclose(frames[0, 0], frames[0, 1], atol=1e-9):
            return None
        return _rigid_inverse(frames[0, 0])

    def _tensor(self, a) -> torch.Tensor:
        return torch.as_tensor(np.asarray(a), dtype=self.dtype, device=self.device)

    def _build_samples(self, seed: int) -> None:
        cfg = self.config
        surf = sample_link_surfaces(self.shapes, self.link_names, cfg.surface_points, seed)
        self.surface_link = torch.as_tensor(surf.link_index, device=self.device)
        self.surface_local, self.surface_normal_local = self._tensor(surf.points), self._tensor(surf.normals)
        if cfg.contact_links:
            cos = np.cos(np.radians(cfg.contact_max_angle_deg))

            def pad_side(link, pts, nrm):
                d = cfg.contact_links.get(link)
                return np.zeros(len(pts), bool) if d is None else nrm @ (np.asarray(d) / np.linalg.norm(d)) >= cos

            contact = sample_link_surfaces([s for s in self.shapes if s.link in cfg.contact_links], self.link_names,
                                           cfg.contact_count, seed + 1, keep=pad_side)
            self.contact_link = torch.as_tensor(contact.link_index, device=self.device)
            self.contact_local, self.contact_normal_local = self._tensor(contact.points), self._tensor(contact.normals)
        else:
            self.contact_link = torch.zeros(0, dtype=torch.long, device=self.device)
            self.contact_local = self.contact_normal_local = self._tensor(np.zeros((0, 3)))
        tips = list(cfg.fingertips.values())
        self.tip_link = torch.tensor([self.link_names.index(t.link) for t in tips], device=self.device)
        self.tip_local = self._tensor([t.offset for t in tips])

    def _build_spheres(self, touching: set[tuple[str, str]]) -> None:
        cfg = self.config
        spheres = list(cfg.spheres)
        if cfg.spheres_from_collision is not None:
            spheres += inscribed_spheres(self.shapes, cfg.spheres_from_collision)
        excluded = {tuple(sorted(p)) for p in cfg.exclude_pairs}
        if cfg.exclude_adjacent:
            excluded |= touching | {(n, n) for n in self.link_names}
        unknown = sorted({s[0] for s in spheres} - set(self.link_names))
        if unknown:
            raise HandConfigError(f"hand {cfg.name}: self-penetration spheres on unknown links {unknown}")
        self.sphere_link = torch.tensor([self.link_names.index(s[0]) for s in spheres], dtype=torch.long,
                                        device=self.device)
        self.sphere_local = self._tensor([s[1:4] for s in spheres]).reshape(-1, 3)
        self.sphere_radius = self._tensor([s[4] for s in spheres])
        mask = sphere_pair_mask([s[0] for s in spheres], excluded)
        self.sphere_pairs = torch.as_tensor(np.argwhere(mask).T, device=self.device)  # (2, K)
        self._pair_reach = self.sphere_radius[self.sphere_pairs[0]] + self.sphere_radius[self.sphere_pairs[1]]

    def _build_sdf_tables(self) -> None:
        self.shape_link = torch.tensor([self.link_names.index(s.link) for s in self.shapes], device=self.device)
        self.shape_inv_pose = self._tensor(np.stack([np.linalg.inv(s.pose) for s in self.shapes]))
        self._shape_pose = torch.linalg.inv(self.shape_inv_pose)  # each shape in its link frame, read at every refresh
        self.shape_radius = self._tensor([bounding_radius(s.kind, s.size) for s in self.shapes])
        sizes = np.zeros((len(self.shapes), 3))
        for i, s in enumerate(self.shapes):
            sizes[i, : len(s.size)] = s.size
        kinds = np.array([s.kind for s in self.shapes])
        self.shape_kinds = tuple(str(k) for k in sorted(set(kinds)))  # str, not numpy str: torch.compile traces it
        self.shape_kind = torch.tensor([self.shape_kinds.index(k) for k in kinds], device=self.device)
        self.shape_size = self._tensor(sizes)
        self._shape_kind_tables = [(k, torch.as_tensor(kinds == k, device=self.device),
                                    self._tensor(sizes[:, : {"box": 3, "capsule": 2, "cylinder": 2, "sphere": 1}[k]]))
                                   for k in sorted(set(kinds))]

    # ----- properties -----
    @property
    def name(self) -> str:
        return self.config.name

    @property
    def joint_names(self) -> tuple[str, ...]:
        return self.config.joints

    @property
    def n_dofs(self) -> int:
        return len(self.config.joints)

    def named_pose(self, name: str, batch: int = 1) -> torch.Tensor:
        return self._tensor(self.config.pose(name)).expand(batch, -1).clone()

    # ----- validation -----
    def _check(self, x, name: str, tail: tuple[int, ...]) -> torch.Tensor:
        if not isinstance(x, torch.Tensor):
            raise TypeError(f"{name} must be a torch.Tensor, got {type(x).__name__}")
        if not x.is_floating_point():
            raise TypeError(f"{name} must be a floating-point tensor, got {x.dtype}")
        if x.dim() != len(tail) + 1 or tuple(x.shape[1:]) != tail:
            raise ValueError(f"{name} must have shape (B, {', '.join(map(str, tail))}), got {tuple(x.shape)}")
        if not torch.isfinite(x).all():
            raise ValueError(f"{name} contains NaN or inf")
        return x.to(dtype=self.dtype, device=self.device)

    # ----- kinematics -----
    def forward(self, rotation: torch.Tensor, translation: torch.Tensor, joints: torch.Tensor) -> HandPose:
        """FK for a batch. rotation: (B, 6) rot6d or (B, 3, 3); translation (B, 3); joints (B, J) in config order."""
        if isinstance(rotation, torch.Tensor) and rotation.dim() == 3:
            rot = self._check(rotation, "rotation", (3, 3))
        else:
            rot = rot6d_to_matrix(self._check(rotation, "rotation (rot6d)", (6,)))
        trans = self._check(translation, "translation", (3,))
        q = self._check(joints, f"joints of {self.name}", (self.n_dofs,))
        if not (rot.shape[0] == trans.shape[0] == q.shape[0]):
            raise ValueError(f"batch sizes differ: rotation {rot.shape[0]}, translation {trans.shape[0]}, "
                             f"joints {q.shape[0]}")
        return self.forward_unchecked(rot, trans, q)

    def forward_unchecked(self, rot: torch.Tensor, trans: torch.Tensor, q: torch.Tensor) -> HandPose:
        """forward() without its input checks, for inner loops whose inputs were checked once: rotation
        matrices (B, 3, 3), translations (B, 3), joints (B, J), all of the model's dtype and device."""
        b = q.shape[0]
        bottom = self._bottom_row.expand(b, 1, 4)
        root = torch.cat([torch.cat([rot, trans[:, :, None]], dim=-1), bottom], dim=1)
        # all frames at once (F, B, 4, 4), then ours: no per-frame Transform3d objects on the hot path
        frames = self.chain.forward_kinematics_tensor(q[:, self._to_chain]).index_select(0, self._link_frames)
        frames = frames.transpose(0, 1).expand(b, -1, 4, 4)  # (B, L, 4, 4); the root link comes first
        if self._root_inverse is not None:  # relative to the configured root link
            return HandPose(root=root, links=(root @ self._root_inverse)[:, None] @ frames, joints=q)
        links = _rigid_inverse(frames[:, :1]) @ frames
        return HandPose(root=root, links=root[:, None] @ links, joints=q)

    @staticmethod
    def _apply(transforms: torch.Tensor, link: torch.Tensor, local: torch.Tensor, rotate_only: bool = False):
        b, n_links = transforms.shape[:2]
        return move_points(transforms[:, :, :3, :].reshape(b, n_links, 12), link, local, rotate_only)

    def surface_points(self, pose: HandPose) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """(points (B, P, 3), normals (B, P, 3), link ids (P,)) on the hand surface, world frame."""
        return (self._apply(pose.links, self.surface_link, self.surface_local),
                self._apply(pose.links, self.surface_link, self.surface_normal_local, rotate_only=True),
                self.surface_link)

    def fingertips(self, pose: HandPose) -> torch.Tensor:
        """(B, F, 3) fingertip keypoints in the order of config.fingertips."""
        return self._apply(pose.links, self.tip_link, self.tip_local)

    def contact_candidates(self, pose: HandPose) -> tuple[torch.Tensor, torch.Tensor]:
        return (self._apply(pose.links, self.contact_link, self.contact_local),
                self._apply(pose.links, self.contact_link, self.contact_normal_local, rotate_only=True))

    def penetration_spheres(self, pose: HandPose) -> tuple[torch.Tensor, torch.Tensor]:
        return self._apply(pose.links, self.sphere_link, self.sphere_local), self.sphere_radius

    def depth_below(self, pose: HandPose, z: float) -> torch.Tensor:
        """(B,) how far the lowest collision sphere reaches below the plane at height z (0 when above it): the
        hand's depth under a table top."""
        centres, radius = self.penetration_spheres(pose)
        return torch.relu(z - (centres[..., 2] - radius)).amax(-1)

    def body_points(self, pose: HandPose) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """(contact candidates (B, K, 3), fingertips (B, F, 3), sphere centres (B, S, 3)) by one gather: what
        the grasp optimisation reads at every step."""
        b, n_links = pose.links.shape[:2]
        out = LinkPoints.apply(pose.links[:, :, :3, :].reshape(b, n_links, 12), self._body_link, self._body_local)
        k, f = self.contact_local.shape[0], self.tip_local.shape[0]
        return out[:, :k], out[:, k:k + f], out[:, k + f:]

    def self_penetration(self, pose: HandPose, centres: torch.Tensor | None = None) -> torch.Tensor:
        """(B,) sum over counted sphere pairs of their overlap depth (m); 0 = free. `centres`: the pose's
        sphere centres when already at hand (body_points)."""
        if centres is None:
            centres, _ = self.penetration_spheres(pose)
        return SphereOverlap.apply(centres, self._pair_reach, *self.sphere_pairs)

    def self_penetration_dense(self, centres: torch.Tensor) -> torch.Tensor:
        """self_penetration() of sphere centres (B, S, 3) by plain autograd over every pair: the same values,
        and a graph that torch.compile can trace (SphereOverlap's backward picks pairs by data)."""
        i, j = self.sphere_pairs
        diff = centres.index_select(1, i) - centres.index_select(1, j)
        return torch.relu(self._pair_reach - diff.norm(dim=-1)).sum(-1)

    def joint_limit_penalty(self, joints: torch.Tensor) -> torch.Tensor:
        """(B,) sum of how far (rad) each joint lies outside its limits."""
        return self.joint_limit_penalty_unchecked(self._check(joints, f"joints of {self.name}", (self.n_dofs,)))

    def joint_limit_penalty_unchecked(self, q: torch.Tensor) -> torch.Tensor:
        """joint_limit_penalty() without its input checks, for inner loops (a pose's own joints)."""
        return (torch.relu(q - self.upper) + torch.relu(self.lower - q)).sum(-1)

    # ----- distances to objects -----
    def signed_distance(self, pose: HandPose, points: torch.Tensor, exact_within: float = 0.02) -> torch.Tensor:
        """Signed distance (B, N) from object points to the hand's shapes; negative = inside the hand.

        points: (N, 3) shared by the batch or (B, N, 3). Exact (analytic, per primitive) wherever a
        point is within `exact_within` of a shape's bounding sphere; farther away the value is the
        distance to the nearest bounding sphere, a lower bound above `exact_within`. Penetration
        depth = relu(-result).amax(-1).
        """
        if not isinstance(points, torch.Tensor) or points.shape[-1] != 3 or points.dim() not in (2, 3):
            raise ValueError(f"object points must be a tensor of shape (N, 3) or (B, N, 3), got "
                             f"{getattr(points, 'shape', type(points))}")
        if not torch.isfinite(points).all():
            raise ValueError("object points contain NaN or inf")
        pts = points.to(device=self.device, dtype=self.dtype)
        pts = pts.expand(pose.batch, -1, -1) if pts.dim() == 2 else pts
        shape_world = pose.links[:, self.shape_link] @ self._shape_pose[None]  # (B, G, 4, 4)
        centres = shape_world[..., :3, 3]
        bound = torch.cdist(centres, pts) - self.shape_radius[None, :, None]  # (B, G, N)
        near = bound < exact_within
        b, g, n = near.nonzero(as_tuple=True)
        full = bound.clone()
        if b.numel():
            to_shape = torch.linalg.inv(shape_world)[b, g]  # (M, 4, 4)
            local = (to_shape[:, :3, :3] @ pts[b, n][..., None]).squeeze(-1) + to_shape[:, :3, 3]
            exact = torch.empty_like(local[:, 0])
            for kind, idx_mask, size in self._shape_kind_tables:
                sel = idx_mask[g]
                if sel.any():
                    sz = size[g[sel]]
                    args = sz if kind == "box" else sz.T
                    exact = exact.index_put((sel.nonzero(as_tuple=True)[0],), primitive_sdf(kind, local[sel], args))
            full = full.index_put((b, g, n), exact)
        return full.min(dim=1).values

    def nearest_shapes(self, pose: HandPose, points: torch.Tensor, k: int = 6) -> ShapeCandidates:
        """The k hand shapes whose bounding spheres lie nearest each point (B, N, 3), with their kinds and
        sizes gathered once (for signed_distance_near)."""
        with torch.no_grad():
            centres = (pose.links[:, self.shape_link] @ self._shape_pose[None])[..., :3, 3]
            bound = torch.cdist(points.to(self.dtype), centres) - self.shape_radius  # (B, N, G)
            shapes = bound.topk(min(k, bound.shape[-1]), dim=-1, largest=False).indices
            return ShapeCandidates(shapes, self.shape_kind[shapes], self.shape_size[shapes])

    def _shape_table(self, pose: HandPose) -> torch.Tensor:
        """World-to-shape transforms of every shape of every pose, flattened to rows (B G, 12)."""
        link = pose.links.index_select(1, self.shape_link)  # (B, G, 4, 4)
        rot_t = link[..., :3, :3].transpose(-1, -2)
        to_link = torch.cat([rot_t, -(rot_t @ link[..., :3, 3:])], dim=-1)  # (B, G, 3, 4)
        inv = self.shape_inv_pose[None]
        return torch.cat([inv[..., :3, :3] @ to_link[..., :3], inv[..., :3, :3] @ to_link[..., 3:]
                          + inv[..., :3, 3:]], dim=-1).reshape(-1, 12)

    def _candidate_rows(self, pose: HandPose, points: torch.Tensor, cand: ShapeCandidates) -> torch.Tensor:
        b, n, _ = cand.shapes.shape
        if points.shape != (b, n, 3) or pose.batch != b:
            raise ValueError(f"points must be (B={pose.batch}, N={n}, 3), got {tuple(points.shape)}")
        # rows of the flattened table: index_select copies whole rows and backpropagates cheaply
        return cand.shapes + torch.arange(b, device=self.device)[:, None, None] * len(self.shapes)

    def signed_distance_near(self, pose: HandPose, points: torch.Tensor, cand: ShapeCandidates) -> torch.Tensor:
        """Exact signed distance (B, N) of points (B, N, 3) to the hand, against only each point's candidate
        shapes (nearest_shapes, refreshed as the hand moves): the true value wherever a candidate is the
        nearest shape, an upper bound elsewhere."""
        rows = self._candidate_rows(pose, points, cand)
        b, n, k = rows.shape
        m = self._shape_table(pose).index_select(0, rows.reshape(-1)).view(b, n, k, 3, 4)
        return pair_signed_distance(m, points.to(self.dtype)[:, :, None], cand.kind, cand.size,
                                    self.shape_kinds).min(dim=-1).values

    def penetration_near(self, pose: HandPose, points: torch.Tensor, cand: ShapeCandidates,
                         dense: bool = False) -> torch.Tensor:
        """relu(-signed_distance_near): how deep (B, N) each point lies inside the hand, by the same values;
        its backward pass visits only the points inside (active_backward.NearPenetration). For optimisation.
        dense: plain autograd over every pair instead, a graph that torch.compile can trace."""
        if dense:
            return torch.relu(-self.signed_distance_near(pose, points, cand))
        rows = self._candidate_rows(pose, points, cand)
        return NearPenetration.apply(self._shape_table(pose), points.to(self.dtype), rows, cand.kind, cand.size,
                                     self.shape_kinds)

    def distance_to_sdf(self, pose: HandPose, sdf) -> torch.Tensor:
        """(B, P) signed distance of each hand surface point to the object of an SdfGrid (negative = inside it)."""
        points, _, _ = self.surface_points(pose)
        return sdf.query(points)

    # ----- export -----
    def mesh(self, pose: HandPose, index: int = 0) -> trimesh.Trimesh:
        """The posed hand of batch element `index` as one mesh (world frame), for rendering and collision."""
        if not 0 <= index < pose.batch:
            raise IndexError(f"index {index} outside the batch of {pose.batch}")
        links = pose.links[index].detach().cpu().double().numpy()
        parts = []
        for s in self.shapes:
            m = s.trimesh()
            m.apply_transform(links[self.link_names.index(s.link)])
            parts.append(m)
        return trimesh.util.concatenate(parts)
