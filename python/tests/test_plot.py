"""prt_energy.plot: matplotlib figures of a result and of the loss map."""

import builtins
import importlib
import sys

import matplotlib

matplotlib.use("Agg")

import pytest  # noqa: E402

import prt_energy as pe  # noqa: E402


def straight_result():
    route = pe.Route.from_elements([{"type": "line", "length_m": 500}], id="straight-500", max_speed_mps=10)
    return pe.evaluate(route)


@pytest.mark.parametrize("kind", ["speed", "power", "traction", "curvature", "grade"])
def test_each_kind_is_a_figure_with_labelled_axes(kind):
    from matplotlib.figure import Figure

    fig = straight_result().plot(kind=kind)
    assert isinstance(fig, Figure)
    ax = fig.axes[0]
    assert "(" in ax.get_xlabel() and "(" in ax.get_ylabel(), "axes carry their unit"
    assert "straight-500" in ax.get_title()
    assert ax.lines, "something is drawn"


def test_the_speed_figure_tops_out_at_10_mps():
    fig = straight_result().plot(kind="speed")
    y = fig.axes[0].lines[0].get_ydata()
    assert max(y) == pytest.approx(10.0)


def test_the_traction_figure_has_its_mean():
    result = straight_result()
    fig = result.plot(kind="traction")
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert any(label.startswith("mean") for label in labels)


def test_an_unknown_kind_or_no_trace_is_a_value_error():
    with pytest.raises(ValueError, match="one of"):
        straight_result().plot(kind="nonsense")
    route = pe.Route.from_elements([{"type": "line", "length_m": 50}], id="r")
    with pytest.raises(ValueError, match="no trace"):
        pe.evaluate(route, trace=False).plot()


def test_the_loss_map_has_a_curve_per_radius():
    fig = pe.plot_loss_map()
    m = pe.LossMap.preset("eco-mobility")
    legend = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    radii = [t for t in legend if t == "straight" or t.startswith("R = ")]
    assert len(radii) == len(m.curvatures_per_m)
    assert fig.axes[0].get_xlabel() == "speed v (m/s)"


def test_the_loss_map_draws_its_filled_cells_dashed():
    m = pe.LossMap.preset("eco-mobility")
    given = m.given
    assert given.dtype == bool
    assert given.shape == (len(m.speeds_mps), len(m.curvatures_per_m))
    assert given[0].all(), "the implied row of zeros at 0 m/s counts as given"
    assert not given.all(), "the preset has '-' cells"
    ax = pe.plot_loss_map(m).axes[0]
    speeds = [float(v) for v in m.speeds_mps]
    # each curve's stretches, by (curve colour, start speed): dashed or not
    drawn = {}
    for line in ax.lines:
        xs = list(line.get_xdata())
        for a in xs[:-1]:
            key = (tuple(line.get_color()), speeds.index(a))
            assert key not in drawn, "a stretch is drawn once"
            drawn[key] = line.get_linestyle() == "--"
    colours = sorted({key[0] for key in drawn})
    assert len(colours) == len(m.curvatures_per_m)
    n_dashed = 0
    for colour in colours:
        j = next(j for j, _ in enumerate(m.curvatures_per_m) if _curve_colour(m, j) == colour)
        for i in range(len(speeds) - 1):
            filled = not (given[i, j] and given[i + 1, j])
            assert drawn[(colour, i)] == filled, f"curve {j}, stretch {i}"
            n_dashed += filled
    assert n_dashed > 0
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "filled '-' cell (dashed)" in labels


def _curve_colour(m, j):
    import matplotlib.pyplot as plt

    n = len(m.curvatures_per_m)
    return tuple(plt.get_cmap("viridis")(0.88 * j / max(n - 1, 1)))


def test_without_matplotlib_the_error_says_how_to_install_it(monkeypatch):
    real_import = builtins.__import__

    def no_matplotlib(name, *args, **kwargs):
        if name == "matplotlib" or name.startswith("matplotlib."):
            raise ImportError("No module named 'matplotlib'")
        return real_import(name, *args, **kwargs)

    for name in [n for n in sys.modules if n == "matplotlib" or n.startswith("matplotlib.")]:
        monkeypatch.delitem(sys.modules, name)
    monkeypatch.setattr(builtins, "__import__", no_matplotlib)
    plot = importlib.reload(importlib.import_module("prt_energy.plot"))
    with pytest.raises(ImportError, match=r"pip install 'prt-energy\[plot\]'"):
        plot.plot_loss_map()
    with pytest.raises(ImportError, match="matplotlib"):
        straight_result().plot(kind="speed")
