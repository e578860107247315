"""The planner facade: a scene cloud and a command (or an Instruction) -> ranked dexterous grasps.

intention (parser) -> AFM (affordance per point) -> GFM (coarse grasps) -> affordance-guided optimisation
-> ranking. score = affordance contact (mean affordance at the hand's contacts) - (max penetration of the cloud
+ max depth of the hand below the table top, when the optimisation has one) / 5 mm - 0.5 when fewer than two hand links touch the cloud - 1 when a given execution check fails (the arm's:
arm/reachability.py), and grasps that fail it come last whatever their score.
Input problems raise PlanningError with the reason; degraded but usable inputs (NaN points dropped, a
huge cloud subsampled, an unknown category) give a result whose `limitations` say so.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

import fpsample
import numpy as np
import torch

from afforddex_core.affordance.fixtures import FixtureConfig, FixtureGate
from afforddex_core.geometry.normals import outward_normals
from afforddex_core.grasp.encoding import GraspCoder
from afforddex_core.grasp.optimize import OptimizeConfig, optimize_grasps
from afforddex_core.hand.config import load_hand_config
from afforddex_core.hand.model import HandModel
from afforddex_core.intention.instruction import UNKNOWN, Instruction
from afforddex_core.intention.sentence import compose_sentence
from afforddex_core.intention.validation import CommandError, check_command
from afforddex_core.model_files import load_model, shipped_dir
from afforddex_core.types import DexGrasp


# What the ranking asks of the execution module (arm/reachability.py: ArmReachability): given the scene cloud and
# the arm's measured joints (None: its home pose), a check of each grasp, (world_from_palm (4, 4), hand joints
# (16,)) -> a verdict with `note` ("" when the arm can execute it, else why not), `pregrasp_q` (the pre-shape
# to send with it) and, optionally, `kind` (the short reason the result's limitations count failures by).
class Reachability(Protocol):
    def scene(self, cloud: np.ndarray, arm_q: np.ndarray | None = None) -> Callable[[np.ndarray, np.ndarray], Any]: ...


class Stopwatch:
    """Wall time per stage: lap(name) records the seconds since the previous lap into `timings`."""

    def __init__(self, timings: dict[str, float] | None = None) -> None:
        self.timings = {} if timings is None else timings
        self._last = time.perf_counter()

    def lap(self, name: str) -> None:
        now = time.perf_counter()
        self.timings[name] = now - self._last
        self._last = now


class PlanningError(ValueError):
    """The request cannot be planned; the message says why."""


@dataclass(frozen=True)
class PlannerConfig:
    afm_points: int = 4096  # the cloud is farthest-point sampled to this many points
    gfm_points: int = 512
    afm_steps: int = 10
    gfm_steps: int = 20
    gfm_temperature: float | None = None  # the GFM's starting-noise scale (None: the checkpoint's)
    num_grasps: int = 8
    min_points: int = 64
    max_points: int = 200_000  # larger clouds are randomly thinned to this before sampling
    min_affordance: float = 0.5  # below this everywhere: nothing in the cloud matches the instruction
    contact_distance: float = 0.01  # m: hand contact candidates this near the cloud count as contacts
    penetration_scale: float = 0.005  # m of penetration that costs one unit of score
    min_contact_links: int = 2  # fewer hand links touching the cloud costs half a unit of score
    max_extent: float = 0.6  # m: larger clouds get a limitation (the models saw single tabletop objects)
    max_distance: float = 20.0  # m from the world origin: farther points are not a tabletop scene (units? frame?)
    min_height: float = 0.01  # m: flatter clouds hold no object
    seed: int = 0
    # the AFM's known-fixture gate for this cell: "all", "none" or some of "base,holder,stand"; None: the AFM file's
    fixtures: str | None = None
    # m: z of the table top the fixtures stand on (the gate's heights); None: the optimisation's table_z, 0 when the
    # table term is off
    table_top_z: float | None = None
    optimize: OptimizeConfig = field(default_factory=OptimizeConfig)
    # torch.compile the GFM's velocity network and the optimisation's steps: on 2 CPU cores a call takes about
    # 1 s less, after a first call that compiles for about a minute. The graphs are compiled for the first
    # call's grasp count; a request for another count runs in batches of that count (the last one padded with
    # samples that are dropped), so it never compiles again
    compiled: bool = False


@dataclass
class PlannedGrasp:
    grasp: DexGrasp
    pregrasp_joints: np.ndarray
    score: float
    max_penetration: float  # m, cloud points inside the hand
    affordance_contact: float  # mean affordance at the hand's contacts, 0..1
    reachable: bool | None = None  # None: not checked
    execution_note: str = ""  # why the execution check failed ("" when it passed or did not run)
    execution_kind: str = ""  # its short reason ("out of reach", "hit the table (approach)", ...)
    table_penetration: float = 0.0  # m, deepest hand sphere below the table top (0 without a table)


@dataclass
class PlanResult:
    instruction: Instruction
    points: np.ndarray  # (M, 3) the cloud the models saw
    affordance: np.ndarray  # (M,) in 0..1
    grasps: list[PlannedGrasp]
    timings: dict[str, float]  # seconds per stage
    success: bool = True
    message: str = ""
    limitations: list[str] = field(default_factory=list)


class GraspPlanner:
    def __init__(self, afm: str | Path | None = None, gfm: str | Path | None = None,
                 config: PlannerConfig = PlannerConfig(), parser=None, text_encoder=None,
                 reachability: Reachability | None = None, device: str = "auto") -> None:
        self.device = torch.device("cuda" if device == "auto" and torch.cuda.is_available() else
                                   ("cpu" if device == "auto" else device))
        if config.compiled:
            config = dataclasses.replace(config, optimize=dataclasses.replace(config.optimize, compiled=True))
        self.config = config
        self.afm, self.afm_meta = load_model(afm or shipped_dir() / "afm.pt", self.device)
        self.gfm, self.gfm_meta = load_model(gfm or shipped_dir() / "gfm.pt", self.device)
        if self.afm_meta["kind"] != "afm" or self.gfm_meta["kind"] != "gfm":
            raise ValueError("the afm and gfm checkpoints are swapped or of the wrong kind")
        self._set_fixtures(config.fixtures)
        if config.compiled:
            self.gfm.compile_velocity()
        hand_cfg = load_hand_config(self.gfm_meta["train_config"]["hand"])
        self.hand = HandModel(dataclasses.replace(hand_cfg, surface_points=512), device=self.device)
        self.coder = GraspCoder(self.hand.lower, self.hand.upper)
        self.trained_split = self.afm_meta["train_config"]["split"]
        if parser is None:
            from afforddex_core.intention.offline import OfflineParser

            parser = OfflineParser()
        self.parser = parser
        if text_encoder is None:
            from afforddex_core.text import get_text_encoder

            text_encoder = get_text_encoder(self.afm_meta.get("sentence_encoder", "minilm"))
        self.text = text_encoder
        self.reachability = reachability
        self.compiled_batch: int | None = None  # the grasp count the compiled graphs were built for

    def _set_fixtures(self, names: str | None) -> None:
        """The AFM's known-fixture gate: the cell's choice (`names`) or the file's, on the planner's table."""
        if names is not None:
            chosen = FixtureConfig.of_shapes(names)  # ValueError for an unknown name
            if chosen.fixtures() and self.afm.support is not None and not isinstance(self.afm.support, FixtureGate):
                raise ValueError("this AFM file gates by a support segmenter; fixtures cannot be added to it")
            if chosen.fixtures():
                self.afm.support = FixtureGate(chosen)
            elif isinstance(self.afm.support, FixtureGate):
                self.afm.support = None
        # the fixtures stand on the planner's table, both those the map is 0 on and those flagged for the AFM
        top = self.config.table_top_z if self.config.table_top_z is not None else self.config.optimize.table_z
        if isinstance(self.afm.support, FixtureGate):
            self.afm.support = self.afm.support.on_table(top or 0.0)
        self.afm.flags_on_table(top or 0.0)

    # ----- the stages -----
    def prepare_cloud(self, cloud: np.ndarray) -> tuple[np.ndarray, list[str]]:
        """Finite points, thinned to afm_points by farthest-point sampling; raises PlanningError."""
        arr = np.asarray(cloud, dtype=np.float32)
        if arr.ndim != 2 or arr.shape[-1] != 3:
            raise PlanningError(f"the cloud must be N x 3 points, got shape {arr.shape}")
        notes = []
        finite = np.isfinite(arr).all(axis=1)
        if not finite.all():
            notes.append(f"dropped {int((~finite).sum())} of {len(arr)} points with NaN/inf")
            arr = arr[finite]
        far = np.linalg.norm(arr, axis=1) > self.config.max_distance
        if far.any():
            notes.append(f"dropped {int(far.sum())} of {len(arr)} points farther than {self.config.max_distance:.0f} m "
                         f"from the world origin (up to {float(np.linalg.norm(arr, axis=1).max()):.3g} m: a cloud in "
                         "millimetres, or in another frame?)")
            arr = arr[~far]
        if len(arr) < self.config.min_points:
            raise PlanningError(f"the cloud has {len(arr)} usable points; at least {self.config.min_points} "
                                "are needed (is the object inside the fusion workspace?)"
                                + (f"; {notes[-1]}" if far.any() else ""))
        if len(arr) > self.config.max_points:
            rng = np.random.default_rng(self.config.seed)
            notes.append(f"thinned {len(arr)} points to {self.config.max_points} at random before sampling")
            arr = arr[rng.choice(len(arr), self.config.max_points, replace=False)]
        if len(arr) > self.config.afm_points:
            arr = arr[fpsample.bucket_fps_kdline_sampling(arr, self.config.afm_points, h=7, start_idx=0)]
        height = float(arr[:, 2].max() - arr[:, 2].min())
        if height < self.config.min_height:
            raise PlanningError(f"the cloud is flat ({height * 1e3:.1f} mm high): no object stands on the table "
                                "(the fused cloud's z is up, the table top cut away)")
        extent = float(np.max(arr.max(0) - arr.min(0)))
        if extent > self.config.max_extent:
            notes.append(f"the cloud spans {extent:.2f} m; the models were trained on single tabletop objects "
                         f"(crop the cloud to the object for best results)")
        return arr, notes

    def instruction_for(self, instruction: Instruction | None, command: str | None,
                        world_from_camera: np.ndarray | None = None, image=None) -> Instruction:
        if command and command.strip():
            try:
                if image is not None and hasattr(self.parser, "parse_with_image"):
                    return self.parser.parse_with_image(command, image, world_from_camera)
                return self.parser.parse(command, world_from_camera)
            except ValueError as e:
                raise PlanningError(f"could not parse the command: {e}") from e
        if instruction is None:
            raise PlanningError("neither a command nor an instruction was given")
        if instruction.sentence:
            try:
                check_command(instruction.sentence)
            except CommandError as e:
                raise PlanningError(f"the instruction's sentence: {e}") from e
        else:
            if instruction.category == UNKNOWN and instruction.part == UNKNOWN:
                raise PlanningError("the instruction has no sentence, category or part to guide the models")
            instruction = dataclasses.replace(instruction, sentence=compose_sentence(
                instruction.category, instruction.intention, instruction.part, instruction.direction))
        return instruction

    def _direction(self, instruction: Instruction) -> torch.Tensor:
        """(1, 6) direction one-hot of the instruction, on the planner's device."""
        return torch.from_numpy(instruction.direction_one_hot).to(self.device)[None]

    def _gfm_condition(self, instruction: Instruction) -> tuple[torch.Tensor, torch.Tensor]:
        """(1, D) features of the full sentence (the GFM's) and the (1, 6) direction."""
        return self.text.encode([instruction.sentence]).to(self.device), self._direction(instruction)

    def affordance(self, points: np.ndarray, instruction: Instruction,
                   normals: torch.Tensor | None = None) -> np.ndarray:
        """The AFM's map of the cloud (N, 3); `normals` (1, N, 3): the AFM's cloud normals, estimated when None."""
        text = self.afm.sentence_features(self.text, instruction.sentence, instruction.category).to(self.device)
        direction = self._direction(instruction)
        gen = torch.Generator(device=self.device).manual_seed(self.config.seed)
        pts = torch.from_numpy(points).to(self.device)[None]
        if normals is None:
            normals = self.afm.cloud_normals(pts)
        return self.afm.predict(pts, text, direction, self.config.afm_steps, gen, normals=normals)[0].cpu().numpy()

    def affordance_and_notes(self, points: np.ndarray, instruction: Instruction) -> tuple[np.ndarray, list[str]]:
        """The AFM's map of the cloud and what its known-fixture gate found there (fixture_notes)."""
        with torch.inference_mode():
            normals = self.afm.cloud_normals(torch.from_numpy(points).to(self.device)[None])
            return self.affordance(points, instruction, normals), self.fixture_notes(points, normals)

    def fixture_notes(self, points: np.ndarray, normals: torch.Tensor | None) -> list[str]:
        """What the AFM's known-fixture gate found in the cloud (its map is 0 there), one note a fixture;
        `normals` (1, N, 3): those the AFM was given (None: estimated here, as the gate does)."""
        gate = self.afm.support
        if not isinstance(gate, FixtureGate):
            return []
        normals = outward_normals(points) if normals is None else normals[0].cpu().numpy()
        return [f"the affordance is 0 on {int(mask.sum())} points of what looks like a {FixtureConfig.name_of(name)} "
                "(a known fixture; the `fixtures` setting chooses them)" for name, mask in gate.found(points, normals)]

    def warm_up(self, num_grasps: int = 0) -> float:
        """Plan once on a catalogue mug; returns the seconds taken. A compiled planner compiles for that grasp
        count now instead of at its first request; later requests run in batches of it."""
        from afforddex_core.planner_benchmark import mug_cloud

        start = time.perf_counter()
        self.plan(mug_cloud(self.config.afm_points, 0), command="use the mug by its handle", num_grasps=num_grasps)
        return time.perf_counter() - start

    # ----- the facade -----
    def plan(self, cloud: np.ndarray, instruction: Instruction | None = None, command: str | None = None,
             num_grasps: int = 0, world_from_camera: np.ndarray | None = None, image=None,
             arm_q: np.ndarray | None = None) -> PlanResult:
        watch = Stopwatch()
        lap = watch.lap
        count = num_grasps or self.config.num_grasps
        if not 1 <= count <= 256:
            raise PlanningError(f"num_grasps must be 1..256, got {count}")
        points, limitations = self.prepare_cloud(cloud)
        lap("prepare")
        instruction = self.instruction_for(instruction, command, world_from_camera, image)
        limitations += self.category_notes(instruction)
        lap("intention")
        affordance, notes = self.affordance_and_notes(points, instruction)
        limitations += notes
        lap("afm")
        result = PlanResult(instruction, points, affordance, [], watch.timings, limitations=limitations)
        return self.grasps_for(result, count, watch, arm_q)

    def grasps_for(self, result: PlanResult, count: int, watch: Stopwatch | None = None,
                   arm_q: np.ndarray | None = None) -> PlanResult:
        """GFM, optimisation and ranking on a result that holds the cloud, its affordance and the instruction
        (from plan(), or from the affordance service); fills result.grasps, success, message, timings. `arm_q`:
        the arm's measured joints, where the execution check plans each motion from (None: the home pose)."""
        watch = watch or Stopwatch(result.timings)
        lap = watch.lap

        points, affordance, instruction = result.points, result.affordance, result.instruction
        if points.shape[0] != affordance.shape[0]:
            raise PlanningError(f"{points.shape[0]} points but {affordance.shape[0]} affordance values")
        if float(affordance.max(initial=0.0)) < self.config.min_affordance:
            result.success = False
            result.message = (f"no region of the cloud matches '{instruction.sentence}' (highest affordance "
                              f"{affordance.max(initial=0.0):.2f} < {self.config.min_affordance}): is the object "
                              "in the cloud?")
            return result
        sizes = self.batch_sizes(count)
        with torch.inference_mode():
            coarse = self._coarse(points, affordance, instruction, sizes)
        lap("gfm")
        cloud_t = torch.from_numpy(np.ascontiguousarray(points, dtype=np.float32)).to(self.device)
        aff_t = torch.from_numpy(np.ascontiguousarray(affordance, dtype=np.float32)).to(self.device)
        refined = [optimize_grasps(self.hand, *batch, cloud_t, aff_t, self.config.optimize) for batch in coarse]
        lap("optimize")
        rotation, translation, joints = (torch.cat([getattr(r, name) for r in refined])[:count]
                                         for name in ("rotation", "translation", "joints"))
        result.grasps = self._rank(rotation, translation, joints, cloud_t, aff_t, arm_q)
        lap("rank")
        result.success = True
        result.message = f"{len(result.grasps)} grasps for '{instruction.sentence}'"
        failed = [g for g in result.grasps if g.reachable is False]
        if failed:
            kinds = Counter(g.execution_kind or "other: " + g.execution_note.split(":", 1)[0] for g in failed)
            result.limitations.append(
                f"{len(failed)} of {len(result.grasps)} grasps cannot be executed by the arm (ranked last): "
                + ", ".join(f"{n} {kind}" for kind, n in kinds.most_common()))
        return result

    def batch_sizes(self, count: int) -> list[int]:
        """The grasp counts of the GFM and optimisation calls that make `count` grasps: one call, or for a compiled
        planner as many calls of its compiled count as cover `count` (the first call fixes that count)."""
        if not self.config.compiled:
            return [count]
        if self.compiled_batch is None:
            self.compiled_batch = count
        return [self.compiled_batch] * math.ceil(count / self.compiled_batch)

    def _coarse(self, points, affordance, instruction, sizes: list[int]) -> list[tuple[torch.Tensor, ...]]:
        """GFM samples, one (rotation, translation, joints) batch per size, drawn from one generator."""
        idx = fpsample.bucket_fps_kdline_sampling(points, min(self.config.gfm_points, len(points)), h=5, start_idx=0)
        pts = torch.from_numpy(points[idx]).to(self.device)[None]
        aff = torch.from_numpy(affordance[idx]).to(self.device)[None]
        text, direction = self._gfm_condition(instruction)
        gen = torch.Generator(device=self.device).manual_seed(self.config.seed + 1)
        encoded = self.gfm.context(pts, aff, text, direction)  # once for every batch
        out = []
        for size in sizes:
            x, origin = self.gfm.sample_in_context(encoded, size, self.config.gfm_steps, gen,
                                                   temperature=self.config.gfm_temperature)
            out.append(self.coder.decode(x, origin))
        return out

    def _rank(self, rotation, translation, joints, cloud, affordance, arm_q=None) -> list[PlannedGrasp]:
        cfg = self.config
        with torch.no_grad():
            pose = self.hand.forward(rotation, translation, joints)
            depth = torch.relu(-self.hand.signed_distance(pose, cloud)).amax(-1)
            table_depth = torch.zeros_like(depth)
            if cfg.optimize.table_z is not None:  # the cloud need not hold the table: the hand's spheres below it
                table_depth = self.hand.depth_below(pose, cfg.optimize.table_z)
            contacts, _ = self.hand.contact_candidates(pose)
            d, nearest = torch.cdist(contacts, cloud[None].expand(len(contacts), -1, -1)).min(-1)
            touching = d < cfg.contact_distance
            values = affordance[nearest] * touching
            contact = torch.where(touching.any(-1), values.sum(-1) / touching.sum(-1).clamp_min(1),
                                  torch.zeros_like(depth))
            n_links = [int(torch.unique(self.hand.contact_link[row]).numel()) for row in touching]
        check = None if self.reachability is None else self.reachability.scene(cloud.cpu().double().numpy(), arm_q)
        out = []
        for i in range(len(rotation)):
            r, t, q = (rotation[i].cpu().double().numpy(), translation[i].cpu().double().numpy(),
                       joints[i].cpu().double().numpy())
            u, _, vt = np.linalg.svd(r)  # re-orthonormalise float32 round-off
            r = u @ vt
            reachable, note, kind, pregrasp = None, "", "", 0.5 * q
            if check is not None:
                pose4 = np.eye(4)
                pose4[:3, :3], pose4[:3, 3] = r, t
                verdict = check(pose4, q)
                reachable, note, pregrasp = not verdict.note, verdict.note, verdict.pregrasp_q
                kind = getattr(verdict, "kind", "") if note else ""
            score = (float(contact[i]) - (float(depth[i]) + float(table_depth[i])) / cfg.penetration_scale
                     - (0.5 if n_links[i] < cfg.min_contact_links else 0.0) - (1.0 if reachable is False else 0.0))
            grasp = DexGrasp(self.hand.name, r, t, q, self.hand.joint_names)
            out.append(PlannedGrasp(grasp, pregrasp, score, float(depth[i]), float(contact[i]), reachable, note,
                                    kind, float(table_depth[i])))
        return sorted(out, key=lambda g: (g.reachable is False, -g.score))  # not executable: last, whatever the score

    def category_notes(self, instruction: Instruction) -> list[str]:
        from afforddex_core.data.objects.catalog import category_names
        from afforddex_core.data.splits import unseen_categories

        if instruction.category == UNKNOWN:
            return ["the command names no category the parser knows; the sentence alone guides the models"]
        if instruction.category not in category_names():
            return [f"'{instruction.category}' is not a dataset category; the models generalise from the sentence"]
        if self.trained_split != "close_set" and instruction.category in unseen_categories(self.trained_split):
            return [f"'{instruction.category}' was not seen in training ({self.trained_split}): open-set"]
        return []

