"""Type stubs of the compiled core of prt_energy (checked with mypy's stubtest)."""

from os import PathLike
from typing import Any, Literal, Optional, Sequence, Union, overload

import numpy as np
import numpy.typing as npt
from typing_extensions import final

__all__ = [
    "Vehicle",
    "Limits",
    "LossMap",
    "Route",
    "Result",
    "Fleet",
    "evaluate",
    "power_breakdown",
    "evaluate_many",
    "evaluate_file",
    "synth_routes",
    "size",
    "size_file",
    "PrtEnergyError",
    "InputError",
    "NetworkError",
    "OutsideLossMapError",
    "__version__",
    "_route_from_state",
    "_vehicle_from_state",
    "_limits_from_state",
    "_loss_map_from_state",
]

__version__: str

# a number, a sequence of numbers or a float or integer array; complex,
# masked, boolean, text, date and object arrays are refused (InputError)
_ArrayLike = Union[float, Sequence[float], npt.NDArray[Any]]
# summary: route_id, length_m, time_s, mean_speed_mps, ..., energy_net_j, peak_power_w, ..., error
_Summary = dict[str, Any]
# trace: s_m, t_s, speed_mps, accel_mps2, curvature_per_m, grade, power_*_w
_Trace = dict[str, npt.NDArray[np.float64]]
# speed_trace: {"t_s" or "s_m": array, "speed_mps": array}
_SpeedTrace = dict[str, Union[Sequence[float], npt.NDArray[Any]]]
# driving: a mode's name, or {"mode": name, **its parameters}
_Driving = Union[str, dict[str, Any]]
# size: {"routes": [per route: route_id, peak_motoring_force_n, ..., sc_energy_j, ..., error],
#        "batch": {figure: {"route_id", "value"}}, "fleet": {peak_load_w, rolling_mean_*_w, ...,
#        "sections": {name: {peak_load_w, ...}}, "unsectioned": {peak_load_w, ...} or None},
#        "envelope": {column: array},
#        "load": {"t_s": array, "load_w": array, "sections": {name: load_w array}}}
_Sizing = dict[str, Any]

class PrtEnergyError(ValueError):
    # the core's error kind, e.g. "NoPath", "CurvatureOutsideLossMap"
    kind: Optional[str]
    # what the message names, or None where it does not apply
    route_id: Optional[str]
    field: Optional[str]
    value: Optional[float]
    s_m: Optional[float]

class InputError(PrtEnergyError): ...
class NetworkError(InputError): ...
class OutsideLossMapError(PrtEnergyError): ...

@final
class Vehicle:
    def __new__(
        cls,
        *,
        mass_kg: Optional[float] = None,
        rotating_mass_factor: Optional[float] = None,
        yaw_inertia_kgm2: Optional[float] = None,
        wheelbase_m: Optional[float] = None,
        frontal_area_m2: Optional[float] = None,
        drag_coefficient: Optional[float] = None,
        air_density_kgpm3: Optional[float] = None,
        preset: str = "eco-mobility",
    ) -> Vehicle: ...
    @staticmethod
    def preset(name: str) -> Vehicle: ...
    @property
    def mass_kg(self) -> float: ...
    @property
    def rotating_mass_factor(self) -> float: ...
    @property
    def yaw_inertia_kgm2(self) -> float: ...
    @property
    def wheelbase_m(self) -> float: ...
    @property
    def frontal_area_m2(self) -> float: ...
    @property
    def drag_coefficient(self) -> float: ...
    @property
    def air_density_kgpm3(self) -> float: ...
    def __eq__(self, value: object, /) -> bool: ...
    def __hash__(self) -> int: ...
    def __reduce__(self) -> tuple[Any, ...]: ...

@final
class Limits:
    def __new__(
        cls,
        *,
        max_speed_mps: float = 10.0,
        max_lateral_accel_mps2: float = 1.5,
        max_accel_mps2: float = 1.0,
        max_decel_mps2: float = 1.0,
    ) -> Limits: ...
    @property
    def max_speed_mps(self) -> float: ...
    @property
    def max_lateral_accel_mps2(self) -> float: ...
    @property
    def max_accel_mps2(self) -> float: ...
    @property
    def max_decel_mps2(self) -> float: ...
    def __eq__(self, value: object, /) -> bool: ...
    def __hash__(self) -> int: ...
    def __reduce__(self) -> tuple[Any, ...]: ...

@final
class LossMap:
    @staticmethod
    def preset(name: str, *, extrapolate: bool = False) -> LossMap: ...
    @staticmethod
    def from_csv(path: Union[str, PathLike[str]], *, extrapolate: bool = False) -> LossMap: ...
    @property
    def speeds_mps(self) -> npt.NDArray[np.float64]: ...
    @property
    def curvatures_per_m(self) -> npt.NDArray[np.float64]: ...
    @property
    def given(self) -> npt.NDArray[np.bool_]: ...
    @property
    def max_speed_mps(self) -> float: ...
    @property
    def min_radius_m(self) -> float: ...
    def power_loss_w(self, speed_mps: float, curvature_per_m: float) -> float: ...
    def __eq__(self, value: object, /) -> bool: ...
    def __hash__(self) -> int: ...
    def __reduce__(self) -> tuple[Any, ...]: ...

@final
class Route:
    @staticmethod
    def from_waypoints(
        points: Union[Sequence[Sequence[float]], npt.NDArray[Any]],
        *,
        id: str = "route",
        max_speed_mps: Optional[float] = None,
    ) -> Route: ...
    @staticmethod
    def from_elements(
        elements: Sequence[dict[str, Any]],
        *,
        id: str = "route",
        max_speed_mps: Optional[float] = None,
        start: Optional[dict[str, float]] = None,
    ) -> Route: ...
    @staticmethod
    def from_json(route: Union[str, dict[str, Any]]) -> Route: ...
    @staticmethod
    def from_geojson(
        source: Union[str, PathLike[str], dict[str, Any], Any],
    ) -> list[Route]: ...
    def to_json(self) -> str: ...
    @property
    def id(self) -> str: ...
    @property
    def max_speed_mps(self) -> Optional[float]: ...
    def sample(self, step_m: float = 0.1) -> _Trace: ...
    def __eq__(self, value: object, /) -> bool: ...
    def __hash__(self) -> int: ...
    def __reduce__(self) -> tuple[Any, ...]: ...

@final
class Result:
    @property
    def summary(self) -> _Summary: ...
    @property
    def trace(self) -> Optional[_Trace]: ...
    def plot(self, kind: str = "speed") -> Any: ...

@final
class Fleet:
    def __new__(
        cls,
        routes: Sequence[Route],
        *,
        vehicle: Optional[Vehicle] = None,
        loss_map: Optional[LossMap] = None,
        limits: Optional[Limits] = None,
        headwind_mps: float = 0.0,
        step_m: float = 0.1,
    ) -> Fleet: ...
    def add(self, route_id: str) -> int: ...
    def advance(self, dt_s: _ArrayLike, s_m: _ArrayLike, speed_mps: _ArrayLike) -> _Trace: ...
    def step(self, dt_s: _ArrayLike, accel_mps2: _ArrayLike) -> _Trace: ...
    def speed_limit_mps(self, s_m: _ArrayLike) -> npt.NDArray[np.float64]: ...
    def minimum_time_speed_mps(self, s_m: _ArrayLike) -> npt.NDArray[np.float64]: ...
    def columns(self) -> _Trace: ...
    def __len__(self) -> int: ...
    @property
    def s_m(self) -> npt.NDArray[np.float64]: ...
    @property
    def speed_mps(self) -> npt.NDArray[np.float64]: ...
    @property
    def time_s(self) -> npt.NDArray[np.float64]: ...
    @property
    def distance_m(self) -> npt.NDArray[np.float64]: ...
    @property
    def energy_net_j(self) -> npt.NDArray[np.float64]: ...
    @property
    def energy_motoring_j(self) -> npt.NDArray[np.float64]: ...
    @property
    def energy_braking_j(self) -> npt.NDArray[np.float64]: ...

def evaluate(
    route: Route,
    vehicle: Optional[Vehicle] = None,
    loss_map: Optional[LossMap] = None,
    limits: Optional[Limits] = None,
    headwind_mps: float = 0.0,
    step_m: float = 0.1,
    trace: bool = True,
    *,
    speed_trace: Optional[_SpeedTrace] = None,
    driving: Optional[_Driving] = None,
) -> Result: ...
def power_breakdown(
    speed_mps: _ArrayLike,
    accel_mps2: _ArrayLike,
    curvature_per_m: _ArrayLike,
    curvature_rate_per_m_s: Optional[_ArrayLike] = None,
    grade: Optional[_ArrayLike] = None,
    headwind_mps: Optional[_ArrayLike] = None,
    *,
    vehicle: Optional[Vehicle] = None,
    loss_map: Optional[LossMap] = None,
) -> dict[str, Any]: ...
# as_frame=True gives a pandas DataFrame (prt_energy.frame has its columns);
# typed Any so that the stubs do not need pandas
@overload
def evaluate_many(
    routes: Sequence[Route],
    vehicle: Optional[Vehicle] = None,
    loss_map: Optional[LossMap] = None,
    limits: Optional[Limits] = None,
    headwind_mps: float = 0.0,
    step_m: float = 0.1,
    threads: Optional[int] = None,
    *,
    driving: Optional[_Driving] = None,
    as_frame: Literal[False] = False,
) -> list[_Summary]: ...
@overload
def evaluate_many(
    routes: Sequence[Route],
    vehicle: Optional[Vehicle] = None,
    loss_map: Optional[LossMap] = None,
    limits: Optional[Limits] = None,
    headwind_mps: float = 0.0,
    step_m: float = 0.1,
    threads: Optional[int] = None,
    *,
    driving: Optional[_Driving] = None,
    as_frame: Literal[True],
) -> Any: ...
@overload
def evaluate_file(
    path: Union[str, PathLike[str]],
    *,
    config: Optional[Union[str, PathLike[str]]] = None,
    step_m: Optional[float] = None,
    headwind_mps: Optional[float] = None,
    threads: Optional[int] = None,
    driving: Optional[_Driving] = None,
    as_frame: Literal[False] = False,
) -> list[_Summary]: ...
@overload
def evaluate_file(
    path: Union[str, PathLike[str]],
    *,
    config: Optional[Union[str, PathLike[str]]] = None,
    step_m: Optional[float] = None,
    headwind_mps: Optional[float] = None,
    threads: Optional[int] = None,
    driving: Optional[_Driving] = None,
    as_frame: Literal[True],
) -> Any: ...
def synth_routes(
    count: int,
    seed: int = 1,
    *,
    min_length_m: float = 50.0,
    max_length_m: float = 2000.0,
) -> list[Route]: ...
def size(
    routes: Sequence[Route],
    sizing: Optional[dict[str, Any]] = None,
    *,
    vehicle: Optional[Vehicle] = None,
    loss_map: Optional[LossMap] = None,
    limits: Optional[Limits] = None,
    headwind_mps: float = 0.0,
    step_m: float = 0.1,
    threads: Optional[int] = None,
    driving: Optional[_Driving] = None,
) -> _Sizing: ...
def size_file(
    path: Union[str, PathLike[str]],
    *,
    config: Optional[Union[str, PathLike[str]]] = None,
    sizing: Optional[dict[str, Any]] = None,
    step_m: Optional[float] = None,
    headwind_mps: Optional[float] = None,
    threads: Optional[int] = None,
    driving: Optional[_Driving] = None,
) -> _Sizing: ...

# the reconstructors pickle calls (Route.__reduce__ and the others give them)
def _route_from_state(state: tuple[Any, ...]) -> Route: ...
def _vehicle_from_state(state: tuple[Any, ...]) -> Vehicle: ...
def _limits_from_state(state: tuple[Any, ...]) -> Limits: ...
def _loss_map_from_state(state: tuple[Any, ...]) -> LossMap: ...
