"""Figures of a result and of a loss map as matplotlib figures.

matplotlib is an optional extra: ``pip install prt-energy[plot]`` (from a
checkout, ``pip install .[plot]``). Without it these functions raise an
ImportError that says so. The figures follow the CLI's ``prt-energy plot``:
axes labelled with quantity and unit, the Okabe–Ito palette.
"""

from __future__ import annotations

from typing import Any, Optional

#: The Okabe–Ito palette: blue, vermillion, green, orange, purple, sky blue, black.
OKABE_ITO = ["#0072B2", "#D55E00", "#009E73", "#E69F00", "#CC79A7", "#56B4E9", "#000000"]

#: What ``Result.plot(kind=...)`` draws.
KINDS = ("speed", "power", "traction", "curvature", "grade")


def _pyplot() -> Any:
    try:
        import matplotlib.pyplot as plt
    except ImportError as e:
        raise ImportError(
            "prt_energy's plots need matplotlib: pip install 'prt-energy[plot]' "
            "(from a checkout: pip install '.[plot]'), or pip install matplotlib"
        ) from e
    return plt


def plot_result(result: Any, kind: str = "speed") -> Any:
    """A matplotlib Figure of one of ``KINDS`` from ``result``'s trace."""
    if kind not in KINDS:
        raise ValueError(f"kind={kind!r}: one of {', '.join(KINDS)}")
    trace = result.trace
    if trace is None:
        raise ValueError("the result has no trace: evaluate with trace=True to plot it")
    plt = _pyplot()
    summary = result.summary
    fig, ax = plt.subplots(figsize=(9, 5.2))
    route = summary["route_id"]
    s = trace["s_m"]
    if kind == "speed":
        ax.plot(s, trace["speed_mps"], color=OKABE_ITO[0], label="driven speed")
        if "reference_speed_mps" in trace:
            ax.plot(s, trace["reference_speed_mps"], "--", color=OKABE_ITO[1], label="reference speed")
        ax.set(xlabel="s (m)", ylabel="speed v (m/s)", title=f"{route}: driven speed")
        ax.set_ylim(bottom=0)
    elif kind == "power":
        for key, label, c in [
            ("power_kinetic_w", "P_K kinetic", 0),
            ("power_aero_w", "P_V aerodynamic", 3),
            ("power_loss_w", "P_D loss map", 2),
            ("power_grade_w", "P_D grade", 4),
        ]:
            ax.plot(s, trace[key] / 1e3, color=OKABE_ITO[c], label=label)
        ax.set(xlabel="s (m)", ylabel="power (kW)", title=f"{route}: power components")
    elif kind == "traction":
        t = trace["t_s"]
        p_kw = trace["power_traction_w"] / 1e3
        ax.plot(t, p_kw, color=OKABE_ITO[0], label="P_T")
        mean_kw = summary["mean_power_w"] / 1e3
        ax.axhline(mean_kw, linestyle="--", color=OKABE_ITO[1], label=f"mean {mean_kw:.2f} kW")
        i = int(p_kw.argmax())
        ax.plot([t[i]], [p_kw[i]], "o", color=OKABE_ITO[6])
        ax.annotate(f"peak {p_kw[i]:.2f} kW", (t[i], p_kw[i]), xytext=(8, 6), textcoords="offset points")
        ax.set(xlabel="time t (s)", ylabel="traction power P_T (kW)", title=f"{route}: traction power")
    elif kind == "curvature":
        ax.plot(s, trace["curvature_per_m"], color=OKABE_ITO[0], label="curvature")
        ax.set(xlabel="s (m)", ylabel="curvature κ (1/m)", title=f"{route}: curvature")
    else:
        ax.plot(s, trace["grade"] * 100.0, color=OKABE_ITO[0], label="grade")
        ax.set(xlabel="s (m)", ylabel="grade (%)", title=f"{route}: grade")
    ax.grid(True, color="#e6e6e6")
    ax.legend()
    fig.tight_layout()
    return fig


def plot_loss_map(loss_map: Optional[Any] = None) -> Any:
    """Fig. 13: P_D against speed, a curve per radius of ``loss_map``'s table
    (the eco-mobility preset by default). A stretch that touches a cell the
    source left ``-`` (filled by the map's rule, ``loss_map.given`` False) is
    dashed, as in the CLI's figure."""
    from ._prt import LossMap

    plt = _pyplot()
    m = loss_map if loss_map is not None else LossMap.preset("eco-mobility")
    speeds = [float(v) for v in m.speeds_mps]
    curvatures = [float(k) for k in m.curvatures_per_m]
    given = m.given
    cmap = plt.get_cmap("viridis")
    fig, ax = plt.subplots(figsize=(9, 5.2))
    any_filled = False
    for j, k in enumerate(curvatures):
        label = "straight" if k == 0 else f"R = {1.0 / k:g} m"
        color = cmap(0.88 * j / max(len(curvatures) - 1, 1))
        p_kw = [m.power_loss_w(v, k) / 1e3 for v in speeds]
        # runs of stretches between given cells solid, of stretches touching a filled cell dashed
        labelled = False
        i = 0
        while i + 1 < len(speeds):
            dashed = not (given[i, j] and given[i + 1, j])
            start = i
            while i + 1 < len(speeds) and (not (given[i, j] and given[i + 1, j])) == dashed:
                i += 1
            name = "_nolegend_"
            if not labelled:
                name, labelled = label, True
            ax.plot(
                speeds[start : i + 1],
                p_kw[start : i + 1],
                "--" if dashed else "-",
                color=color,
                label=name,
            )
            any_filled |= dashed
    if any_filled:
        ax.plot([], [], "--", color="#000000", label="filled '-' cell (dashed)")
    ax.set(xlabel="speed v (m/s)", ylabel="loss power P_D (kW)", title="loss map: P_D against speed")
    ax.set_ylim(bottom=0)
    ax.grid(True, color="#e6e6e6")
    ax.legend(fontsize="small", ncol=2)
    fig.tight_layout()
    return fig
