"""The manipulator6d regime: a Riemannian metric field on the joint space [−π, π]⁶ of the
paper's 6-DOF arm, trained on one sphere scene (T1; ``scenes`` adds more), on the core's one loop.  The ``Regime`` that
names this code is in ``robotics.manipulator6d.plugin``.

Field (section 6D of the paper): η = I, m = 21, uniform Cartan clamp L = 3, eigenvalue floor
0.05, a 3D CNN (feature dimension 16) over the 32³ voxel grid of the workspace [−0.75, 0.75]³.

The readout ``arm`` takes the 3D features into configuration space through the arm itself.
For a configuration q: (..., 6) the forward kinematics place P = 11 points on the moving
links (upper arm and forearm at 1/4, 1/2, 3/4 and 1 of their length, the wrist offset at 1/2
and 1, the flange tip); the CNN feature map is read there by trilinear interpolation, and

    features(q) = [ f(p_1(q)) … f(p_P(q)) | p_1(q) … p_P(q) / 0.75 | PE(q/π) ]   (P·16 + 3P + 6·(1+2F))

goes to the MLP, which gives the 21 coefficients.  Why: a configuration is expensive exactly
when some part of the arm is near an obstacle, and that is a statement about the workspace
*at the arm's points*, which the CNN features encode; reading them in a fixed link order
tells the MLP *which* link is close, and the points and the positional encoding of q tell
it how the joints move those links (the pull-back direction), which is what the off-diagonal
coefficients need.  A readout at q itself (a 6D grid) could not transfer to new scenes, since
the scene lives in 3D.  FK is exact and differentiable, so ∂G/∂q exists for the geodesic
refinement.  The readout ``arm_dense`` is the same with P = 19 points: the upper arm and forearm read at
every eighth of their length (their points 0.1 and 0.09 m apart instead of 0.2 and 0.175, against the CNN's
receptive field of ±3 voxels = ±0.14 m), where most failing suite paths collide.  The readout
``pullback`` (``robotics.manipulator6d.pullback``) instead makes G(q) the pull-back
Σ_k J_kᵀ g(p_k) J_k + ε·I of a workspace metric g built in 3D at the ``arm`` points.

Task: pools of 4 800 RRTConnect paths and 14 400 colliding straight lines (``robotics.manipulator6d.paths``),
cached under ``paths.pool_dir``; with ``paths.clearance`` = c > 0 the RRTConnect paths are
planned for moving links inflated by c, so they keep a distance ≥ c from the spheres (negatives and
labels unchanged; c = 0, the default, is the paper), and with ``paths.tight_positives`` = t > 0 a share t
of each scene's positives instead comes from a pool planned without the clearance (narrow passages
included), and with ``paths.clearance_fallback`` the clearance is dropped only for the queries that
cannot keep it (``robotics.manipulator6d.paths``); with ``paths.perturbed_negatives`` = f > 0 a
share f of the training negatives are positives bent until they collide (``robotics.manipulator6d.paths``; the
held-out pools stay as in the paper, so ``separation`` compares across runs), and with ``paths.graze_depth``
= d > 0 only those whose deepest 20-point sample is at most d inside a sphere (paths that graze); with
``paths.mine_every`` = k > 0 the planner's own colliding plans on training-scene queries are added
to the negatives every k epochs (``robotics.manipulator6d.mining``; 0, the default, is the paper);
with ``scenes`` = S > 1 the run trains on S scenes, its own and S − 1 drawn as the suite draws its
levels (``training_scenes``), the pools split evenly over them and each epoch's batch drawn from one
scene, whose grid the step encodes (1, the default, is the paper; held-out paths stay the first scene's);
80 and 160 drawn per epoch without replacement;
``evaluate`` reports held-out costs and ``separation`` (mean negative / mean positive cost).
"""

from __future__ import annotations

import functools
import json
import math
from dataclasses import dataclass, field as dc_field

import numpy as np
import torch
import torch.nn as nn

from lorentz.geometry.clamp import ClampConfig
from lorentz.field.encoders import FourierEncoding, multilinear_interpolate
from lorentz.field.metric_field import FieldConfig, MetricField, register_readout
from lorentz.train.config import setting
from lorentz.train.loop import PooledTask, TrainConfig, draw_from_pools

from robotics.common.pools import PoolConfig
from robotics.manipulator6d.collision import ArmCollision
from robotics.manipulator6d.mining import MiningRound, mine_failures, mining_queries, scene_counts
from robotics.manipulator6d.plan import PlanConfig
from robotics.manipulator6d.paths import cached_arrays, colliding_lines, perturbed_negatives, rrt_positives_fresh
from robotics.manipulator6d.kinematics import PAPER_ARM
from robotics.manipulator6d.link_motion import LinkPoints
from robotics.manipulator6d.pullback import PullbackField, PullbackReadout
from robotics.manipulator6d.scene import (VOXELS, WORKSPACE_BOX, SphereScene, level_scene, resolve_scene,
                                          scene_from_dict, scene_grid)

# (link, fraction) of the readout points; link k runs from frame origin o_k to o_{k+1}
READOUT_LINKS = ((1, (0.25, 0.5, 0.75, 1.0)), (2, (0.25, 0.5, 0.75, 1.0)), (3, (0.5, 1.0)), (5, (1.0,)))
EIGHTHS = tuple(k / 8 for k in range(1, 9))
DENSE_READOUT_LINKS = ((1, EIGHTHS), (2, EIGHTHS), (3, (0.5, 1.0)), (5, (1.0,)))  # ``arm_dense``


@functools.lru_cache(maxsize=None)
def link_readout(links: tuple = READOUT_LINKS) -> LinkPoints:
    """The points of ``links`` on the paper's arm, with their Jacobians, velocities and forces."""
    return LinkPoints(PAPER_ARM, links)


READOUT = link_readout()  # the pull-back's points


def arm_points(q: torch.Tensor, links: tuple = READOUT_LINKS) -> torch.Tensor:
    """The readout points (..., P, 3) of configurations q (..., 6), in q's dtype."""
    return link_readout(links)(q)


def arm_point_jacobians(q: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """(readout points (..., P, 3), their Jacobians ∂p/∂q (..., P, 3, 6)), analytically: a point
    o_k + f (o_{k+1} − o_k) has the same combination of the origins' Jacobians."""
    return READOUT.jacobians(q)


READOUT_POINTS = sum(len(fr) for _, fr in READOUT_LINKS)


class ArmReadout(nn.Module):
    """features(q) = [f(p_i(q))]_i ⊕ [p_i(q)/box]_i ⊕ PE(q/π) at the points ``links`` places; see the
    module docstring."""

    def __init__(self, cfg: FieldConfig, links: tuple = READOUT_LINKS):
        super().__init__()
        if cfg.n != PAPER_ARM.dof or len(cfg.grid_shape) != 3:
            raise ValueError("the arm readout needs n = 6 and a 3-axis workspace grid")
        self.lo, self.hi = cfg.box
        self.links = links
        self.pe = FourierEncoding(cfg.n, cfg.pe_frequencies)
        self.out_dim = sum(len(fr) for _, fr in links) * (cfg.feature_dim + 3) + self.pe.out_dim

    def forward(self, fmap: torch.Tensor, q: torch.Tensor) -> torch.Tensor:
        pts = arm_points(q.to(torch.float64), self.links).to(fmap.dtype)  # (..., P, 3)
        feats = multilinear_interpolate(fmap, pts, self.lo, self.hi)  # (..., P, C)
        scale = max(abs(self.lo), abs(self.hi))
        return torch.cat([feats.flatten(-2), (pts / scale).flatten(-2), self.pe((q / math.pi).to(fmap.dtype))],
                         dim=-1)


PULLBACK = "pullback"
register_readout("arm", ArmReadout)
register_readout("arm_dense", functools.partial(ArmReadout, links=DENSE_READOUT_LINKS))
register_readout(PULLBACK, PullbackReadout)  # its field is PullbackField (make_field), not MetricField


def manipulator_field_config() -> FieldConfig:
    return FieldConfig(n=6, signature="riemannian", grid_shape=(VOXELS,) * 3, grid_channels=1, box=WORKSPACE_BOX,
                       feature_dim=16, mlp_hidden=128, readout="arm", clamp=ClampConfig(kind="uniform", L=3.0))


@dataclass(frozen=True)
class ArmPathConfig(PoolConfig):
    """The shared pool sizes (``robotics.common.pools``), with the paper's 6D pools, and how arm
    paths are made."""

    n_pos: int = 4800
    n_neg: int = 14400
    points: int = setting(20, "every path has this many points (K = points − 1 segments)")
    hard_fraction: float = setting(0.25, "share of positive queries whose straight segment collides")
    plan_seconds: float = setting(0.25, "RRTConnect time budget per positive query, s, when plan_checks = 0 "
                                        "(unsolved: redrawn)")
    simplify_seconds: float = setting(0.05, "OMPL path simplification budget per positive, s, when plan_checks = 0")
    # work budgets make the pools the same on any machine and load; 50 000 checks ≈ 0.22 s and 6 000 ≈ 0.05 s
    # here (RRTConnect on T1, one thread), the time budgets above
    plan_checks: int = setting(50_000, "collision checks RRTConnect may spend per positive query (unsolved: "
                                       "redrawn); 0: plan_seconds of wall time instead (not reproducible under load)")
    simplify_checks: int = setting(6_000, "collision checks OMPL's simplification may spend per positive "
                                          "(with plan_checks > 0)")
    # positives are planned with the moving links inflated by this margin (capsule radius 0.08 +
    # clearance), so they keep at least this distance from every sphere; 0 = the paper
    # (robotics.manipulator6d.paths docstring)
    clearance: float = setting(0.0, "positives keep at least this distance from every sphere (0: the paper)")
    # with clearance > 0, this share of each scene's positives is planned without it (ends anywhere free,
    # the paper's kind), from a pool of its own ("tight"), so that passages narrower than the clearance
    # appear among the positives
    tight_positives: float = setting(0.0, "with clearance > 0: share of the positives planned without it "
                                          "(0: all keep the clearance)")
    clearance_fallback: bool = setting(False, "with clearance > 0: draw query ends free for the true arm and plan "
                                              "a query without the clearance where its ends or the inflated "
                                              "search do not allow it (false: every positive keeps it)")
    # share of the training negatives replaced by positives bent until they collide
    # (robotics.manipulator6d.paths.perturbed_negatives, displacement scale perturb_sigma rad); 0 = the paper
    perturbed_negatives: float = setting(0.0, "share of the negatives replaced by positives bent until they "
                                              "collide (0: the paper)")
    perturb_sigma: float = setting(0.3, "displacement scale of those bent negatives, rad")
    # > 0: only bent negatives that graze (deepest label sample at most this far inside a sphere)
    graze_depth: float = setting(0.0, "with perturbed_negatives > 0: keep only bent negatives whose deepest "
                                      "20-point sample is at most this far inside a sphere (0: any depth)")
    pool_dir: str = setting("", "cache directory for the pools (\"\": no cache); training with --scene sets OUT/pools")
    # the planner's own failures as negatives (robotics.manipulator6d.mining); 0 = off, the paper
    mine_every: int = setting(0, "every this many epochs, plan training-scene queries with the current metric and "
                                 "add the colliding plans to the negatives (0: off, the paper)")
    mine_queries: int = setting(32, "training-scene queries planned in each mining round (ends of training positives "
                                      "whose straight segment collides)")
    mine_max: int = setting(2000, "mined negatives kept at most (the newest)")
    mine_share: float = setting(0.25, "share of each negative batch drawn from the mined negatives (all of them "
                                      "while they are fewer; 0: they join the pool and are drawn as any other)")
    mine_refine: bool = setting(True, "mine with the suite's planner, refinement included (false: the via "
                                      "candidates alone, a few times faster)")

    def __post_init__(self):
        super().__post_init__()
        if self.points < 2:
            raise ValueError("paths need at least 2 points")
        if not 0.0 <= self.hard_fraction <= 1.0:
            raise ValueError("hard_fraction must be in [0, 1]")
        if self.plan_seconds <= 0 or self.simplify_seconds < 0:
            raise ValueError("plan_seconds must be > 0 and simplify_seconds >= 0")
        if self.plan_checks < 0 or self.simplify_checks < 0:
            raise ValueError("plan_checks and simplify_checks must be >= 0")
        if not 0.0 <= self.clearance < 1.0:
            raise ValueError("clearance must be in [0, 1)")
        if not 0.0 <= self.tight_positives <= 1.0:
            raise ValueError("tight_positives must be in [0, 1]")
        if not 0.0 <= self.perturbed_negatives <= 1.0 or self.perturb_sigma <= 0:
            raise ValueError("perturbed_negatives must be in [0, 1] and perturb_sigma > 0")
        if self.graze_depth < 0:
            raise ValueError("graze_depth must be >= 0 (0: bent negatives of any depth)")
        if self.mine_every < 0:
            raise ValueError("mine_every must be >= 0 (0: no mining)")
        if self.mine_queries < 1 or self.mine_max < 1:
            raise ValueError("mine_queries and mine_max must be >= 1")
        if not 0.0 <= self.mine_share <= 1.0:
            raise ValueError("mine_share must be in [0, 1]")


@dataclass(frozen=True)
class Manipulator6DRun:
    regime: str = setting("manipulator6d", "the regime's name (fixed by the command's REGIME argument)")
    scene: str = setting("T1", "the training scene: a built-in name (T1) or the scene's JSON text (--scene FILE sets it)")
    scenes: int = setting(1, "training scenes: the scene and scenes − 1 random ones drawn as the suite draws its "
                             "levels L1–L5 in turn, from seeds the suite does not use; the pools are split evenly "
                             "and each epoch's batch comes from one scene (1: the paper)")
    field: FieldConfig = dc_field(default_factory=manipulator_field_config)
    paths: ArmPathConfig = dc_field(default_factory=ArmPathConfig)
    train: TrainConfig = dc_field(default_factory=lambda: TrainConfig(epochs=400, lr=3e-3, eval_every=5))

    def __post_init__(self):
        f = self.field
        if f.n != 6 or f.signature != "riemannian" or len(f.grid_shape) != 3 or f.grid_channels not in (1, 2):
            raise ValueError("manipulator6d needs n=6, signature=riemannian, a 3-axis grid and 1 channel (occupancy, "
                             "the paper) or 2 (occupancy and signed distance)")
        if f.readout not in ("arm", "arm_dense", PULLBACK):
            raise ValueError("manipulator6d reads the workspace through the arm: readout must be 'arm', 'arm_dense' "
                             "or 'pullback'")
        if self.scenes < 1:
            raise ValueError("scenes must be >= 1 (1: the run's scene alone, the paper)")
        per = self.paths.n_pos // self.scenes, self.paths.n_neg // self.scenes
        if per[0] < self.paths.batch_pos or per[1] < self.paths.batch_neg:
            raise ValueError(f"with {self.scenes} scenes a scene's pool ({per[0]}, {per[1]}) is smaller than a batch "
                             f"({self.paths.batch_pos}, {self.paths.batch_neg})")


def manipulator6d() -> Manipulator6DRun:
    return Manipulator6DRun()


def run_scene(cfg: Manipulator6DRun) -> SphereScene:
    text = cfg.scene.strip()
    if text.startswith("{"):
        return scene_from_dict(json.loads(text), "the run's scene")
    return resolve_scene(text)


# the seed stream of the extra training scenes; the suite's scenes come from robotics.common.suites.level_seed
TRAINING_SCENE_STREAM = 0x5CE7E
EXTRA_LEVELS = ("L1", "L2", "L3", "L4", "L5")


def training_scenes(cfg: Manipulator6DRun) -> list[SphereScene]:
    """The run's scene, then ``scenes`` − 1 scenes of the suite's levels L1, L2, …, L5, L1, … (scene
    k from the generator seeded [pool_seed, TRAINING_SCENE_STREAM, k], a stream the suite never uses)."""
    out = [run_scene(cfg)]
    for k in range(1, cfg.scenes):
        rng = np.random.default_rng([cfg.paths.pool_seed, TRAINING_SCENE_STREAM, k])
        out.append(level_scene(EXTRA_LEVELS[(k - 1) % len(EXTRA_LEVELS)], rng))
    return out


def scene_shares(total: int, scenes: int) -> list[int]:
    """``total`` paths split over the scenes as evenly as integers allow, the first ones larger."""
    return [total // scenes + (1 if k < total % scenes else 0) for k in range(scenes)]


def scene_spec(text: str) -> str:
    """--scene NAME|FILE → the run's ``scene`` value: a built-in name, or the file's JSON text."""
    from robotics.manipulator6d.scene import BUILTIN

    if text in BUILTIN:
        return text
    sc = resolve_scene(text)
    return json.dumps(sc.to_dict(), separators=(",", ":"))


def make_field(cfg: Manipulator6DRun) -> MetricField | PullbackField:
    """The run's field: G from the readout's coefficients (``arm``, the paper) or the pull-back of a
    workspace metric (``pullback``, ``robotics.manipulator6d.pullback``)."""
    scene = scene_grid(run_scene(cfg), cfg.field)
    if cfg.field.readout == PULLBACK:
        return PullbackField(cfg.field, scene, arm_points, arm_point_jacobians, reach=PAPER_ARM.reach_box(),
                             motion=READOUT)
    return MetricField(cfg.field, scene=scene)


def pool_payload(cfg: Manipulator6DRun, which: str, n_pos: int, n_neg: int, scene: SphereScene | None = None,
                 index: int = 0) -> dict:
    """Everything that determines a pool, hashed into its cache key (``robotics.manipulator6d.paths.cache_key``):
    of the run's scene, or of training scene ``index`` (``scene``; its seed offset by the index).
    A "tight" pool (``tight_positives``) has a seed of its own and no clearance."""
    pc = cfg.paths
    seed = (pc.seed("train") + 3 if which == "tight" else pc.seed(which)) + 1_000_003 * index
    payload = {"scene": (scene or run_scene(cfg)).to_dict(), "which": which, "n_pos": n_pos, "n_neg": n_neg,
               "points": pc.points, "hard_fraction": pc.hard_fraction, "plan_seconds": pc.plan_seconds,
               "simplify_seconds": pc.simplify_seconds, "seed": seed, "version": 1}
    if pc.clearance > 0 and which != "tight":  # only then, so the paper's pools (clearance 0) keep their key
        payload["clearance"] = pc.clearance
        if pc.clearance_fallback:
            payload["clearance_fallback"] = True
    if pc.plan_checks > 0:  # work budgets: the time budgets do not enter the pool
        del payload["plan_seconds"], payload["simplify_seconds"]
        payload["plan_checks"], payload["simplify_checks"] = pc.plan_checks, pc.simplify_checks
    return payload


def build_pools(cfg: Manipulator6DRun, which: str, n_pos: int, n_neg: int, scene: SphereScene | None = None,
                index: int = 0):
    """(positives (n_pos, K+1, 6), negatives (n_neg, K+1, 6), info) of the run's scene (or of training
    scene ``index``, ``scene``), cached.  ``which``: "train", "eval", or "tight" (positives planned
    without the clearance, for ``tight_positives``; n_neg = 0)."""
    pc = cfg.paths
    checker = ArmCollision(scene or run_scene(cfg))
    payload = pool_payload(cfg, which, n_pos, n_neg, scene, index)
    seed = payload["seed"]
    clearance = payload.get("clearance", 0.0)

    def build():
        import time

        rng = np.random.default_rng(seed)
        t0 = time.perf_counter()
        neg = colliding_lines(checker, rng, n_neg, pc.points) if n_neg else np.zeros((0, pc.points, 6))
        t_neg = time.perf_counter() - t0
        pos, st = rrt_positives_fresh(checker, rng, n_pos, points=pc.points, hard_fraction=pc.hard_fraction,
                                      plan_seconds=pc.plan_seconds, simplify_seconds=pc.simplify_seconds,
                                      seed=seed % (2**31), clearance=clearance, plan_checks=pc.plan_checks,
                                      simplify_checks=pc.simplify_checks,
                                      clearance_fallback=bool(payload.get("clearance_fallback")))
        info = {"neg_seconds": t_neg, "pos_seconds": st.seconds, "pos_queries": st.queries,
                "pos_unsolved": st.unsolved}
        if payload.get("clearance_fallback"):
            info["pos_fallback"] = st.fallback
        return {"pos": pos, "neg": neg}, info

    name = f"pools-{which}" if index == 0 else f"pools-{which}-scene{index}"
    arrays, info = cached_arrays(pc.pool_dir, name, payload, build)
    return torch.from_numpy(arrays["pos"]), torch.from_numpy(arrays["neg"]), info


class Manipulator6DTask(PooledTask):
    def __init__(self, cfg: Manipulator6DRun):
        self.cfg = cfg
        pc = cfg.paths
        self.scenes = training_scenes(cfg)
        self.scene_obj = self.scenes[0]
        # per training scene: (positives, negatives, grid); one scene (the paper): the whole pools
        self.pools = []
        infos = []
        for k, (scene, n_pos, n_neg) in enumerate(zip(self.scenes, scene_shares(pc.n_pos, cfg.scenes),
                                                      scene_shares(pc.n_neg, cfg.scenes))):
            pos, neg, info = build_pools(cfg, "train", n_pos, n_neg, scene, k)
            t = round(pc.tight_positives * n_pos) if pc.clearance > 0 else 0
            if t:  # the last t positives from the scene's tight pool (planned without the clearance)
                tight, _, tinfo = build_pools(cfg, "tight", t, 0, scene, k)
                pos = torch.cat([pos[:n_pos - t], tight])
                info = {**info, "tight_positives": t, "tight_pos_seconds": tinfo.get("pos_seconds")}
            m = round(pc.perturbed_negatives * n_neg)
            if m:  # made from the (cached) positives on every start: seeded, cheap, not cached
                rng = np.random.default_rng([pc.pool_seed, 3] if k == 0 else [pc.pool_seed, 3, k])
                bent = perturbed_negatives(ArmCollision(scene), pos.numpy(), rng, m, pc.perturb_sigma,
                                           max_depth=pc.graze_depth or math.inf)
                neg = torch.cat([neg[:n_neg - m], torch.from_numpy(bent)])
                info = {**info, "perturbed_negatives": m}
            self.pools.append((pos, neg, scene_grid(scene, cfg.field)))
            infos.append(info)
        self.pool_pos, self.pool_neg, self.grid = self.pools[0]
        self.pool_info = infos[0] if cfg.scenes == 1 else {"scenes": infos}
        self.eval_pos, self.eval_neg, self.eval_info = build_pools(cfg, "eval", pc.eval_pos, pc.eval_neg)
        self.batch_sizes = (pc.batch_pos, pc.batch_neg)
        # the planner's failures (paths.mine_every > 0): (M, K+1, 6), the newest mine_max, oldest first,
        # and the training scene each belongs to, (M,) int64
        self.mined = torch.zeros((0, pc.points, 6), dtype=torch.float64)
        self.mined_scene = torch.zeros(0, dtype=torch.int64)

    @property
    def mining(self) -> bool:
        return self.cfg.paths.mine_every > 0

    def batch(self, gen: torch.Generator) -> tuple[torch.Tensor, ...]:
        """Positives (batch_pos, K+1, 6) and negatives (batch_neg, K+1, 6), without replacement.
        Without mined negatives, the paper's draw (``PooledTask.batch``), generator use included.
        With them: mine_share = s > 0 takes m = min(round(s·batch_neg), M) negatives from the M
        mined and batch_neg − m from the pool; s = 0 draws from the pool and the mined together.
        With several training scenes: (pos, neg, grid) of one scene, drawn uniformly by ``gen``, with
        the negatives mined on that scene."""
        if len(self.pools) > 1:
            k = int(torch.randint(len(self.pools), (1,), generator=gen))
            pos, neg, grid = self.pools[k]
            mined = self.mined[self.mined_scene == k]
            if not len(mined):
                return (*draw_from_pools(pos, neg, *self.batch_sizes, gen), grid)
            return (*self._with_mined(pos, neg, mined, gen), grid)
        if not len(self.mined):
            return super().batch(gen)
        return self._with_mined(self.pool_pos, self.pool_neg, self.mined, gen)

    def _with_mined(self, pos: torch.Tensor, neg: torch.Tensor, mined: torch.Tensor,
                    gen: torch.Generator) -> tuple[torch.Tensor, torch.Tensor]:
        n_pos, n_neg = self.batch_sizes
        share = self.cfg.paths.mine_share
        if share == 0:
            return draw_from_pools(pos, torch.cat([neg, mined]), n_pos, n_neg, gen)
        m = min(round(share * n_neg), len(mined))
        pos, neg = draw_from_pools(pos, neg, n_pos, n_neg - m, gen)
        return pos, torch.cat([neg, mined[torch.randperm(len(mined), generator=gen)[:m]]])

    def on_epoch(self, epoch: int, field) -> dict[str, float] | None:
        """Every mine_every epochs (the loop calls this after each epoch's step): plan mine_queries
        training-scene queries with ``field`` (``robotics.manipulator6d.mining``; several scenes: spread
        over them, ``scene_counts``), add the colliding plans to ``mined`` (keeping the newest mine_max)
        and return the round's metrics; else None."""
        pc = self.cfg.paths
        if not self.mining or epoch % pc.mine_every:
            return None
        dev = next(field.parameters()).device
        counts = scene_counts(epoch // pc.mine_every - 1, pc.mine_queries, len(self.pools))
        params = [p for p in field.parameters() if p.requires_grad]
        for p in params:  # refinement differentiates the path only: no graph through the weights
            p.requires_grad_(False)
        rounds = []
        try:
            for k, count in enumerate(counts):
                if count:
                    rounds.append((k, self._mine_scene(field, dev, k, epoch, count)))
        finally:
            for p in params:
                p.requires_grad_(True)
        found = [r.paths for _, r in rounds]
        scene = [torch.full((len(r.paths),), k, dtype=torch.int64) for k, r in rounds]
        self.mined = torch.cat([self.mined, *found])[-pc.mine_max:]
        self.mined_scene = torch.cat([self.mined_scene, *scene])[-pc.mine_max:]
        whole = MiningRound(torch.cat([self.mined[:0], *found]), sum(r.queries for _, r in rounds),
                            sum(r.failed for _, r in rounds), sum(r.seconds for _, r in rounds))
        return {**whole.metrics(), "mined_total": float(len(self.mined))}

    def _mine_scene(self, field, dev: torch.device, k: int, epoch: int, count: int):
        """One scene's share of a mining round: ``count`` of its queries planned with ``field``."""
        pc = self.cfg.paths
        pos, _, grid = self.pools[k]
        checker = ArmCollision(self.scenes[k])
        fmap = field.encode(grid.to(dev))

        def metric(x: torch.Tensor) -> torch.Tensor:
            return field(x.to(dev), fmap).to("cpu", torch.float64)

        queries = mining_queries(checker, pos, self.cfg.train.seed, epoch, count, scene=k)
        return mine_failures(metric, checker, queries, pc.points, PlanConfig(refine=pc.mine_refine))

    def state_dict(self) -> dict | None:
        """What mining changed, for the checkpoint: {"mined": (M, K+1, 6) float64, "mined_scene": (M,)
        int64, the training scene of each}; None without mining."""
        return {"mined": self.mined.clone(), "mined_scene": self.mined_scene.clone()} if self.mining else None

    def load_state_dict(self, state: dict) -> None:
        """Restore ``state_dict()``'s mined negatives (a resumed run; a state without "mined_scene",
        written before mining spread over scenes, has them all on the first)."""
        mined = state.get("mined")
        shape = tuple(self.mined.shape[1:])
        if not isinstance(mined, torch.Tensor) or mined.dim() != 3 or tuple(mined.shape[1:]) != shape:
            raise ValueError(f"the task state's mined negatives must be a (M, {shape[0]}, {shape[1]}) tensor")
        scene = state.get("mined_scene", torch.zeros(len(mined), dtype=torch.int64))
        if (not isinstance(scene, torch.Tensor) or tuple(scene.shape) != (len(mined),)
                or (len(scene) and not 0 <= int(scene.min()) <= int(scene.max()) < len(self.pools))):
            raise ValueError(f"the task state's mined_scene must be a ({len(mined)},) tensor of training "
                             f"scene indices below {len(self.pools)}")
        self.mined = mined.to(torch.float64).clone()
        self.mined_scene = scene.to(torch.int64).clone()
