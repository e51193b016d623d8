"""SUMO drives PRT pods; prt-energy computes their traction energy as they go.

    python examples/sumo/run.py [--csv pod_energy.csv]

SUMO (through libsumo) runs prt.net.xml (built by build_net.py from
prt.nod.xml and prt.edg.xml) with the pods of prt.rou.xml. A step listener
reads every pod's lane, lane position and speed after each SUMO step and
hands them to a `prt_energy.Fleet` (`Fleet.advance`), which integrates each
pod's power along a track made from the lanes the pod drives.

The tracks. A pod's route is a list of edges; between two edges it drives
the junction's internal lane(s) of their connection (the `via` of the
net's <connection>). The shape points (x, y, z) of those lanes, in order,
joined where they meet and cut at the pod's departPos, are the waypoints of
a `pe.Route.from_waypoints` spline, heights included.

SUMO's lane position maps onto the spline's arc length in two steps:
- on a lane, SUMO places position p at the 3-D distance p * (shape length /
  lane length) along the lane's polyline (MSLane::interpolateLanePosToGeometryPos);
  that distance plus the lanes' shapes before it is the distance P along the
  joined polyline;
- the spline passes through every waypoint, so each waypoint k has both a
  polyline distance P_k and a spline arc length S_k (the sampled spline's
  point nearest to it); s is linear in P between waypoints.

The comparison. SUMO's Energy model (emissionClass Energy/unknown) is set
in prt.rou.xml to the pod prt-energy uses (the mapping is in that file's
comment and in `sumo_energy_params`): same mass, rotating mass, frontal area,
the drag coefficient doubled (SUMO's aero power is 1/2 rho A c_d v^3, the
paper's eq. 3 is rho S c_x v^3), no rolling resistance, radial drag or
auxiliaries, efficiencies 1. prt-energy has no rolling or radial terms and
the pod's yaw inertia is set to 0 here, as SUMO has no yaw energy; its air
density is SUMO's fixed 1.2041 kg/m^3. Then SUMO's electricity per step
(`vehicle.getElectricityConsumption`, Wh/s, times 3600 dt) is the
mechanical power over the step, and it compares with prt-energy's kinetic +
aerodynamic + grade energy (its loss map, which SUMO has not, is left out).
Both are summed over the same steps: from the step after the pod's
departure to its last step in the network. SUMO runs the ballistic update,
in which a step's distance is its mean speed times dt, as prt-energy assumes.
The two differ by construction only in the quadrature: SUMO takes the
aerodynamic and grade power at the step's end speed, prt-energy at its mean.

Exits 1 if a pod's energies differ by more than 2 %.
"""

import argparse
import csv
import math
import pathlib
import sys
import xml.etree.ElementTree as ET

import libsumo
import numpy as np

import prt_energy as pe

HERE = pathlib.Path(__file__).resolve().parent
NET = HERE / "prt.net.xml"
ROUTES = HERE / "prt.rou.xml"
DT_S = 0.1
TOLERANCE = 0.02  # relative, per pod
SUMO_AIR_DENSITY_KGPM3 = 1.2041  # fixed in SUMO's HelpersEnergy
J_PER_WH = 3600.0

# the eco-mobility pod, without yaw inertia (SUMO has no yaw energy) and at SUMO's air density
VEHICLE = pe.Vehicle(
    preset="eco-mobility",
    yaw_inertia_kgm2=0.0,
    air_density_kgpm3=SUMO_AIR_DENSITY_KGPM3,
)


def sumo_energy_params(vehicle: pe.Vehicle) -> dict:
    """SUMO's Energy-model vType parameters that make it compute `vehicle`'s mechanical power."""
    return {
        "mass": vehicle.mass_kg,
        "rotatingMass": (vehicle.rotating_mass_factor - 1.0) * vehicle.mass_kg,
        "frontSurfaceArea": vehicle.frontal_area_m2,
        # SUMO: 1/2 rho A c_d v^3; the paper's eq. (3): rho S c_x v^3
        "airDragCoefficient": 2.0 * vehicle.drag_coefficient,
        "rollDragCoefficient": 0.0,
        "radialDragCoefficient": 0.0,
        "constantPowerIntake": 0.0,
        "propulsionEfficiency": 1.0,
        "recuperationEfficiency": 1.0,
        "recuperationEfficiencyByDecel": 0.0,
        "loading": 0.0,
    }


def check_vtype(type_id: str, vehicle: pe.Vehicle) -> None:
    """Refuse to compare if prt.rou.xml's vType is not `vehicle` in SUMO's terms."""
    for key, want in sumo_energy_params(vehicle).items():
        if key == "mass":
            got = libsumo.vehicletype.getMass(type_id)
        else:
            got = float(libsumo.vehicletype.getParameter(type_id, key) or "nan")
        if not math.isclose(got, want, rel_tol=1e-6, abs_tol=1e-9):
            sys.exit(f"vType {type_id!r}: {key} is {got}, the comparison needs {want}")
    # SUMO 1.28 reports Energy/unknown, the class the docs name, as Energy/default
    if libsumo.vehicletype.getEmissionClass(type_id) not in ("Energy/unknown", "Energy/default"):
        sys.exit(f"vType {type_id!r}: emissionClass must be Energy/unknown")


# --- the network's lanes, read from the .net.xml ---------------------------------


class Lanes:
    """Each lane's 3-D shape and SUMO length, and the internal lanes between two edges."""

    def __init__(self, net_path: pathlib.Path):
        root = ET.parse(net_path).getroot()
        self.shape = {}
        self.length_m = {}
        for lane in root.iter("lane"):
            points = [[float(c) for c in p.split(",")] for p in lane.get("shape").split()]
            self.shape[lane.get("id")] = np.array([p + [0.0] * (3 - len(p)) for p in points])
            self.length_m[lane.get("id")] = float(lane.get("length"))
        # (from edge, to edge, from lane index) -> (to lane index, via lane or None)
        self.connection = {}
        for c in root.iter("connection"):
            key = (c.get("from"), c.get("to"), int(c.get("fromLane")))
            self.connection[key] = (int(c.get("toLane")), c.get("via"))

    def driven(self, edges: list[str]) -> list[str]:
        """The lanes a single-lane route over `edges` drives, junctions' internal lanes included."""
        lanes = [f"{edges[0]}_0"]
        for a, b in zip(edges, edges[1:]):
            index = int(lanes[-1].rsplit("_", 1)[1])
            to_index, via = self.connection[(a, b, index)]
            while via:  # an internal lane, and any internal lane after it
                lanes.append(via)
                internal_edge, via_index = via.rsplit("_", 1)
                to_index, via = self.connection[(internal_edge, b, int(via_index))]
            lanes.append(f"{b}_{to_index}")
        return lanes


def cumulative_m(points: np.ndarray) -> np.ndarray:
    """Distance along a polyline at each of its points (3-D), m."""
    return np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1))])


class PodTrack:
    """A pod's track: the spline through its lanes' shape points, and the map from
    (lane, SUMO lane position) to the spline's arc length s."""

    MIN_SPACING_M = 0.05  # closer shape points (lanes meeting, 0.1 m junctions) are one waypoint

    def __init__(self, pod_id: str, lanes: Lanes, edges: list[str], depart_pos_m: float):
        self.lane_ids = lanes.driven(edges)
        # polyline distance P at each lane's start; the lane's own shape, its 3-D length and SUMO length
        self.lane_start_m, self.lane_geometry_factor = [], []
        waypoints, polyline_m = [], []
        start_m = 0.0
        for i, lane in enumerate(self.lane_ids):
            shape = lanes.shape[lane]
            along = cumulative_m(shape)
            if waypoints:  # a gap between two lanes' ends, if any, is driven as a chord
                start_m = polyline_m[-1] + float(np.linalg.norm(shape[0] - waypoints[-1]))
            self.lane_start_m.append(start_m)
            self.lane_geometry_factor.append(max(along[-1], 1e-9) / lanes.length_m[lane])
            for point, at in zip(shape, along):
                if waypoints and np.linalg.norm(point - waypoints[-1]) < self.MIN_SPACING_M:
                    continue
                waypoints.append(point)
                polyline_m.append(start_m + at)
        waypoints, polyline_m = np.array(waypoints), np.array(polyline_m)
        # cut at the departure: the track starts where the pod enters the network
        p0 = self.polyline_m(0, depart_pos_m)
        keep = polyline_m > p0 + self.MIN_SPACING_M
        first = np.array([np.interp(p0, polyline_m, waypoints[:, k]) for k in range(3)])
        waypoints = np.vstack([first, waypoints[keep]])
        polyline_m = np.concatenate([[p0], polyline_m[keep]])
        self.route = pe.Route.from_waypoints(waypoints, id=pod_id)
        # S_k: the spline's arc length at each waypoint, from its nearest sample
        # (searched near the scaled polyline distance: a route may pass a place twice)
        trace = self.route.sample(0.1)
        xy = np.column_stack([trace["x_m"], trace["y_m"]])
        self.length_m = float(trace["s_m"][-1])
        scale = self.length_m / (polyline_m[-1] - p0)
        s_k = []
        for point, p in zip(waypoints, polyline_m):
            guess = (p - p0) * scale
            window = np.flatnonzero(np.abs(trace["s_m"] - guess) < 5.0 + 0.02 * guess)
            j = window[np.argmin(np.linalg.norm(xy[window] - point[:2], axis=1))]
            s_k.append(trace["s_m"][j])
        s_k[0], s_k[-1] = 0.0, self.length_m
        self.waypoint_polyline_m, self.waypoint_s_m = polyline_m, np.maximum.accumulate(s_k)
        self.lane_index = 0

    def polyline_m(self, lane_index: int, lane_pos_m: float) -> float:
        return self.lane_start_m[lane_index] + lane_pos_m * self.lane_geometry_factor[lane_index]

    def s_m(self, lane_id: str, lane_pos_m: float) -> float:
        """The arc length at SUMO's (lane, position); lanes are looked for from the pod's last one on."""
        self.lane_index = self.lane_ids.index(lane_id, self.lane_index)
        p = self.polyline_m(self.lane_index, lane_pos_m)
        return float(min(np.interp(p, self.waypoint_polyline_m, self.waypoint_s_m), self.length_m))


# --- the pods of the .rou.xml -----------------------------------------------------


def read_pods(routes_path: pathlib.Path) -> dict:
    """Each vehicle's vType, edges and departPos (m, which this example needs given)."""
    root = ET.parse(routes_path).getroot()
    named = {r.get("id"): r.get("edges").split() for r in root.iter("route") if r.get("id")}
    pods = {}
    for v in root.iter("vehicle"):
        inline = v.find("route")
        edges = inline.get("edges").split() if inline is not None else named[v.get("route")]
        pods[v.get("id")] = {"type": v.get("type"), "edges": edges, "depart_pos_m": float(v.get("departPos"))}
    return pods


class EnergyListener(libsumo.StepListener):
    """After every SUMO step: each pod's lane, position and speed into the Fleet, and
    SUMO's electricity for the step beside prt-energy's mechanical energy."""

    def __init__(self, tracks: dict, fleet: pe.Fleet):
        super().__init__()
        self.tracks, self.fleet = tracks, fleet
        self.index = {}  # pod id -> index in the fleet (added when SUMO inserts it)
        self.s_m, self.speed_mps = [], []  # what the fleet is fed, per index
        self.present = set()
        self.last = {}  # pod id -> the fleet's columns at its last step in the network
        self.sumo_j, self.sumo_motoring_j = {}, {}
        self.mech_j, self.mech_motoring_j = {}, {}
        self.steps = {}
        self.sumo_distance_m = {}  # SUMO's odometer at the pod's last step

    def step(self, t):
        departed = set(libsumo.simulation.getDepartedIDList())
        for pod in sorted(departed):
            track = self.tracks[pod]
            pos = libsumo.vehicle.getLanePosition(pod)
            if libsumo.vehicle.getSpeed(pod) != 0.0 or track.s_m(libsumo.vehicle.getLaneID(pod), pos) > 1e-6:
                raise RuntimeError(f"{pod} entered moving or away from its departPos")
            self.index[pod] = self.fleet.add(pod)
            self.s_m.append(0.0)
            self.speed_mps.append(0.0)
            for d in (self.sumo_j, self.sumo_motoring_j, self.mech_j, self.mech_motoring_j, self.steps):
                d[pod] = 0.0
        for pod in set(libsumo.simulation.getArrivedIDList()):
            self.present.discard(pod)
            self.speed_mps[self.index[pod]] = 0.0  # parked: its energies were read at its last step
        moving = sorted(self.present)  # in the network before this step and still in it
        for pod in moving:
            i = self.index[pod]
            self.s_m[i] = self.tracks[pod].s_m(libsumo.vehicle.getLaneID(pod), libsumo.vehicle.getLanePosition(pod))
            self.speed_mps[i] = libsumo.vehicle.getSpeed(pod)
        if not self.index:
            return True
        p = self.fleet.advance(DT_S, np.array(self.s_m), np.array(self.speed_mps))
        mech_w = p["power_kinetic_w"] + p["power_aero_w"] + p["power_grade_w"]
        for pod in moving:
            i = self.index[pod]
            sumo_j = libsumo.vehicle.getElectricityConsumption(pod) * J_PER_WH * DT_S
            self.sumo_j[pod] += sumo_j
            self.sumo_motoring_j[pod] += max(sumo_j, 0.0)
            self.mech_j[pod] += mech_w[i] * DT_S
            self.mech_motoring_j[pod] += max(mech_w[i], 0.0) * DT_S
            self.steps[pod] += 1
            self.sumo_distance_m[pod] = libsumo.vehicle.getDistance(pod)
        if moving:
            columns = self.fleet.columns()
            for pod in moving:
                self.last[pod] = {k: float(v[self.index[pod]]) for k, v in columns.items()}
        self.present |= departed
        return True


def relative(a: float, b: float) -> float:
    return (a - b) / abs(b) if b else math.inf


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--csv", type=pathlib.Path, help="write the per-pod energies here")
    args = parser.parse_args(argv)

    lanes = Lanes(NET)
    pods = read_pods(ROUTES)
    tracks = {pod: PodTrack(pod, lanes, p["edges"], p["depart_pos_m"]) for pod, p in pods.items()}
    fleet = pe.Fleet(
        [t.route for t in tracks.values()],
        vehicle=VEHICLE,
        limits=pe.Limits(max_speed_mps=12.0),
        loss_map=pe.LossMap.preset("eco-mobility"),
    )

    libsumo.start([
        "sumo", "-n", str(NET), "-r", str(ROUTES),
        "--step-length", str(DT_S), "--step-method.ballistic", "true",
        "--no-step-log", "true", "--seed", "1",
    ])
    try:
        for type_id in sorted({p["type"] for p in pods.values()}):
            check_vtype(type_id, VEHICLE)
        listener = EnergyListener(tracks, fleet)
        libsumo.addStepListener(listener)
        while libsumo.simulation.getMinExpectedNumber() > 0:
            libsumo.simulationStep()
        end_s = libsumo.simulation.getTime()
    finally:
        libsumo.close()

    rows = []
    for pod in pods:
        c = listener.last[pod]
        rows.append({
            "pod": pod,
            "route_length_m": tracks[pod].length_m,
            "distance_m": c["distance_m"],
            "distance_sumo_m": listener.sumo_distance_m[pod],
            "time_s": c["time_s"],
            "steps": listener.steps[pod],
            "energy_kinetic_j": c["energy_kinetic_j"],
            "energy_aero_j": c["energy_aero_j"],
            "energy_grade_j": c["energy_grade_j"],
            "energy_loss_j": c["energy_loss_j"],
            "energy_net_j": c["energy_net_j"],
            "energy_mechanical_j": c["energy_kinetic_j"] + c["energy_aero_j"] + c["energy_grade_j"],
            "energy_sumo_j": listener.sumo_j[pod],
            "energy_mechanical_motoring_j": listener.mech_motoring_j[pod],
            "energy_sumo_motoring_j": listener.sumo_motoring_j[pod],
        })
    for r in rows:
        r["difference_rel"] = relative(r["energy_mechanical_j"], r["energy_sumo_j"])
        r["difference_motoring_rel"] = relative(r["energy_mechanical_motoring_j"], r["energy_sumo_motoring_j"])

    print(f"SUMO {libsumo.__version__ if hasattr(libsumo, '__version__') else ''} ran {len(rows)} pods "
          f"for {end_s:.1f} s (step {DT_S} s, ballistic); energies in kJ")
    print(f"{'pod':<4} {'track m':>8} {'time s':>7} {'kinetic':>8} {'aero':>7} {'grade':>7} {'loss':>7} "
          f"{'net':>8} | {'k+a+g':>8} {'SUMO':>8} {'diff':>7} | {'motoring':>8} {'SUMO':>8} {'diff':>7}")
    for r in rows:
        print(f"{r['pod']:<4} {r['route_length_m']:8.1f} {r['time_s']:7.1f} "
              f"{r['energy_kinetic_j'] / 1e3:8.2f} {r['energy_aero_j'] / 1e3:7.2f} {r['energy_grade_j'] / 1e3:7.2f} "
              f"{r['energy_loss_j'] / 1e3:7.2f} {r['energy_net_j'] / 1e3:8.2f} | "
              f"{r['energy_mechanical_j'] / 1e3:8.2f} {r['energy_sumo_j'] / 1e3:8.2f} {100 * r['difference_rel']:6.2f}% | "
              f"{r['energy_mechanical_motoring_j'] / 1e3:8.2f} {r['energy_sumo_motoring_j'] / 1e3:8.2f} "
              f"{100 * r['difference_motoring_rel']:6.2f}%")
    worst = max(max(abs(r["difference_rel"]), abs(r["difference_motoring_rel"])) for r in rows)
    agree = worst <= TOLERANCE
    print(f"kinetic + aero + grade against SUMO's Energy model: largest difference {100 * worst:.2f} % "
          f"({'within' if agree else 'OUTSIDE'} {100 * TOLERANCE:.0f} %)")

    if args.csv:
        with open(args.csv, "w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=list(rows[0]))
            writer.writeheader()
            writer.writerows(rows)
    return 0 if agree else 1


if __name__ == "__main__":
    sys.exit(main())
