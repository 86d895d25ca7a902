"""lorentz.viz.html: the one page writer, its stylesheet and its PNG embedding."""

from __future__ import annotations

import re

import numpy as np
from matplotlib.figure import Figure

from figure_checks import colours, drawn_share, png_rgb
from lorentz.viz import html as H


def _figure() -> Figure:
    fig = Figure(figsize=(4, 3))
    ax = fig.subplots()
    x = np.linspace(0, 1, 50)
    ax.plot(x, x**2, color="tab:red", label="x²")
    ax.set_title("a curve")
    return fig


def test_figure_is_embedded_with_its_content():
    fig = _figure()
    assert len(fig.axes) == 1 and len(fig.axes[0].lines) == 1
    tag = H.img(fig, 'curve "q" <b>')
    src = re.search(r'src="([^"]+)"', tag).group(1)
    assert 'alt="curve &quot;q&quot; &lt;b&gt;"' in tag and src == H.png_data_uri(fig)
    rgb = png_rgb(src)
    assert rgb.shape[0] > 100 and rgb.shape[1] > 100
    assert 0.01 < drawn_share(src) < 0.5 and colours(src) > 20  # axes, text and a line on white
    red = (rgb[..., 0] > 180) & (rgb[..., 1] < 80) & (rgb[..., 2] < 80)
    assert red.sum() > 50  # the red series is drawn


def test_page_escapes_title_and_holds_one_stylesheet(tmp_path):
    text = H.page("<t> & co", ["<p>one</p>", "<p>two</p>"], footer="made <here>")
    assert text.startswith("<!doctype html>") and text.count("<style>") == 1 and H.CSS in text
    assert "<title>&lt;t&gt; &amp; co</title>" in text and "made &lt;here&gt;" in text
    assert text.index("<p>one</p>") < text.index("<p>two</p>") < text.index("</main>")
    target = H.write_page(tmp_path / "p.html", "x", ["<p>a</p>"])
    assert target.read_text() == H.page("x", ["<p>a</p>"]) and list(tmp_path.iterdir()) == [target]


def test_png_file_is_embedded(tmp_path):
    path = tmp_path / "f.png"
    _figure().savefig(path, format="png")
    tag = H.img_file(path)
    assert 'alt="f.png"' in tag
    src = re.search(r'src="([^"]+)"', tag).group(1)
    np.testing.assert_array_equal(png_rgb(src), png_rgb(path))


def test_log_axes_label_their_ticks_in_plain_text():
    """``log_scale`` keeps matplotlib's choice of labelled ticks but writes them without mathtext:
    every label of a log and of a symlog axis is ``power_label`` of its tick (no "$"), and
    power_label writes 10⁻³, −10⁴, 2×10³, 0 and 0.25 as such."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    from lorentz.viz.figures import figure, log_scale, power_label

    assert [power_label(x) for x in (0.0, 1.0, 1e-3, -1e4, 2e3, 0.25)] == ["0", "10⁰", "10⁻³", "−10⁴", "2×10³", "0.25"]
    for kind, ys, kw in (("log", [1e-3, 1e4], {}), ("symlog", [-1e3, 1e5], {"linthresh": 0.05})):
        fig = figure()
        FigureCanvasAgg(fig)
        ax = fig.add_subplot()
        ax.plot([0, 1], ys)
        log_scale(ax, kind, **kw)
        fig.canvas.draw()
        labels = [(t.get_text(), t.get_position()[1]) for t in ax.get_yticklabels() if t.get_text()]
        assert len(labels) >= 3, kind
        assert all(text == power_label(y) and "$" not in text for text, y in labels), labels
