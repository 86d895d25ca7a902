"""The tabulated pull-back's quadratic form as one compiled loop (robotics.manipulator6d.compiled_form) against
the tensor operations it replaces (TabulatedPullback with compiled=False).

Facts checked, two implementations agreeing: s = vᵀ G v, ∂s/∂q and ∂s/∂v on float64 tables (1e-12 relative to
the largest entry: the same arithmetic up to its order) and on the planner's float32 tables (1e-6: the tensor
path interpolates in float32, the loop widens the nodes to float64), through the field's own points and twice
as many of weight 1/2, with points in the fine table, in the coarse one only and outside both (the faces, no
gradient along an axis outside); without gradient (J v by the twist, not by J's columns) the value is the
gradient call's to 1e-14; a log-scale table and
powers above 1 take the tensor path; a plan on the compiled form chooses the tensor path's path.
"""

import numpy as np
import pytest
import torch

from lorentz.field.tabulated import TableStack, TabulatedMetric
from lorentz.train.config import apply_overrides

from robotics.manipulator6d.link_motion import LinkPoints, subdivided_links
from robotics.manipulator6d.plan import PlanConfig, plan_joint_path
from robotics.manipulator6d.pullback import TabulatedPullback
from robotics.manipulator6d.regime import make_field, manipulator6d

torch.set_num_threads(1)
SMALL_NET = ["field.readout=pullback", "field.grid_shape=8,8,8", "cnn_hidden=4", "feature_dim=4", "mlp_hidden=8",
             "pe_frequencies=1"]


def _field(dtype: str):
    torch.manual_seed(0)
    return make_field(apply_overrides(manipulator6d(), SMALL_NET + [f"field.network_dtype={dtype}"]))


def _forms(metric: TabulatedPullback, q: torch.Tensor, v: torch.Tensor):
    """(s, ∂s/∂q, ∂s/∂v) by autograd through the metric's quadratic form."""
    q, v = q.clone().requires_grad_(True), v.clone().requires_grad_(True)
    s = metric.quadratic_form(q, v)
    return (s.detach(), *torch.autograd.grad(s.sum(), (q, v)))


def _pair(field, table: TableStack, density: int):
    """The same pull-back through the compiled loop and through tensor operations."""
    if density == 1:
        return TabulatedPullback(field, table), TabulatedPullback(field, table, compiled=False)
    links, weights = subdivided_links(field.motion.links, density)
    points = LinkPoints(field.motion.arm, links)
    return (TabulatedPullback(field, table, points, weights),
            TabulatedPullback(field, table, points, weights, compiled=False))


def _small_stack(field, dtype: torch.dtype) -> TableStack:
    """Two tables whose boxes hold only some of the arm's points (the rest read the outer one's faces)."""
    fmap = field.encode()

    def g(p):
        return field.workspace_metric(p, fmap)

    with torch.no_grad():
        inner = TabulatedMetric.of(g, (-0.4, -0.4, 0.2), (0.4, 0.4, 0.9), (7, 6, 5), dtype=dtype)
        outer = TabulatedMetric.of(g, (-0.9, -0.8, 0.0), (0.9, 0.8, 1.4), (9, 8, 10), dtype=dtype)
    return TableStack([inner, outer])


@pytest.mark.parametrize("density", [1, 2], ids=["own points", "density 2"])
@pytest.mark.parametrize("dtype, rtol", [("float64", 1e-12), ("float32", 1e-6)])
def test_the_compiled_form_is_the_tensor_form(density, dtype, rtol):
    field = _field(dtype)
    rng = np.random.default_rng(4)
    q = torch.from_numpy(rng.uniform(-np.pi, np.pi, (400, 6)))
    v = torch.from_numpy(rng.normal(size=(400, 6)))
    with torch.no_grad():
        tables = [field.tabulated(field.encode(), 9, 0.4).table, _small_stack(field, field.network_dtype)]
    for table in tables:
        compiled, tensor = _pair(field, table, density)
        assert compiled.compiled is not None and tensor.compiled is None
        got, want = _forms(compiled, q, v), _forms(tensor, q, v)
        for a, b in zip(got, want):
            torch.testing.assert_close(a, b, rtol=0, atol=rtol * float(b.abs().max()))
        with torch.no_grad():  # without gradient: the value alone, the same as with it
            torch.testing.assert_close(compiled.quadratic_form(q, v), got[0], rtol=1e-14, atol=0)
    # the small stack: some points in the inner table, some in the outer only, some outside both
    p = field.motion.frames(q).points.reshape(-1, 3)
    inner, outer = (t.contains(p) for t in tables[1].tables)
    assert bool(inner.any()) and bool((outer & ~inner).any()) and bool((~outer).any())


def test_a_log_scale_table_and_higher_powers_take_the_tensor_path():
    field = _field("float64")
    with torch.no_grad():
        log_table = field.tabulated(field.encode(), 9, 0.4, log_scale=True)
        linear = field.tabulated(field.encode(), 9, 0.4)
    assert log_table.compiled is None and linear.compiled is not None
    rng = np.random.default_rng(5)
    q, v = torch.from_numpy(rng.uniform(-3, 3, (20, 6))), torch.from_numpy(rng.normal(size=(20, 6)))
    G = linear(q)
    with torch.no_grad():
        want = torch.einsum("bi,bij,bj->b", v, G @ G, v)
        torch.testing.assert_close(linear.power_quadratic_form(q, v, 2), want, rtol=1e-12, atol=0)


def test_a_plan_on_the_compiled_form_is_the_tensor_forms_plan():
    field = _field("float32")
    with torch.no_grad():
        table = field.tabulated(field.encode(), 17, 0.2).table
    compiled, tensor = _pair(field, table, 1)
    cfg = PlanConfig(via=64, via_refine=2, via_legs=3, refine_batched=True, refine_precondition=True, segments=16,
                     iterations=3, refine_levels=1, select_points=128)
    start, goal = np.array([0.3, -0.5, 1.0, 0.2, -0.4, 0.1]), np.array([-1.2, 0.6, -0.8, 1.0, 0.5, -0.7])
    with torch.no_grad():
        a, b = plan_joint_path(compiled, start, goal, cfg), plan_joint_path(tensor, start, goal, cfg)
    assert a.source == b.source and a.refined == b.refined and a.points.shape == b.points.shape
    np.testing.assert_allclose(a.points, b.points, rtol=0, atol=1e-4)
    assert abs(a.cost - b.cost) <= 1e-5 * b.cost
