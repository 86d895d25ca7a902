"""Forward kinematics of the paper's arm: roboticstoolbox's DHRobot, an independent numpy DH
chain, closed-form poses, gradients; the workspace voxel grid; the arm readout."""

import math

import numpy as np
import pytest
import torch

from robotics.manipulator6d.kinematics import DH_A, DH_ALPHA, DH_D, PAPER_ARM, link_points
from robotics.manipulator6d.regime import READOUT_POINTS, arm_points
from robotics.manipulator6d.scene import grid_axis, t1, voxelize

ATOL64 = 1e-12


def numpy_dh_origins(q):
    """Independent standard-DH chain: Rz(θ) Tz(d) Tx(a) Rx(α) as four matrices."""
    T = np.eye(4)
    out = [T[:3, 3].copy()]
    for th, d, a, al in zip(q, DH_D, DH_A, DH_ALPHA):
        Rz = np.array([[math.cos(th), -math.sin(th), 0, 0], [math.sin(th), math.cos(th), 0, 0], [0, 0, 1, 0],
                       [0, 0, 0, 1]])
        Tz = np.eye(4); Tz[2, 3] = d
        Tx = np.eye(4); Tx[0, 3] = a
        Rx = np.array([[1, 0, 0, 0], [0, math.cos(al), -math.sin(al), 0], [0, math.sin(al), math.cos(al), 0],
                       [0, 0, 0, 1]])
        T = T @ Rz @ Tz @ Tx @ Rx
        out.append(T[:3, 3].copy())
    return np.array(out)


def random_q(n, seed=0):
    return torch.from_numpy(np.random.default_rng(seed).uniform(-math.pi, math.pi, (n, 6)))


def test_fk_matches_roboticstoolbox_dhrobot():
    rtb = pytest.importorskip("roboticstoolbox")
    robot = rtb.DHRobot([rtb.RevoluteDH(d=d, a=a, alpha=al) for d, a, al in zip(DH_D, DH_A, DH_ALPHA)])
    q = random_q(25, 1)
    T = PAPER_ARM.transforms(q).numpy()
    for k in range(len(q)):
        ref = robot.fkine_all(q[k].numpy())
        for i in range(7):
            np.testing.assert_allclose(T[k, i], ref[i].A, atol=ATOL64, rtol=0)


def test_fk_matches_independent_numpy_chain_and_closed_forms():
    q = random_q(50, 2)
    o = PAPER_ARM.origins(q).numpy()
    for k in range(len(q)):
        np.testing.assert_allclose(o[k], numpy_dh_origins(q[k].numpy()), atol=ATOL64, rtol=0)
    zero = PAPER_ARM.origins(torch.zeros(6, dtype=torch.float64)).numpy()
    expect = [[0, 0, 0], [0, 0, 0.5], [0.8, 0, 0.5], [1.5, 0, 0.5], [1.5, -0.3, 0.5], [1.5, -0.3, 0.5],
              [1.5, -0.45, 0.5]]
    np.testing.assert_allclose(zero, expect, atol=ATOL64)
    # joint 1 turns the whole arm about z: origins rotate by q1, the shoulder never moves
    q1 = torch.zeros(6, dtype=torch.float64); q1[0] = 0.7
    R = np.array([[math.cos(0.7), -math.sin(0.7), 0], [math.sin(0.7), math.cos(0.7), 0], [0, 0, 1]])
    np.testing.assert_allclose(PAPER_ARM.origins(q1).numpy(), zero @ R.T, atol=ATOL64)
    # link lengths are invariants of q: |o2−o1| = 0.8, |o3−o2| = 0.7, |o4−o3| = 0.3, |o6−o5| = 0.15
    L = np.linalg.norm(np.diff(o, axis=1), axis=-1)
    np.testing.assert_allclose(L, np.broadcast_to([0.5, 0.8, 0.7, 0.3, 0.0, 0.15], L.shape), atol=1e-12)


def test_fk_gradient():
    q = random_q(3, 3).requires_grad_(True)
    assert torch.autograd.gradcheck(lambda x: PAPER_ARM.origins(x), (q,), eps=1e-6, atol=1e-7)


def test_readout_points_lie_on_links():
    q = random_q(10, 4)
    o = PAPER_ARM.origins(q)
    pts = arm_points(q)
    assert pts.shape == (10, READOUT_POINTS, 3)
    np.testing.assert_allclose(pts[:, 3].numpy(), o[:, 2].numpy(), atol=ATOL64)  # upper arm at f = 1: the elbow
    np.testing.assert_allclose(pts[:, -1].numpy(), o[:, 6].numpy(), atol=ATOL64)  # flange tip
    mid = link_points(o, (0.5,), (2,))[:, 0]
    np.testing.assert_allclose(mid.numpy(), (0.5 * (o[:, 2] + o[:, 3])).numpy(), atol=ATOL64)
    # arm_dense: the upper arm and forearm at every eighth, the elbow (upper arm, f = 1) the 8th point
    from robotics.manipulator6d.regime import DENSE_READOUT_LINKS

    dense = arm_points(q, DENSE_READOUT_LINKS)
    assert dense.shape == (10, 19, 3)
    np.testing.assert_allclose(dense[:, 7].numpy(), o[:, 2].numpy(), atol=ATOL64)
    np.testing.assert_allclose(dense[:, -1].numpy(), o[:, 6].numpy(), atol=ATOL64)
    gaps = (dense[:, 1:8] - dense[:, :7]).norm(dim=-1)  # equal steps of 0.8/8 along the upper arm
    np.testing.assert_allclose(gaps.numpy(), 0.1, atol=1e-12)


def test_the_elementwise_chain_is_the_matrix_product():
    """chain_origins (rotation columns carried elementwise) against origins (4×4 products): float64 to
    1e-14, float32 to 1e-5, any batch shape, differentiable (gradcheck); the readout points by one
    weight product against link_points link by link, to float64 rounding."""
    from robotics.manipulator6d.regime import DENSE_READOUT_LINKS, READOUT_LINKS

    q = random_q(64, 5)
    np.testing.assert_allclose(PAPER_ARM.chain_origins(q).numpy(), PAPER_ARM.origins(q).numpy(), rtol=0, atol=1e-14)
    q32 = q.float().reshape(8, 8, 6)
    np.testing.assert_allclose(PAPER_ARM.chain_origins(q32).numpy(), PAPER_ARM.origins(q32).numpy(), rtol=0, atol=1e-5)
    assert PAPER_ARM.chain_origins(q32).shape == (8, 8, 7, 3) and PAPER_ARM.chain_origins(q32).dtype == torch.float32
    qg = random_q(3, 6).requires_grad_(True)
    assert torch.autograd.gradcheck(PAPER_ARM.chain_origins, (qg,), eps=1e-6, atol=1e-7)
    o = PAPER_ARM.origins(q)
    for links in (READOUT_LINKS, DENSE_READOUT_LINKS):
        ref = torch.cat([link_points(o, fr, (k,)) for k, fr in links], dim=-2)
        np.testing.assert_allclose(arm_points(q, links).numpy(), ref.numpy(), rtol=0, atol=1e-14)
    with pytest.raises(ValueError):
        PAPER_ARM.chain_origins(q[:, :5])


def test_voxel_grid_occupancy():
    sc = t1()
    v = voxelize(sc)[0].numpy()
    assert v.shape == (32, 32, 32) and v.min() >= 0 and v.max() <= 1
    ax = grid_axis()
    X = np.stack(np.meshgrid(ax, ax, ax, indexing="ij"), -1)
    h = ax[1] - ax[0]
    d = np.min([np.linalg.norm(X - c, axis=-1) - r for c, r in zip(sc.centers, sc.radii)], axis=0)
    assert np.all(v[d < -h / 2] == 1.0) and np.all(v[d > h / 2] == 0.0)
    # the occupied volume approximates the spheres' volume (the ramp is one voxel wide)
    vol = v.sum() * h**3
    exact = sum(4 / 3 * math.pi * r**3 for r in sc.radii)
    assert abs(vol - exact) / exact < 0.05


def test_voxel_grid_signed_distance_channel():
    """Two channels: the occupancy unchanged (bit for bit) and the signed distance to the nearest
    sphere surface over DISTANCE_SCALE, clipped to [−1, 1]; a node at distance δ from a single sphere
    reads δ/0.25 exactly (float32), and the field's CNN reads both channels."""
    from robotics.manipulator6d.scene import DISTANCE_SCALE, Sphere, SphereScene, scene_grid
    from robotics.manipulator6d.regime import make_field, manipulator6d
    from lorentz.train.config import apply_overrides

    sc = t1()
    one, two = voxelize(sc), voxelize(sc, channels=2)
    assert two.shape == (2, 32, 32, 32) and torch.equal(two[0], one[0])
    ax = grid_axis()
    X = np.stack(np.meshgrid(ax, ax, ax, indexing="ij"), -1)
    d = np.min([np.linalg.norm(X - c, axis=-1) - r for c, r in zip(sc.centers, sc.radii)], axis=0)
    np.testing.assert_allclose(two[1].numpy(), np.clip(d / DISTANCE_SCALE, -1, 1), rtol=0, atol=2e-7)
    assert two[1].min() == -1.0 or d.min() > -DISTANCE_SCALE
    # one sphere at the origin, r = 0.3: a node's reading is its distance to the centre less 0.3
    g = voxelize(SphereScene((Sphere((0.0, 0.0, 0.0), 0.3),)), channels=2)[1].numpy()
    i, k = int(np.argmin(np.abs(ax))), int(np.argmin(np.abs(ax - 0.45)))
    assert abs(g[k, i, i] - (math.sqrt(ax[k] ** 2 + 2 * ax[i] ** 2) - 0.3) / DISTANCE_SCALE) <= 1e-6
    assert g[0, 0, 0] == 1.0 and g[i, i, i] == -1.0  # a corner is far outside, the centre deep inside
    with pytest.raises(ValueError):
        voxelize(sc, channels=3)
    cfg = apply_overrides(manipulator6d(), ["field.grid_channels=2"])
    field = make_field(cfg)
    assert field.encode(scene_grid(sc, cfg.field)).shape[0] == cfg.field.feature_dim
    with pytest.raises(ValueError):
        apply_overrides(manipulator6d(), ["field.grid_channels=3"])


def test_the_dense_arm_readout_reads_the_workspace_at_its_19_points():
    """``field.readout=arm_dense``: the MLP reads 19 points' features (the upper arm and forearm at
    every eighth), exactly the feature map interpolated at ``arm_points(q, DENSE_READOUT_LINKS)``."""
    from lorentz.field.encoders import multilinear_interpolate
    from lorentz.train.config import apply_overrides
    from robotics.manipulator6d.regime import DENSE_READOUT_LINKS, make_field, manipulator6d

    cfg = apply_overrides(manipulator6d(), ["field.readout=arm_dense", "field.grid_shape=8,8,8", "cnn_hidden=4",
                                            "feature_dim=4", "mlp_hidden=8"])
    torch.manual_seed(0)
    field = make_field(cfg)
    assert field.head[0].in_features == 19 * (4 + 3) + field.readout.pe.out_dim
    q = random_q(5, 7)
    with torch.no_grad():
        fmap = field.encode()
        feats = field.readout(fmap, q)
        pts = arm_points(q.to(torch.float64), DENSE_READOUT_LINKS).to(fmap.dtype)
        expected = multilinear_interpolate(fmap, pts, *cfg.field.box)
    torch.testing.assert_close(feats[:, :19 * 4].reshape(5, 19, 4), expected, rtol=0, atol=0)
    assert not torch.equal(feats[:, :11 * 4].reshape(5, 11, 4), multilinear_interpolate(fmap, arm_points(q).float(),
                                                                                         *cfg.field.box))
