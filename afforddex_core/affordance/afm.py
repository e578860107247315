"""Affordance Flow Matching (AFM), as in AffordDexGrasp section 3.2.

Scene features come from a PointNet++ (computed once per cloud). At each flow step the noisy affordance
and xyz are concatenated with them into affordance features (the Perceiver IO input and output arrays);
the latent array is learned latents plus a language token (sentence features) and a direction token,
all shifted by the time embedding; an MLP maps the decoder output to a per-point velocity. The flow
runs on x = 2a - 1 (affordance a in [0, 1]); sampling integrates 10 Euler steps by default, from noise
drawn at a temperature (its standard deviation) of 0.5: chosen on Open Set A's validation objects, where it
gave Point IoU 0.293 against 0.222 at 1.0 and 0.280 at 0 (the flow's mean path). With `mean_map` the map is
instead the one-step estimate from the noise at t = 0, x0 + v(x0, 0): at t = 0 the input holds nothing of the
map, so the trained velocity there is E[x1 | condition] - x0 and the estimate is the network's mean map, in one
network pass instead of `steps`.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, replace

import torch
from torch import nn

from afforddex_core.affordance.calibration import MapCalibration
from afforddex_core.affordance.category_mask import mask_category
from afforddex_core.affordance.fixtures import FixtureGate
from afforddex_core.affordance.subsets import SupportMasker, predict_on_subsets
from afforddex_core.geometry.normals import batch_outward_normals
from afforddex_core.nn.cloud_frame import cloud_origin
from afforddex_core.nn.embeddings import DirectionEmbedding, TimeEmbedding
from afforddex_core.nn.flow import euler_sample, interpolate, mean_estimate, sample_times, velocity_target
from afforddex_core.nn.perceiver import PerceiverIO
from afforddex_core.nn.pointnet2 import PointNet2Config, PointNet2Segmenter, mlp


@dataclass(frozen=True)
class AFMConfig:
    dim: int = 128
    latents: int = 8
    depth: int = 2
    heads: int = 4
    text_dim: int = 384
    steps: int = 10
    temperature: float = 0.5  # standard deviation of the starting noise when sampling
    # predict(): a larger cloud is seen as this many random subsets of the training cloud size (the
    # PointNet++ radii and neighbour counts hold at that density), each spread back to every point by its
    # nearest subset point, and averaged
    subset_points: int = 1024
    subsets: int = 4
    pointnet: PointNet2Config = field(default_factory=PointNet2Config)
    normals: bool = False  # the cloud's normals as PointNet++ point features
    mask_category: bool = False  # trained on sentences with the category named "the object" (category_mask)
    # trained on the points the known-fixture gate keeps (training/fixture_crop.py): predict reads only those
    crop_fixtures: bool = False
    # the known-fixture gate's flag (1 on a fixture point, fixtures/) as a point feature after the normals: cloud_normals
    # gives it with them, from the AFM's own gate when it has one (the planner's table), else the default shapes
    fixture_flags: bool = False
    # predict(): the averaged map's calibration (calibration.py), chosen by `afforddex tune-afm`; the defaults
    # leave it unchanged
    calibration_level: float = 0.5
    smoothing_neighbours: int = 0
    otsu_level: bool = False  # each map's own Otsu level becomes 0.5 (calibration_level only for a constant map)
    # sample(): the one-step mean map from the noise at t = 0 instead of `steps` Euler steps (module doc)
    mean_map: bool = False
    # training only (eval() turns it off): dropout on the scene features each flow step reads and in the Perceiver's
    # blocks (perceiver.py), a regulariser against fitting the training categories' shapes; 0 = the paper's network
    dropout: float = 0.0

    @property
    def calibration(self) -> MapCalibration:
        return MapCalibration(self.calibration_level, self.smoothing_neighbours, self.otsu_level)

    def to_dict(self) -> dict:
        return asdict(self)


class AffordanceFlow(nn.Module):
    def __init__(self, cfg: AFMConfig = AFMConfig()) -> None:
        super().__init__()
        self.cfg = cfg
        channels = self.point_channels
        self.scene = PointNet2Segmenter(replace(cfg.pointnet, in_features=channels) if channels else cfg.pointnet)
        c = self.scene.out_features
        self.scene_dropout = nn.Dropout(cfg.dropout)
        self.affordance_in = mlp([c + 1 + 3, cfg.dim, cfg.dim])
        self.latents = nn.Parameter(torch.randn(cfg.latents, cfg.dim) * 0.02)
        self.text = nn.Sequential(nn.Linear(cfg.text_dim, cfg.dim), nn.GELU(), nn.Linear(cfg.dim, cfg.dim))
        self.direction = DirectionEmbedding(cfg.dim)
        self.time = TimeEmbedding(cfg.dim)
        self.perceiver = PerceiverIO(cfg.dim, cfg.dim, cfg.dim, cfg.depth, cfg.heads, cfg.dropout)
        self.head = nn.Sequential(nn.Linear(cfg.dim, cfg.dim), nn.GELU(), nn.Linear(cfg.dim, 1))
        # predict() zeroes the map where this sees support (support.py's segmenter or fixtures/' known fixtures)
        self.support: SupportMasker | None = None
        # cloud_normals' fixture flags (cfg.fixture_flags): every known shape, as in training, whatever `support`
        # gates; the planner puts it on its table (flags_on_table)
        self.flag_gate = FixtureGate()

    def flags_on_table(self, table_z: float) -> None:
        """Find the fixture flags' shapes on a table whose top is at z = `table_z` of the cloud's frame."""
        self.flag_gate = self.flag_gate.on_table(table_z)

    def sentence_for(self, sentence: str, category: str | None) -> str:
        """The sentence as this AFM was trained to read it: with the category masked for a masked AFM."""
        return mask_category(sentence, category) if self.cfg.mask_category else sentence

    def sentence_features(self, encoder, sentence: str, category: str | None) -> torch.Tensor:
        """(1, text_dim) features of the sentence as this AFM reads it (sentence_for), from the text encoder
        (which caches them per string)."""
        return encoder.encode([self.sentence_for(sentence, category)])

    @property
    def point_channels(self) -> int:
        """Point features per point beside xyz: 3 for the normals, 1 more for the fixture flag."""
        return 3 * self.cfg.normals + self.cfg.fixture_flags

    def cloud_normals(self, points: torch.Tensor) -> torch.Tensor | None:
        """What `predict` wants as `normals` for clouds (B, N, 3): None for an AFM without them, else each cloud's
        outward normals estimated from its points (the dataset's mesh normals in training), then, for an AFM with
        `fixture_flags`, 1 on the points its flag gate finds (B, N, 4)."""
        if not self.cfg.normals:
            return None
        normals = batch_outward_normals(points)
        if not self.cfg.fixture_flags:
            return normals
        flags = self.flag_gate.support_mask(points, normals)[..., None].to(normals.dtype)
        return torch.cat([normals, flags], dim=-1)

    def encode_scene(self, points: torch.Tensor, normals: torch.Tensor | None = None) -> tuple[torch.Tensor, torch.Tensor]:
        """(local points, scene features) of clouds (B, N, 3) in the world frame."""
        local = points - cloud_origin(points)[:, None]
        if not self.cfg.normals:
            return local, self.scene(local)
        if normals is None or normals.shape != (*points.shape[:2], self.point_channels):
            what = "a unit normal and a fixture flag" if self.cfg.fixture_flags else "one unit normal"
            raise ValueError(f"this AFM was trained with normals (--normals): give {what} per point (cloud_normals)")
        return local, self.scene(local, normals)

    def velocity(self, local: torch.Tensor, scene: torch.Tensor, x_t: torch.Tensor, t: torch.Tensor,
                 text: torch.Tensor, direction: torch.Tensor) -> torch.Tensor:
        """(B, N) velocity of the noisy map x_t (B, N) at times t (B,)."""
        time = self.time(t)[:, None]
        features = self.affordance_in(torch.cat([self.scene_dropout(scene), x_t[..., None], local], dim=-1)) + time
        b = x_t.shape[0]
        latents = torch.cat([self.latents.expand(b, -1, -1), self.text(text)[:, None],
                             self.direction(direction)[:, None]], dim=1) + time
        return self.head(self.perceiver(latents, features, features)).squeeze(-1)

    def loss(self, points: torch.Tensor, affordance: torch.Tensor, text: torch.Tensor, direction: torch.Tensor,
             generator: torch.Generator | None = None, normals: torch.Tensor | None = None) -> torch.Tensor:
        """The flow-matching L2 loss of a batch: points (B, N, 3), affordance (B, N) in [0, 1]."""
        local, scene = self.encode_scene(points, normals)
        x1 = 2.0 * affordance - 1.0
        x0 = torch.randn(x1.shape, generator=generator, device=x1.device, dtype=x1.dtype)
        t = sample_times(x1.shape[0], x1.device, generator)
        v = self.velocity(local, scene, interpolate(x0, x1, t), t, text, direction)
        return ((v - velocity_target(x0, x1)) ** 2).mean()

    @torch.no_grad()
    def sample(self, points: torch.Tensor, text: torch.Tensor, direction: torch.Tensor, steps: int | None = None,
               generator: torch.Generator | None = None, temperature: float | None = None,
               normals: torch.Tensor | None = None) -> torch.Tensor:
        """(B, N) affordance in [0, 1] for clouds (B, N, 3), sentence features (B, text_dim), one-hots (B, 6);
        `temperature` scales the starting noise (default: the config's; 1 = the training prior); with the
        config's `mean_map` the map is the one-step mean estimate at t = 0 and `steps` is not used."""
        scale = self.cfg.temperature if temperature is None else temperature
        if not scale >= 0.0:
            raise ValueError(f"temperature must be >= 0, got {scale}")
        local, scene = self.encode_scene(points, normals)
        x0 = scale * torch.randn(points.shape[:2], generator=generator, device=points.device, dtype=points.dtype)
        field = lambda x, t: self.velocity(local, scene, x, t, text, direction)  # noqa: E731
        x1 = mean_estimate(field, x0) if self.cfg.mean_map else euler_sample(field, x0, steps or self.cfg.steps)
        return ((x1 + 1.0) * 0.5).clamp(0.0, 1.0)

    @torch.no_grad()
    def predict(self, points: torch.Tensor, text: torch.Tensor, direction: torch.Tensor, steps: int | None = None,
                generator: torch.Generator | None = None, temperature: float | None = None,
                normals: torch.Tensor | None = None, calibrated: bool = True) -> torch.Tensor:
        """(B, N) affordance for clouds of any size: sample() on `subsets` random subsets of `subset_points`
        points (all together in one batch), each subset's map spread to every point by its nearest subset
        point, averaged, then calibrated by the config's calibration and set to 0 on what `support` sees as
        support (unless not `calibrated`). A cloud of at most `subset_points` points is sampled directly."""
        return predict_on_subsets((self,), points, text, direction, steps, generator, temperature, normals,
                                  calibrated, self.support)
