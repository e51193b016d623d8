"""Time the minimum-time speed profile of a 150 m route against the Python
tools the throughput issue names: TUM's trajectory_planning_helpers
(`calc_vel_profile`, forward and backward passes like ours) and toppra
(time-optimal path parameterisation by reachability, on the plan x-y path
as a two-axis "robot"). Not part of the test suite; run by hand:

    python3 -m venv /tmp/cmp
    /tmp/cmp/bin/pip install maturin numpy trajectory-planning-helpers==0.79 toppra==0.6.10
    /tmp/cmp/bin/maturin build --release -m crates/prt-py/Cargo.toml -o /tmp/wheels
    /tmp/cmp/bin/pip install /tmp/wheels/prt_energy-*.whl
    /tmp/cmp/bin/python benches/compare_python.py

Each tool gets the curvature our sampler gives at a 0.5 m step (301
points), the same speed, lateral and longitudinal limits, and standstill at
both ends; the script prints each one's best time per call over many calls
and per sample, and the top and trip speeds they reach, so that the runs
can be seen to solve the same problem. The tools' models are not ours:
trajectory_planning_helpers couples the longitudinal and lateral limits
(a friction diamond, exponent 1) and toppra limits each axis separately, so
their profiles differ from ours in detail; the comparison is of cost.
"""

import sys
import timeit
import types

import numpy as np

import prt_energy as pe

try:
    import quadprog  # noqa: F401  (trajectory_planning_helpers imports it)
except ImportError:
    # the PyPI build of quadprog 0.1.7 fails to load on some machines; only
    # the helpers' minimum-curvature optimiser needs it, not calc_vel_profile
    sys.modules["quadprog"] = types.ModuleType("quadprog")
import trajectory_planning_helpers as tph  # noqa: E402
import toppra  # noqa: E402
import toppra.algorithm  # noqa: E402
import toppra.constraint  # noqa: E402

STEP_M = 0.5
V_MAX, A_LAT, A_ACC, A_DEC = 10.0, 1.5, 1.0, 1.0
ELEMENTS = [
    {"type": "line", "length_m": 30},
    {"type": "clothoid", "length_m": 15, "start_radius_m": None, "end_radius_m": 25, "direction": "left"},
    {"type": "arc", "length_m": 30, "radius_m": 25, "direction": "left"},
    {"type": "clothoid", "length_m": 15, "start_radius_m": 25, "end_radius_m": None, "direction": "left"},
    {"type": "line", "length_m": 60},
]


def best_seconds(call, number):
    return min(timeit.repeat(call, number=number, repeat=7)) / number


def report(name, seconds, samples, speeds=None):
    line = f"{name:44s} {seconds * 1e6:10.1f} us/route {seconds / samples * 1e9:10.1f} ns/sample"
    if speeds is not None:
        line += f"   top {np.max(speeds):5.2f} m/s"
    print(line)


def main():
    route = pe.Route.from_elements(ELEMENTS, id="cmp150")
    limits = pe.Limits(
        max_speed_mps=V_MAX, max_lateral_accel_mps2=A_LAT, max_accel_mps2=A_ACC, max_decel_mps2=A_DEC
    )
    track = route.sample(STEP_M)
    kappa = np.ascontiguousarray(track["curvature_per_m"])
    x, y = track["x_m"], track["y_m"]
    n = len(kappa)
    print(f"route: {track['s_m'][-1]:.1f} m, {n} samples at {STEP_M} m")

    ours = pe.evaluate(route, limits=limits, step_m=STEP_M, trace=True)
    ours_s = best_seconds(lambda: pe.evaluate(route, limits=limits, step_m=STEP_M, trace=False), 2000)
    report("prt_energy.evaluate (whole route, summary)", ours_s, n, ours.trace["speed_mps"])
    print(f"{'':44s} trip {ours.summary['time_s']:.2f} s")

    el_lengths = np.diff(track["s_m"])
    loc_gg = np.column_stack([np.full(n, A_ACC), np.full(n, A_LAT)])
    ax_machines = np.array([[0.0, A_ACC], [V_MAX, A_ACC]])

    def helpers():
        return tph.calc_vel_profile.calc_vel_profile(
            ax_max_machines=ax_machines,
            kappa=kappa,
            el_lengths=el_lengths,
            closed=False,
            drag_coeff=0.0,
            m_veh=1000.0,
            loc_gg=loc_gg,
            v_max=V_MAX,
            dyn_model_exp=1.0,
            v_start=0.0,
            v_end=0.0,
        )

    v_tph = helpers()
    report("trajectory_planning_helpers.calc_vel_profile", best_seconds(helpers, 20), n, v_tph)
    t_tph = np.sum(2 * el_lengths / np.maximum(v_tph[:-1] + v_tph[1:], 1e-9))
    print(f"{'':44s} trip {t_tph:.2f} s")

    s = track["s_m"]
    path = toppra.SplineInterpolator(s, np.column_stack([x, y]))
    vlim = np.array([[-V_MAX, V_MAX], [-V_MAX, V_MAX]])
    alim = np.array([[-A_ACC, A_ACC], [-A_ACC, A_ACC]])
    constraints = [
        toppra.constraint.JointVelocityConstraint(vlim),
        toppra.constraint.JointAccelerationConstraint(alim),
    ]

    def reachability():
        algo = toppra.algorithm.TOPPRA(constraints, path, gridpoints=s, parametrizer="ParametrizeConstAccel")
        return algo.compute_parameterization(0, 0)

    # the path is parameterised by arc length, so ds/dt is the speed
    sd = reachability()[1]
    report("toppra.TOPPRA (x-y path, per-axis limits)", best_seconds(reachability, 3), n, sd)
    t_toppra = np.sum(2 * el_lengths / np.maximum(sd[:-1] + sd[1:], 1e-9))
    print(f"{'':44s} trip {t_toppra:.2f} s")


if __name__ == "__main__":
    main()
