"""The Rerun recording of a training run, read back with rerun.chunk.RrdReader.

What was logged is asserted against the run's own history (exact: float64 scalars go into the
file as float64), against the field evaluated directly at the pixel coordinates, and against
closed forms (the profile's r axis, the ellipse equation δᵀGδ = s²)."""

from __future__ import annotations

from dataclasses import dataclass, field as dc_field

import numpy as np
import pytest
import torch

rr = pytest.importorskip("rerun")
from rerun.chunk import RrdReader  # noqa: E402

from lorentz import cli  # noqa: E402
from lorentz.field.metric_field import FieldConfig, MetricField  # noqa: E402
from lorentz.spacetime.paths import PathConfig, ingoing_paths, outgoing_paths  # noqa: E402
from lorentz.spacetime.recorder import SpacetimeRecorder  # noqa: E402
from lorentz.train.loop import TrainConfig, new_state, train  # noqa: E402
from rerun_reader import read_recording  # noqa: E402
from robotics.common.recorder import PlanarRecorder  # noqa: E402

FAST = ["n_pos=24", "n_neg=48", "eval_paths=32", "segments=8", "cnn_hidden=8", "mlp_hidden=16",
        "feature_dim=8"]
REL64 = 1e-12  # float64 values that went through the file unchanged, or the same evaluation repeated
REL_NET = 1e-5  # the same point in a different batch: the float32 network rounds differently


@pytest.fixture(autouse=True)
def _strict_rerun(monkeypatch):
    rr.set_strict_mode(True)  # a logging error raises instead of being swallowed


def _scalars(data, key):
    return [(e, v[0]) for e, v in data[f"/metrics/{key}"]["Scalars:scalars"]]


def _tensor(cell):
    (t,) = cell
    return np.asarray(t["buffer"], dtype=np.float64).reshape(t["shape"])


@pytest.fixture(scope="module")
def btz_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("btz")
    rr.set_strict_mode(True)
    state, ckpt = cli.run_training("btz3d", out, FAST + ["epochs=5"], quiet=True,
                                   options={"rerun": True, "report": False, "rerun_every": 2})
    return state, out / "train.rrd", read_recording(out / "train.rrd")


def test_scalars_are_the_history(btz_run):
    state, path, data = btz_run
    hist = state.history
    assert [e for e, _ in _scalars(data, "loss")] == [1, 2, 3, 4, 5]
    for key in ("loss", "pos_cost", "neg_cost", "eval_pos_cost", "eval_neg_cost", "separation",
                "train_separation", "g_tt_center", "g_tt_far", "clamp_saturation"):
        assert _scalars(data, key) == [(h["epoch"], h[key]) for h in hist if key in h], key
    assert [h["epoch"] for h in hist if "separation" in h] == [5]  # eval_every 10: the last epoch only
    with_h = [(h["epoch"], h["horizon_r"]) for h in hist if np.isfinite(h.get("horizon_r", np.nan))]
    assert _scalars(data, "horizon_r") == with_h if with_h else "/metrics/horizon_r" not in data
    assert data["/metrics/loss"]["SeriesLines:names"][0] == (None, ["causal contrastive loss"])


def test_file_is_closed_with_blueprint(btz_run):
    _, path, _ = btz_run
    reader = RrdReader(path)
    assert len(reader.recordings()) == 1 and reader.recordings()[0].application_id == "lorentz"
    assert len(reader.blueprints()) == 1
    assert len(reader.store()) > 0  # needs the footer written when the recorder closed the file
    cells: dict[str, set] = {"ViewBlueprint:display_name": set(), "ViewBlueprint:class_identifier": set(),
                             "ViewContents:query": set()}
    for chunk in reader.stream(store=reader.blueprints()[0]):
        b = chunk.to_record_batch()
        for col in cells:
            if col in b.schema.names:
                cells[col].update(str(x) for v in b.column(col).to_pylist() if v for x in v)
    assert {"loss", "mean path cost", "G_tt centre / far", "clamp saturation share", "rubber sheet",
            "G_tt(r), t = 0 (median over directions)", "horizon radius"} <= cells["ViewBlueprint:display_name"]
    assert {"TimeSeries", "BarChart", "2D", "3D", "TextDocument"} <= cells["ViewBlueprint:class_identifier"]
    assert "+ /metrics/g_tt_center" in cells["ViewContents:query"]


def test_profile_axis_and_values(btz_run):
    state, _, data = btz_run
    prof = data["/field/profile"]
    assert [e for e, _ in prof["BarChart:values"]] == [0, 2, 4, 5]  # start, every 2, last
    r = _tensor(prof["BarChart:abscissa"][-1][1])
    np.testing.assert_allclose(r, np.linspace(0.0, 0.95, 48), rtol=0, atol=1e-15)
    g = _tensor(prof["BarChart:values"][-1][1])
    last = state.history[-1]
    # the same rays as the training probe: centre and far median agree with the logged metrics
    assert g[0] == pytest.approx(last["g_tt_center"], rel=REL64)
    assert np.median(g[r >= 0.9 - 1e-9]) == pytest.approx(last["g_tt_far"], rel=REL64)  # 3 radii: odd


def test_plane_pixels_are_the_field(btz_run):
    state, _, data = btz_run
    values = _tensor(data["/field/plane/values"]["Tensor:data"][-1][1])
    res = values.shape[0]
    h = 2.0 / res
    field = state.field.eval()
    fmap = field.encode()
    for i, j in [(0, 0), (0, res - 1), (res - 1, 3), (res // 2, res // 3)]:
        x = torch.tensor([0.0, -1.0 + (j + 0.5) * h, 1.0 - (i + 0.5) * h], dtype=torch.float64)
        with torch.no_grad():
            assert values[i, j] == pytest.approx(float(field(x, fmap)[0, 0]), rel=REL_NET)
    (_, img), = data["/field/plane/value"]["Image:format"][-1:]
    assert (img[0]["width"], img[0]["height"]) == (res, res)
    verts = np.asarray(data["/field/surface"]["Mesh3D:vertex_positions"][-1][1])
    assert verts.shape == (res * res, 3) and np.abs(verts[:, 2]).max() == pytest.approx(0.6, rel=1e-6)


def test_paths_in_spacetime(btz_run):
    _, _, data = btz_run
    (_, strips), = data["/paths"]["LineStrips3D:strips"]
    (_, labels), = data["/paths"]["LineStrips3D:labels"]
    assert labels.count("positive") == labels.count("negative") == 6
    for s, lab in zip(strips, labels):
        s = np.asarray(s, dtype=np.float64)  # (x¹, x², t)
        r = np.hypot(s[:, 0], s[:, 1])
        assert np.all(np.diff(s[:, 2]) > 0)  # default time convention 'rising'
        start, end = (r[0], r[-1]) if lab == "positive" else (r[-1], r[0])
        assert start > 0.5 - 1e-6 and end < 0.25 + 1e-6  # ingoing: outer → inner


def test_resume_replays_history(tmp_path):
    out = tmp_path / "run"
    cli.run_training("btz3d", out, FAST + ["epochs=2"], quiet=True, options={"rerun": True})
    state, _ = cli.run_training("btz3d", out, FAST + ["epochs=4"], resume=True, quiet=True, options={"rerun": True})
    data = read_recording(out / "train.rrd")
    assert _scalars(data, "loss") == [(h["epoch"], h["loss"]) for h in state.history]
    assert [e for e, _ in _scalars(data, "loss")] == [1, 2, 3, 4]


def test_switched_off(tmp_path):
    cli.run_training("btz3d", tmp_path, FAST + ["epochs=1"], quiet=True, options={"rerun": False})
    assert not (tmp_path / "train.rrd").exists()


# ---- other signatures: a planar Riemannian field and a 2D spacetime, on the same loop


@dataclass(frozen=True)
class _Run:
    regime: str
    field: FieldConfig
    train: TrainConfig = dc_field(default_factory=lambda: TrainConfig(epochs=2, seed=3, eval_every=1))
    paths: PathConfig = dc_field(default_factory=lambda: PathConfig(n_pos=8, n_neg=8, segments=4))


class _PlaneTask:
    """Straight segments in the plane [−1.5, 1.5]²: positives short, negatives long."""

    def __init__(self, n: int = 2):
        self.n = n

    def scene(self):
        return None

    def batch(self, gen):
        a = 3.0 * torch.rand(8, self.n, generator=gen, dtype=torch.float64) - 1.5
        b = (a + 0.3 * torch.randn(8, self.n, generator=gen, dtype=torch.float64)).clamp(-1.5, 1.5)
        s = torch.linspace(0, 1, 5, dtype=torch.float64).view(1, -1, 1)
        return a.unsqueeze(1) + s * (b - a).unsqueeze(1), a.unsqueeze(1) + s * (-a - a).unsqueeze(1)

    def evaluate(self, field, fmap):
        return {"pass_rate": 0.5}


class _SpacetimeTask:
    def __init__(self, cfg):
        self.cfg = cfg

    def scene(self):
        return None

    def batch(self, gen):
        return (ingoing_paths(8, 2, self.cfg.paths, gen), outgoing_paths(8, 2, self.cfg.paths, gen))

    def evaluate(self, field, fmap):
        return {}


def _small_field(n, signature, box):
    return FieldConfig(n=n, signature=signature, grid_shape=(6,) * n, box=box, feature_dim=4, cnn_hidden=4,
                       mlp_hidden=8, pe_frequencies=2)


def test_riemannian_plane(tmp_path):
    cfg = _Run("plane_test", _small_field(2, "riemannian", (-1.5, 1.5)))
    torch.manual_seed(0)
    state = new_state(cfg, MetricField(cfg.field), torch.device("cpu"))
    path = tmp_path / "train.rrd"
    train(state, _PlaneTask(), [PlanarRecorder(path, cfg, task=_PlaneTask(), resolution=20, ellipses=5)])
    data = read_recording(path)
    assert "/field/profile" not in data  # no time axis: no G_tt(r)
    assert _scalars(data, "pass_rate") == [(1, 0.5), (2, 0.5)]
    field = state.field.eval()
    fmap = field.encode()
    values = _tensor(data["/field/plane/values"]["Tensor:data"][-1][1])
    h = 3.0 / 20
    for i, j in [(0, 0), (19, 7), (10, 19)]:
        x = torch.tensor([-1.5 + (j + 0.5) * h, 1.5 - (i + 0.5) * h], dtype=torch.float64)
        with torch.no_grad():
            assert values[i, j] == pytest.approx(0.5 * float(torch.logdet(field(x, fmap))), rel=REL_NET, abs=1e-6)
    # every ellipse outline solves δᵀ G(c) δ = s² with one s, the largest semi-axis 0.45 of a cell
    strips = np.asarray(data["/field/plane/ellipses"]["LineStrips2D:strips"][-1][1], dtype=np.float64)
    world = np.stack([-1.5 + strips[..., 0] * h, 1.5 - strips[..., 1] * h], -1)  # pixels → world
    ce = -1.5 + (np.arange(5) + 0.5) * 0.6
    centres = np.stack(np.meshgrid(ce, ce[::-1]), -1).reshape(-1, 2)
    with torch.no_grad():
        G = field(torch.from_numpy(centres), fmap).numpy()
    d = world - centres[:, None, :]
    q = np.einsum("kpi,kij,kpj->kp", d, G, d)
    np.testing.assert_allclose(q, q[0, 0], rtol=1e-5)  # strips are stored as float32 pixel coordinates
    semi = np.linalg.norm(d, axis=-1).max()
    assert semi == pytest.approx(0.45 * 0.6, rel=1e-3)
    (_, pix), = data["/field/plane/paths"]["LineStrips2D:strips"]
    assert len(pix) == 12


def test_two_dimensional_spacetime_degrades(tmp_path):
    cfg = _Run("st2_test", _small_field(2, "lorentzian", (-1.0, 1.0)))
    torch.manual_seed(0)
    state = new_state(cfg, MetricField(cfg.field), torch.device("cpu"))
    path = tmp_path / "train.rrd"
    train(state, _SpacetimeTask(cfg), [SpacetimeRecorder(path, cfg, task=_SpacetimeTask(cfg))])
    data = read_recording(path)
    assert "/field/plane/values" not in data  # one spatial axis: no plane
    r = _tensor(data["/field/profile"]["BarChart:abscissa"][-1][1])
    g = _tensor(data["/field/profile"]["BarChart:values"][-1][1])
    field = state.field.eval()
    x = torch.zeros(3, 2, dtype=torch.float64)
    x[:, 1] = torch.tensor([r[5], r[20], r[40]])
    xm = x.clone()
    xm[:, 1] *= -1
    with torch.no_grad():
        G = field(torch.cat([x, xm]), field.encode())[:, 0, 0].numpy()
    # two directions (±x): torch's median of two is the lower one
    np.testing.assert_allclose(g[[5, 20, 40]], np.minimum(G[:3], G[3:]), rtol=REL_NET)
    (_, strips), = data["/paths"]["LineStrips2D:strips"]
    assert len(strips) == 12


# ---- python -m analysis.horizon … --rerun: the analysis recording


def test_analysis_recording_of_btz(tmp_path):
    from analysis.profiles import g_tt_profiles
    from analysis.recording import log_analysis
    from analysis.references import parse_reference
    from analysis.sampled import SampledField, grid_axes, sample_reference

    M = 0.2
    sf = sample_reference(parse_reference(f"btz:M={M}"), grid_axes(3, resolution=34, slices=3))
    G = sf.G.copy()
    G[1, 5, 7] = -G[1, 5, 7]  # an injected signature violation on slice 1: two negative eigenvalues
    sf = SampledField(G, sf.axes, sf.signature, sf.meta)
    prof = g_tt_profiles(sf)
    result = {"verdict": "black_hole", "horizons": prof["horizons"], "per_slice": prof["per_slice"],
              "references": {"fits": [{"model": "btz", "params": {"M": M, "l": 1.0, "inv_l2": 1.0},
                                       "r_range": [0.05, 0.95]}]}}
    path = log_analysis(result, sf, tmp_path / "an.rrd", source=f"btz:M={M}")
    data = read_recording(path, timeline="slice")
    r = _tensor(data["/profile/over_time"]["BarChart:abscissa"][0][1])
    np.testing.assert_array_equal(r, prof["r"])
    over = _tensor(data["/profile/over_time"]["BarChart:values"][0][1])
    np.testing.assert_array_equal(over, prof["g_tt_over_time"])
    # angular medians of G_tt = M − r² in shells of width h: within (r_a − r_b)²/4 ≤ h²/4 of M − r²
    # at the median radius (equal for odd node counts; the mean of the two middle nodes otherwise)
    h = sf.spatial_spacing
    assert np.abs(over - (M - r**2)).max() <= h**2 / 4
    assert [k for k, _ in data["/profile/slice"]["BarChart:values"]] == [0, 1, 2]
    assert [v[0] for _, v in data["/slice/t"]["Scalars:scalars"]] == [-1.0, 0.0, 1.0]
    fit = _tensor(data["/profile/fit/0"]["BarChart:values"][0][1])
    rf = _tensor(data["/profile/fit/0"]["BarChart:abscissa"][0][1])
    np.testing.assert_allclose(fit, M - rf**2, rtol=1e-12)
    for k, cell in data["/maps/negative_eigenvalues"]["Tensor:data"]:
        neg = _tensor(cell)
        expect = np.ones_like(neg)
        if k == 1:  # node (x¹ index 5, x² index 7) in image order: row N2−1−7, column 5
            expect[neg.shape[0] - 1 - 7, 5] = 2
        np.testing.assert_array_equal(neg, expect)
    gtt = _tensor(data["/maps/g_tt_values"]["Tensor:data"][0][1])
    x1, x2 = sf.axes[1], sf.axes[2]
    X1, X2 = np.meshgrid(x1, x2[::-1])  # rows x² descending, columns x¹
    np.testing.assert_allclose(gtt, M - X1**2 - X2**2, rtol=1e-12, atol=1e-15)
    assert np.abs(_tensor(data["/maps/cross_radial"]["Tensor:data"][0][1])).max() == 0.0  # static form: G_ti = 0


def test_the_recording_reuses_the_evaluations_feature_map(tmp_path):
    """At an epoch with a held-out evaluation the recorder draws the field from the evaluation's feature map
    (``TrainState.fmap``) instead of encoding the scene again: 2 epochs, both evaluated and drawn, take 2 training
    encodings, 2 evaluation encodings and the recorder's one at the start, 5 (7 without the reuse)."""
    cfg = _Run("plane_test", _small_field(2, "riemannian", (-1.5, 1.5)))
    torch.manual_seed(0)
    state = new_state(cfg, MetricField(cfg.field), torch.device("cpu"))
    calls = []
    encode = state.field.encode

    def counted(*a, **k):
        calls.append(torch.is_grad_enabled())
        return encode(*a, **k)

    state.field.encode = counted
    train(state, _PlaneTask(), [PlanarRecorder(tmp_path / "train.rrd", cfg, task=_PlaneTask(), resolution=8,
                                               ellipses=2)])
    assert calls == [False, True, False, True, False]  # start; per epoch the step, then the evaluation
    assert state.fmap[0] == 2 and torch.equal(state.fmap[1], encode())
