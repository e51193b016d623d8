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
    assert len(fig.axes[0].lines) == len(m.curvatures_per_m)
    assert fig.axes[0].get_xlabel() == "speed v (m/s)"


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
