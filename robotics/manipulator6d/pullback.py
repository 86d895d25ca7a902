"""The pull-back readout of the 6D regime (``field.readout=pullback``): the joint-space metric is the
pull-back of a workspace metric through the arm's readout points,

    G(q) = Σ_k J_k(q)ᵀ g(p_k(q)) J_k(q) + ε·I₆,      J_k = ∂p_k/∂q: (3, 6),   ε = 0.05,

where p_k(q) are the P = 11 readout points of ``arm_points`` (forward kinematics) and g is a
Riemannian metric field on the workspace built as the paper builds every metric, in 3D: the CNN's
feature map f read at p (trilinear) ⊕ PE(p/0.75) → MLP → 6 coefficients of the Sym(3) basis →
H(p) → uniform Cartan clamp → E = exp(H̃) → g = E E (η = I₃, eigenvalue floor 0.05).

Why: the cost of a joint velocity q̇ is Σ_k ṗ_kᵀ g(p_k) ṗ_k, the workspace cost of how it moves the
arm's points, so a configuration is expensive exactly where a point of the arm sits in an expensive
part of the workspace; g depends only on the local scene around p, which is what transfers to
scenes never seen.  G ⪰ ε·I (each term is positive semidefinite) keeps it a metric where the
Jacobians lose rank.

Tabulated (``PullbackField.tabulated``, a planner option): g depends only on the workspace point
and the scene, so for planning it can be tabulated once per scene (``lorentz.field.tabulated``: a
fine table over the voxel box, where the obstacles are, and a coarser one over the arm's reach)
and read by trilinear interpolation of its components, which keeps it positive-definite; the
planner's field call is then the kinematics, 8 reads a point and the products J_kᵀ g J_k.

Shapes: q (..., 6) → G (..., 6, 6) float64; the network (CNN, MLP) runs in ``network_dtype``, the
assembly in float64.  J is the closed form of the revolute chain (z_{i−1} × (p − o_{i−1}), tested
against forward-mode products of the kinematics), so G is
differentiable in q (∂G/∂q for the geodesic refinement) and in the weights.
"""

from __future__ import annotations

from typing import NamedTuple

import torch
import torch.nn as nn

from lorentz.field.encoders import FourierEncoding, GridCNN, mlp, multilinear_interpolate
from lorentz.field.metric_field import DTYPES, FieldConfig
from lorentz.field.tabulated import TableStack, TabulatedMetric
from lorentz.geometry.contract import dot, last_sum
from lorentz.geometry.basis import assemble, positive_trace, sym_dim
from lorentz.geometry.metric import MIN_EIGENVALUE, clamped_metric
from lorentz.geometry.signature import from_name

from robotics.manipulator6d.link_motion import LinkPoints, subdivided_links

WORKSPACE_DIM = 3


class PullbackSample(NamedTuple):
    G: torch.Tensor  # (..., 6, 6) the joint-space metric
    g: torch.Tensor  # (..., P, 3, 3) the workspace metric at the readout points
    J: torch.Tensor  # (..., P, 3, 6) the readout points' Jacobians
    points: torch.Tensor  # (..., P, 3) the readout points


class PullbackReadout(nn.Module):
    """What a workspace point reads: f(p) ⊕ PE(p/scale): (..., P, 3) → (..., P, feature_dim + 3(1+2F))."""

    def __init__(self, cfg: FieldConfig):
        super().__init__()
        if len(cfg.grid_shape) != WORKSPACE_DIM:
            raise ValueError("the pull-back readout needs a 3-axis workspace grid")
        self.lo, self.hi = cfg.box
        self.scale = max(abs(self.lo), abs(self.hi))
        self.pe = FourierEncoding(WORKSPACE_DIM, cfg.pe_frequencies)
        self.out_dim = cfg.feature_dim + self.pe.out_dim

    def forward(self, fmap: torch.Tensor, p: torch.Tensor) -> torch.Tensor:
        p = p.to(fmap.dtype)
        return torch.cat([multilinear_interpolate(fmap, p, self.lo, self.hi), self.pe(p / self.scale)], dim=-1)


class PullbackField(nn.Module):
    """G(q) = Σ_k J_kᵀ g(p_k) J_k + ε·I of a workspace metric field g (module docstring)."""

    def __init__(self, cfg: FieldConfig, scene: torch.Tensor, points, point_jacobians=None, reach=None, motion=None):
        """points: q (..., 6) → readout points (..., P, 3), differentiable (the arm's kinematics);
        point_jacobians: q (B, 6) → (points (B, P, 3), ∂p/∂q (B, P, 3, 6)) in closed form, or None
        for forward-mode products of ``points``; reach: (lo, hi), a box holding every readout point
        of every configuration (what ``tabulated`` covers), or None; motion: the points' J v and Jᵀ w
        without J (``robotics.manipulator6d.link_motion.LinkPoints``: ``frames``, ``velocities``,
        ``forces``), which the tabulated metric's ``quadratic_form`` uses, or None."""
        super().__init__()
        if cfg.signature != "riemannian":
            raise ValueError("a pull-back metric is Riemannian")
        self.cfg = cfg
        self.sig = from_name(cfg.signature, cfg.n)
        self.workspace_sig = from_name("riemannian", WORKSPACE_DIM)
        self.points, self.point_jacobians, self.reach, self.motion = points, point_jacobians, reach, motion
        ndt = DTYPES[cfg.network_dtype]
        self.encoder = GridCNN(WORKSPACE_DIM, cfg.grid_channels, cfg.cnn_hidden, cfg.feature_dim, cfg.cnn_layers).to(ndt)
        self.readout = PullbackReadout(cfg).to(ndt)
        self.head = mlp(self.readout.out_dim, cfg.mlp_hidden, sym_dim(WORKSPACE_DIM), cfg.mlp_layers).to(ndt)
        self.register_buffer("scene", scene.to(ndt))

    @property
    def network_dtype(self) -> torch.dtype:
        return DTYPES[self.cfg.network_dtype]

    def encode(self, scene: torch.Tensor | None = None) -> torch.Tensor:
        """Feature map (feature_dim, N, N, N) of a voxel scene (default: the field's own)."""
        return self.encoder(self.scene if scene is None else scene.to(self.network_dtype))

    def workspace_metric(self, p: torch.Tensor, fmap: torch.Tensor, closed_form_3x3: bool | None = None,
                         power: float = 1.0) -> torch.Tensor:
        """g: (..., 3, 3) float64 at workspace points p: (..., 3); ``closed_form_3x3``: which
        eigendecomposition the Cartan exponential takes (``clamped_metric``, ``cartan_exp``; None: their default).

        ``power`` = k (a planner's option, ``PlanConfig.workspace_power``): g^k = exp(2kH̃), the clamped
        log-spectrum stretched by k, so that the cost of the workspace near an obstacle rises k times as
        steeply against free space.  Exact at no cost: the clamp's factor c = tanh(s/L)/(s/L) depends on
        s/L only, so (kH)~ = k·H̃ for the bound k·L; the eigenvalue floor 0.05 applies to g^k."""
        t = positive_trace(self.head(self.readout(fmap, p)).to(torch.float64))
        H = assemble(t, WORKSPACE_DIM)
        L = self.cfg.clamp.scale(p.to(torch.float64).norm(dim=-1))
        if power != 1:
            H, L = power * H, power * L
        return clamped_metric(H, L, self.workspace_sig, closed_form_3x3)[0]

    def jacobians(self, q: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """(points (B, P, 3), J (B, P, 3, n)) of configurations q: (B, n), float64: one forward-mode
        product per joint, all in one batched ``torch.func.jvp`` (faster here than ``vmap(jacfwd)``), so
        J is exact and differentiable in q.  The closed form, where the field was given one."""
        if self.point_jacobians is not None:
            return self.point_jacobians(q)
        B, n = q.shape
        eye = torch.eye(n, dtype=q.dtype, device=q.device)
        # the n tangent directions in one batched product: rows a·B … (a+1)·B − 1 carry e_a
        p, tangents = torch.func.jvp(self.points, (q.repeat(n, 1),), (eye.repeat_interleave(B, dim=0),))
        return p[:B], tangents.reshape(n, B, *tangents.shape[1:]).movedim(0, -1)

    def evaluate(self, x: torch.Tensor, fmap: torch.Tensor | None = None, power: float = 1.0) -> PullbackSample:
        """G, g, J and the points at x: (..., 6); ``power``: the pull-back of g^power (``workspace_metric``)."""
        if x.shape[-1] != self.cfg.n:
            raise ValueError(f"points must have {self.cfg.n} coordinates, got shape {tuple(x.shape)}")
        if fmap is None:
            fmap = self.encode()
        batch = x.shape[:-1]
        q = x.reshape(-1, self.cfg.n).to(torch.float64)
        p, J = self.jacobians(q)
        g = self.workspace_metric(p, fmap, power=power)
        G = pullback_metric(J, g)
        P = p.shape[-2]
        return PullbackSample(G.reshape(*batch, self.cfg.n, self.cfg.n), g.reshape(*batch, P, 3, 3),
                              J.reshape(*batch, P, 3, self.cfg.n), p.reshape(*batch, P, 3))

    def forward(self, x: torch.Tensor, fmap: torch.Tensor | None = None, power: float = 1.0) -> torch.Tensor:
        """G(x): (..., 6, 6) float64 (of g^power, ``workspace_metric``)."""
        return self.evaluate(x, fmap, power).G

    def tabulated(self, fmap: torch.Tensor, nodes: int, outer_spacing: float, log_scale: bool = False,
                  power: float = 1.0, density: int = 1, compiled: bool = True) -> "TabulatedPullback":
        """The pull-back of g tabulated for one scene's feature map: ``nodes`` per axis over the voxel
        box and a spacing of ``outer_spacing`` (m) over ``reach`` (module doc); ``log_scale``: g's scale
        read geometrically (``lorentz.field.tabulated``); ``power``: g^power tabulated (``workspace_metric``);
        ``density`` = m > 1: pulled back through m times as many points on each link, each of weight 1/m
        (``subdivided_links``; needs the field's ``motion``), the same sum along the links on a finer partition,
        so that a sphere between two of the field's points is seen; ``compiled``: the quadratic form by the compiled
        loop (``TabulatedPullback``)."""
        if density != 1 and self.motion is None:
            raise ValueError("a denser pull-back needs the field's points on links (motion)")
        if self.reach is None:
            raise ValueError("tabulating the pull-back needs the field's reach (a box holding every readout point)")
        if nodes < 2 or not outer_spacing > 0:
            raise ValueError(f"a table needs nodes >= 2 and a spacing > 0, not {nodes} and {outer_spacing}")
        lo, hi = torch.tensor(self.reach[0], dtype=torch.float64), torch.tensor(self.reach[1], dtype=torch.float64)
        outer = [int(torch.ceil((b - a) / outer_spacing)) + 1 for a, b in zip(lo, hi)]
        box = self.cfg.box

        def g(p: torch.Tensor) -> torch.Tensor:  # the closed-form 3×3 eigh: a third of LAPACK's time here
            return self.workspace_metric(p, fmap, closed_form_3x3=True, power=power)

        with torch.no_grad():
            fine = TabulatedMetric.of(g, [box[0]] * WORKSPACE_DIM, [box[1]] * WORKSPACE_DIM, [nodes] * WORKSPACE_DIM,
                                      dtype=self.network_dtype, log_scale=log_scale)
            coarse = TabulatedMetric.of(g, lo, hi, outer, dtype=self.network_dtype, log_scale=log_scale)
        table = TableStack([fine, coarse])
        if density == 1:
            return TabulatedPullback(self, table, compiled=compiled)
        links, weights = subdivided_links(self.motion.links, density)
        return TabulatedPullback(self, table, LinkPoints(self.motion.arm, links), weights, compiled)


def pullback_metric(J: torch.Tensor, g: torch.Tensor) -> torch.Tensor:
    """G = Σ_k J_kᵀ g_k J_k + ε·I: (B, n, n) of J (B, P, 3, n) and g (B, P, 3, 3); the sum over the
    points and axes as one product (B, n, 3P) @ (B, 3P, n) of J and g J (2× faster than one einsum)."""
    B, n = J.shape[0], J.shape[-1]
    G = J.reshape(B, -1, n).mT @ (g @ J).reshape(B, -1, n)
    return G + MIN_EIGENVALUE * torch.eye(J.shape[-1], dtype=G.dtype, device=G.device)


class TabulatedPullback:
    """q (..., n) → G (..., n, n) float64: the pull-back of a tabulated workspace metric (a
    ``TableStack``) through the field's readout points; differentiable in q.

    ``quadratic_form(x, v)`` = vᵀ G(x) v and ``power_quadratic_form(x, v, p)`` = vᵀ G(x)^p v without
    forming G, where the field has the
    points' ``motion``: G w = Jᵀ (g (J w)) + ε w by the twist and the wrench of
    ``robotics.manipulator6d.link_motion``, applied ⌊power/2⌋ times, then |w|² (even power) or
    wᵀ G w = Σ_k u_kᵀ g_k u_k + ε|w|², u = J w (odd).

    ``points`` and ``weights`` (P,) (``PullbackField.tabulated``'s ``density``): G = Σ_k w_k J_kᵀ g_k J_k + ε·I
    over those points instead of the field's own (weights 1).

    ``compiled`` (the default): at power 1, with the points' motion and a table of g's components (not
    ``log_scale``), s, ∂s/∂q and ∂s/∂v come from one compiled loop over the configurations
    (``robotics.manipulator6d.compiled_form``), equal to the tensor operations below to rounding; at the planner's
    batches 0.3–0.5× their time.  Otherwise, and with ``compiled=False``, from the tensor operations."""

    def __init__(self, field: PullbackField, table: TableStack, points: LinkPoints | None = None,
                 weights: torch.Tensor | None = None, compiled: bool = True):
        if (points is None) != (weights is None) or (points is not None and weights.shape != (points.count,)):
            raise ValueError("points and their weights (one each) come together")
        self.field, self.table, self.points = field, table, points
        self.motion = field.motion if points is None else points  # the fast forms' twist and wrench, if any
        self.weights = None if weights is None else weights.to(torch.float64)
        self.compiled = None
        if compiled and self.motion is not None and table.d == 3 and not table.tables[0].log_scale:
            from robotics.manipulator6d.compiled_form import form_data  # numba, imported where a table is made
            self.compiled = form_data(self.motion.arm, self.motion.weights, self.motion.bodies, self.weights, table,
                                      MIN_EIGENVALUE)

    def _weighted(self, g: torch.Tensor) -> torch.Tensor:
        """g (..., P, 3, 3) times each point's weight."""
        return g if self.weights is None else g * self.weights[:, None, None]

    def _jacobians(self, q: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        return self.field.jacobians(q) if self.points is None else self.points.jacobians(q)

    def _flat(self, x: torch.Tensor) -> torch.Tensor:
        n = self.field.cfg.n
        if x.shape[-1] != n:
            raise ValueError(f"points must have {n} coordinates, got shape {tuple(x.shape)}")
        return x.reshape(-1, n).to(torch.float64)

    def __call__(self, x: torch.Tensor) -> torch.Tensor:
        n = self.field.cfg.n
        p, J = self._jacobians(self._flat(x))
        return pullback_metric(J, self._weighted(self.table(p))).reshape(*x.shape[:-1], n, n)

    def quadratic_form(self, x: torch.Tensor, v: torch.Tensor) -> torch.Tensor:
        """vᵀ G(x) v: (...,) float64 of x, v (..., n)."""
        return self.power_quadratic_form(x, v, 1)

    def power_quadratic_form(self, x: torch.Tensor, v: torch.Tensor, power: int) -> torch.Tensor:
        """vᵀ G(x)^power v: (...,) float64 of x, v (..., n); power an integer ≥ 1 (class doc)."""
        if isinstance(power, bool) or not isinstance(power, int) or power < 1:
            raise ValueError(f"power must be an integer >= 1, not {power!r}")
        if self.motion is None:  # no twist for these points: through G itself
            G = torch.linalg.matrix_power(self(x), power)
            return torch.einsum("...i,...ij,...j->...", v, G, v)
        q, w = self._flat(x), v.reshape(-1, self.field.cfg.n).to(torch.float64)
        if torch.is_grad_enabled() and (q.requires_grad or w.requires_grad):
            return _PowerQuadraticForm.apply(q, w, self, power).reshape(x.shape[:-1])
        return self._form(q, w, power, gradient=False)[0].reshape(x.shape[:-1])

    def _form(self, q: torch.Tensor, v: torch.Tensor, power: int, gradient: bool):
        """(s = vᵀ G^p v (B,), ∂s/∂q (B, n), ∂s/∂v (B, n)) of q, v (B, n), the derivatives None without
        ``gradient``.  ∂s/∂v = 2 G^p v; ∂s/∂q_j = Σ_{r<p} w_rᵀ (∂_j G) w_{p−1−r} with w_r = G^r v, and for
        fixed a, b

            aᵀ (∂_j G) b = Σ_k ⟨∂_j(J_k a), g_k J_k b⟩ + ⟨∂_j(J_k b), g_k J_k a⟩ + (J_k a)ᵀ (∂_j g_k) (J_k b),

        the first two the kinematics' second derivative (``LinkPoints.velocity_gradient``), the last the
        table's gradient along J_k e_j (``TableStack.metric_and_gradient``, then a wrench)."""
        if power == 1 and self.compiled is not None:
            from robotics.manipulator6d.compiled_form import quadratic_forms
            return quadratic_forms(self.compiled, q, v, gradient)
        motion = self.motion
        frames = motion.frames(q)
        if gradient:
            g, dg = self.table.metric_and_gradient(frames.points.reshape(-1, 3))
            g, dg = g.reshape(*frames.points.shape, 3), dg.reshape(*frames.points.shape, 3, 3)
            if self.weights is not None:
                g, dg = self._weighted(g), dg * self.weights[:, None, None, None]
        else:
            g = self._weighted(self.table(frames.points))  # (B, P, 3, 3)

        def g_times(u: torch.Tensor) -> torch.Tensor:
            return last_sum(g * u.unsqueeze(-2))

        if not gradient:
            w = v
            for _ in range(power // 2):
                w = motion.forces(frames, g_times(motion.velocities(frames, w))) + MIN_EIGENVALUE * w
            if power % 2 == 0:
                return dot(w, w), None, None
            u = motion.velocities(frames, w)
            return last_sum(u * g_times(u), 2) + MIN_EIGENVALUE * dot(w, w), None, None
        ws, us, ys = [v], [], []  # w_r = G^r v, u_r = J w_r, y_r = g u_r
        for _ in range(power):
            us.append(motion.velocities(frames, ws[-1]))
            ys.append(g_times(us[-1]))
            ws.append(motion.forces(frames, ys[-1]) + MIN_EIGENVALUE * ws[-1])
        dq = torch.zeros_like(q)
        for r in range(power):
            t = power - 1 - r
            if t < r:
                break
            outer = us[r].unsqueeze(-1) * us[t].unsqueeze(-2)  # (B, P, 3, 3)
            if t == r:  # the two kinematic terms are one
                kinematic = 2 * motion.velocity_gradient(frames, ws[r], ys[r], us[r])
            else:  # the two in one call
                kinematic = motion.velocity_gradient(frames, torch.stack([ws[r], ws[t]]), torch.stack([ys[t], ys[r]]),
                                                     torch.stack([us[r], us[t]])).sum(0)
            term = kinematic + motion.forces(frames, last_sum(dg * outer.unsqueeze(-3), 2))
            dq = dq + (term if t == r else 2 * term)  # the pair (r, t) and (t, r) alike: ∂G is symmetric
        return dot(v, ws[power]), dq, 2 * ws[power]


class _PowerQuadraticForm(torch.autograd.Function):
    """s = vᵀ G(q)^p v of a ``TabulatedPullback`` with its derivatives written out (``_form``): (q, v) (B, n)
    → (B,), differentiable in q and v."""

    @staticmethod
    def forward(ctx, q: torch.Tensor, v: torch.Tensor, metric: TabulatedPullback, power: int) -> torch.Tensor:
        s, dq, dv = metric._form(q, v, power, gradient=True)
        ctx.save_for_backward(dq, dv)
        return s

    @staticmethod
    def backward(ctx, grad_s: torch.Tensor):
        dq, dv = ctx.saved_tensors
        return grad_s[:, None] * dq, grad_s[:, None] * dv, None, None
