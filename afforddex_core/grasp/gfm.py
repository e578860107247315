"""Grasp Flow Matching (GFM), as in AffordDexGrasp section 3.3.

The object cloud with its affordance (one feature per point) goes through a downsampling PointNet++
into tokens; with a language token and a direction token they are the keys and values of a transformer
decoder whose queries are the encoded noisy grasp (one token) plus a few learned query tokens, all
shifted by the time embedding. The first query's output is the velocity of the grasp vector
(grasp/encoding.py). `use_affordance=False` gives the language-only ablation: the same network with
the affordance feature held at zero. `objective="ddpm"` is the diffusion baseline on the same network:
its output is then the clean grasp estimate (nn/diffusion.py) instead of the velocity, sampled with DDPM
(all levels) or DDIM (any number of steps).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

import torch
from torch import nn

from afforddex_core.nn import diffusion
from afforddex_core.nn.cloud_frame import cloud_origin
from afforddex_core.nn.embeddings import DirectionEmbedding, TimeEmbedding
from afforddex_core.nn.flow import euler_sample
from afforddex_core.nn.perceiver import CrossAttention, SelfAttention
from afforddex_core.nn.pointnet2 import PointNet2Config, PointNet2Tokens, SAScale


def _gfm_pointnet() -> PointNet2Config:
    return PointNet2Config(in_features=1, centres=(128, 32),
                           scales=((SAScale(0.03, 16, (32, 32, 64)), SAScale(0.06, 24, (32, 32, 64))),
                                   (SAScale(0.1, 32, (128, 128)),)),
                           out_features=128)


SAMPLERS = {"flow": ("euler",), "ddpm": ("ddpm", "ddim")}  # per objective; the first is the default


@dataclass(frozen=True)
class GFMConfig:
    grasp_dim: int = 25
    dim: int = 128
    queries: int = 4
    layers: int = 3
    heads: int = 4
    text_dim: int = 384
    steps: int = 20
    use_affordance: bool = True
    objective: str = "flow"  # flow | ddpm
    levels: int = diffusion.LEVELS  # ddpm only
    # standard deviation of the flow sampler's starting noise (1: the training prior, the paper's); below 1 the
    # samples keep nearer the data's modes, fewer and surer grasps. Not used by the ddpm objective's samplers
    temperature: float = 1.0
    pointnet: PointNet2Config = field(default_factory=_gfm_pointnet)

    def to_dict(self) -> dict:
        return asdict(self)


class DecoderLayer(nn.Module):
    def __init__(self, dim: int, heads: int) -> None:
        super().__init__()
        self.self_attn = SelfAttention(dim, heads)
        self.cross = CrossAttention(dim, dim, heads)

    def forward(self, queries: torch.Tensor, context: torch.Tensor) -> torch.Tensor:
        return self.cross(self.self_attn(queries), context)


class GraspFlow(nn.Module):
    def __init__(self, cfg: GFMConfig = GFMConfig()) -> None:
        super().__init__()
        if cfg.objective not in SAMPLERS:
            raise ValueError(f"GFM objective must be one of {tuple(SAMPLERS)}, got {cfg.objective!r}")
        self.cfg = cfg
        self.tokens = PointNet2Tokens(cfg.pointnet)
        self.position = nn.Sequential(nn.Linear(3, cfg.dim), nn.GELU(), nn.Linear(cfg.dim, cfg.dim))
        self.text = nn.Sequential(nn.Linear(cfg.text_dim, cfg.dim), nn.GELU(), nn.Linear(cfg.dim, cfg.dim))
        self.direction = DirectionEmbedding(cfg.dim)
        self.time = TimeEmbedding(cfg.dim)
        self.grasp_in = nn.Sequential(nn.Linear(cfg.grasp_dim, cfg.dim), nn.GELU(), nn.Linear(cfg.dim, cfg.dim))
        self.extra_queries = nn.Parameter(torch.randn(cfg.queries - 1, cfg.dim) * 0.02)
        self.layers = nn.ModuleList(DecoderLayer(cfg.dim, cfg.heads) for _ in range(cfg.layers))
        self.head = nn.Sequential(nn.LayerNorm(cfg.dim), nn.Linear(cfg.dim, cfg.dim), nn.GELU(),
                                  nn.Linear(cfg.dim, cfg.grasp_dim))

    def context(self, points: torch.Tensor, affordance: torch.Tensor, text: torch.Tensor,
                direction: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """(cloud origins (B, 3), context tokens (B, S + 2, dim)) of clouds (B, N, 3) with affordance (B, N)."""
        origin = cloud_origin(points)
        local = points - origin[:, None]
        feature = affordance[..., None] if self.cfg.use_affordance else torch.zeros_like(affordance[..., None])
        centres, tokens = self.tokens(local, feature)
        tokens = tokens + self.position(centres)
        return origin, torch.cat([tokens, self.text(text)[:, None], self.direction(direction)[:, None]], dim=1)

    def velocity(self, context: torch.Tensor, x_t: torch.Tensor, t: torch.Tensor) -> torch.Tensor:
        b = x_t.shape[0]
        if context.shape[0] != b:  # several grasps per cloud: share the context
            context = context.expand(b, -1, -1) if context.shape[0] == 1 else context.repeat_interleave(
                b // context.shape[0], dim=0)
        time = self.time(t)[:, None]
        q = torch.cat([self.grasp_in(x_t)[:, None], self.extra_queries.expand(b, -1, -1)], dim=1) + time
        for layer in self.layers:
            q = layer(q, context)
        return self.head(q[:, 0])

    def compile_velocity(self) -> None:
        """Run `velocity` as a torch.compile graph from now on (compiled at its first call per shape): the
        sampler's 20 small steps cost about a third less on CPUs. The weights must not change afterwards."""
        self.velocity = torch.compile(self.velocity, fullgraph=True, dynamic=False)

    @torch.no_grad()
    def sample(self, points: torch.Tensor, affordance: torch.Tensor, text: torch.Tensor, direction: torch.Tensor,
               count: int, steps: int | None = None, generator: torch.Generator | None = None,
               sampler: str | None = None, temperature: float | None = None) -> tuple[torch.Tensor, torch.Tensor]:
        """`count` grasp vectors per cloud: (B * count, grasp_dim) and the origins (B * count, 3).
        sampler: euler (flow matching), ddpm (all levels; `steps` unused) or ddim (`steps` levels);
        `temperature`: the euler sampler's starting-noise scale (default: the config's)."""
        return self.sample_in_context(self.context(points, affordance, text, direction), count, steps, generator,
                                      sampler, temperature)

    @torch.no_grad()
    def sample_in_context(self, encoded: tuple[torch.Tensor, torch.Tensor], count: int, steps: int | None = None,
                          generator: torch.Generator | None = None,
                          sampler: str | None = None,
                          temperature: float | None = None) -> tuple[torch.Tensor, torch.Tensor]:
        """`sample` from clouds already encoded by `context` ((origins, tokens)): batches of grasps for one
        request encode its cloud once."""
        sampler = sampler or SAMPLERS[self.cfg.objective][0]
        if sampler not in SAMPLERS[self.cfg.objective]:
            raise ValueError(f"a {self.cfg.objective} GFM samples with {SAMPLERS[self.cfg.objective]}, not {sampler!r}")
        scale = self.cfg.temperature if temperature is None else temperature
        if not scale >= 0.0:
            raise ValueError(f"temperature must be >= 0, got {scale}")
        origin, context = encoded
        b = context.shape[0]
        x0 = torch.randn(b * count, self.cfg.grasp_dim, generator=generator, device=context.device)
        context = context.repeat_interleave(count, dim=0)

        def net(x: torch.Tensor, t: torch.Tensor) -> torch.Tensor:  # the velocity, or the clean estimate
            return self.velocity(context, x, t)

        if sampler == "euler":
            x1 = euler_sample(net, x0 * scale, steps or self.cfg.steps)
        elif sampler == "ddpm":
            x1 = diffusion.ddpm_sample(net, x0, self.cfg.levels, generator)
        else:
            x1 = diffusion.ddim_sample(net, x0, steps or self.cfg.steps, self.cfg.levels)
        return x1, origin.repeat_interleave(count, dim=0)
